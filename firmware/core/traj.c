/*
 * traj.c - q_d, q_d', q_d'' of traj_params.h at step k.
 *
 * The ramp term rate * k * h is computed in float in both backends: it is
 * used only by the constant-speed rig segments, and a float keeps it within
 * 6e-8 relative (1e-5 rad after 200 rad of travel); in the fixed backend the
 * product is converted once per step (soft-float on an M3, a few dozen
 * instructions, outside the controller step that the benchmark measures).
 */
#include <string.h>
#include "traj.h"

static uint32_t turns_q32(double turns)
{
    double f = turns - (double)(int64_t)turns;
    if (f < 0.0) {
        f += 1.0;
    }
    return (uint32_t)(int64_t)(f * 4294967296.0);
}

haac_err_t traj_init(traj_cfg_t *cfg, const traj_params_t *p, uint8_t n, uint32_t period_us)
{
    haac_err_t err;
    uint8_t i;

    if (cfg == 0 || p == 0 || n > N_MAX) {
        return HAAC_EINVAL;
    }
    err = traj_params_check(p);
    if (err != HAAC_OK) {
        return err;
    }
    memset(cfg, 0, sizeof *cfg);
    cfg->n = n;
    for (i = 0; i < n; i++) {
        double w = 6.283185307179586 * (double)p->freq_hz[i];
        double h = (double)period_us * 1.0e-6;
        cfg->phase0[i] = turns_q32((double)p->phase_rad[i] / 6.283185307179586);
        cfg->phase_inc[i] = turns_q32((double)p->freq_hz[i] * h);
        cfg->amp[i] = num_from_float(p->amp_rad[i]);
        cfg->amp_w[i] = num_from_float((float)((double)p->amp_rad[i] * w));
        cfg->amp_w2[i] = num_from_float((float)((double)p->amp_rad[i] * w * w));
        cfg->offset[i] = num_from_float(p->offset_rad[i]);
        cfg->rate[i] = num_from_float(p->rate_rad_s[i]);
        cfg->rate_h[i] = (float)((double)p->rate_rad_s[i] * h);
    }
    return HAAC_OK;
}

void traj_eval(const traj_cfg_t *cfg, uint32_t k, ctrl_in_t *in)
{
    uint8_t i;

    for (i = 0; i < cfg->n; i++) {
        uint32_t phase = cfg->phase0[i] + k * cfg->phase_inc[i]; /* wraps mod one turn */
        num_t s;
        num_t c;
        num_t qd;

        num_sincos_turns(phase, &s, &c);
        qd = num_add(cfg->offset[i], num_mul(cfg->amp[i], s));
        if (cfg->rate_h[i] != 0.0f) {
            qd = num_add(qd, num_from_float(cfg->rate_h[i] * (float)k));
        }
        in->qd[i] = qd;
        in->qd_dot[i] = num_add(num_mul(cfg->amp_w[i], c), cfg->rate[i]);
        in->qd_ddot[i] = num_neg(num_mul(cfg->amp_w2[i], s));
    }
}
