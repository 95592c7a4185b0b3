/*
 * excite.c - the chirp of excite.h in the backend's numbers: the phase is an
 * integer (the same in both backends), the sine and the product are num_t.
 */
#include <string.h>
#include "excite.h"

void excite_init(excite_cfg_t *cfg, const traj_params_t *t, uint8_t n, const num_t *torque_max)
{
    uint8_t i;

    memset(cfg, 0, sizeof *cfg);
    for (i = 0; i < n && i < N_MAX; i++) {
        num_t a = num_from_float(t->exc_amp_nm[i]);
        if (t->exc_amp_nm[i] <= 0.0f || t->exc_period_steps[i] < 1.0f) {
            continue;
        }
        if (torque_max != NULL && torque_max[i] > NUM_ZERO && a > torque_max[i]) {
            a = torque_max[i];
        }
        cfg->period_steps[i] = (uint32_t)t->exc_period_steps[i];
        cfg->line_lo[i] = (uint32_t)t->exc_line_lo[i];
        cfg->line_span[i] = (uint32_t)t->exc_line_hi[i] - cfg->line_lo[i];
        cfg->amp[i] = a;
        cfg->on = 1u;
    }
}

void excite_add(const excite_cfg_t *cfg, uint8_t n, uint32_t k, num_t *torque)
{
    uint8_t i;

    for (i = 0; i < n && i < N_MAX; i++) {
        uint32_t np = cfg->period_steps[i];
        num_t s;
        num_t c;
        if (np == 0u) {
            continue;
        }
        num_sincos_turns(excite_phase_q32(k % np, np, cfg->line_lo[i], cfg->line_span[i]), &s, &c);
        torque[i] = num_add(torque[i], num_mul(cfg->amp[i], s));
    }
}
