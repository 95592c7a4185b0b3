/*
 * traj.c - q_d, q_d', q_d'' of traj_params.h at step k.
 *
 * The ramp term rate * k * h is computed in float in both backends: it is
 * used only by the constant-speed rig segments, and a float keeps it within
 * 6e-8 relative (1e-5 rad after 200 rad of travel); in the fixed backend the
 * product is converted once per step (soft-float on an M3, a few dozen
 * instructions, outside the controller step that the benchmark measures).
 *
 * The Fourier series (traj_params.h): harmonic l's phase is l times the
 * fundamental's, both 32-bit turn counters that wrap exactly, so every
 * harmonic stays locked to the fundamental over any run length. Only the
 * harmonics up to the last non-zero one are evaluated (none without a series).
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

/* Joint i's series: sin and cos coefficients of q_d (a/(w l), -b/(w l)),
 * q_d' (b, a) and q_d'' (-a w l, b w l). */
static void fourier_init(traj_cfg_t *cfg, const traj_params_t *p, uint8_t i, double h)
{
    double w = 6.283185307179586 * (double)p->fourier_hz[i];
    uint8_t l;

    cfg->f_inc[i] = turns_q32((double)p->fourier_hz[i] * h);
    for (l = 0; l < TRAJ_HARMONICS; l++) {
        double a = (double)p->fourier_a[i][l];
        double b = (double)p->fourier_b[i][l];
        double wl = w * (double)(l + 1);
        if (a == 0.0 && b == 0.0) {
            continue;
        }
        cfg->nh[i] = (uint8_t)(l + 1);
        cfg->f_q[i][l][0] = num_from_float((float)(a / wl));
        cfg->f_q[i][l][1] = num_from_float((float)(-b / wl));
        cfg->f_qd[i][l][0] = num_from_float((float)b);
        cfg->f_qd[i][l][1] = num_from_float((float)a);
        cfg->f_qdd[i][l][0] = num_from_float((float)(-a * wl));
        cfg->f_qdd[i][l][1] = num_from_float((float)(b * wl));
    }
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
        fourier_init(cfg, p, i, h);
    }
    return HAAC_OK;
}

static void fourier_eval(const traj_cfg_t *cfg, uint8_t i, uint32_t k, ctrl_in_t *in)
{
    uint32_t phase1 = k * cfg->f_inc[i]; /* wraps mod one turn */
    uint8_t l;

    for (l = 0; l < cfg->nh[i]; l++) {
        num_t s;
        num_t c;
        num_sincos_turns((uint32_t)(l + 1u) * phase1, &s, &c);
        in->qd[i] = num_add(in->qd[i], num_add(num_mul(cfg->f_q[i][l][0], s), num_mul(cfg->f_q[i][l][1], c)));
        in->qd_dot[i] = num_add(in->qd_dot[i],
                                num_add(num_mul(cfg->f_qd[i][l][0], s), num_mul(cfg->f_qd[i][l][1], c)));
        in->qd_ddot[i] = num_add(in->qd_ddot[i],
                                 num_add(num_mul(cfg->f_qdd[i][l][0], s), num_mul(cfg->f_qdd[i][l][1], c)));
    }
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
        if (cfg->nh[i] != 0u) {
            fourier_eval(cfg, i, k, in);
        }
    }
}
