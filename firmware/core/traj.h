/*
 * traj.h - trajectory generator of one numeric backend.
 * The phase is a 32-bit turn counter advanced exactly by integer arithmetic,
 * so long runs do not lose precision in either backend.
 */
#ifndef HAAC_TRAJ_H
#define HAAC_TRAJ_H

#include "num.h"
#include "traj_params.h"
#include "ctrl.h"

typedef struct {
    uint8_t n;
    uint32_t phase0[N_MAX];   /* turns * 2^32 */
    uint32_t phase_inc[N_MAX]; /* per step     */
    num_t amp[N_MAX];
    num_t amp_w[N_MAX];        /* amp * omega   */
    num_t amp_w2[N_MAX];       /* amp * omega^2 */
    num_t offset[N_MAX];
    num_t rate[N_MAX];
    float rate_h[N_MAX];      /* rate * h, for the ramp position (see traj.c) */
    /* the Fourier series: harmonics in use, the fundamental's phase per step,
     * per harmonic the coefficients of sin and cos in q_d, q_d' and q_d'' */
    uint8_t nh[N_MAX];
    uint32_t f_inc[N_MAX];
    num_t f_q[N_MAX][TRAJ_HARMONICS][2];
    num_t f_qd[N_MAX][TRAJ_HARMONICS][2];
    num_t f_qdd[N_MAX][TRAJ_HARMONICS][2];
} traj_cfg_t;

/* HAAC_OK, or the error of traj_params_check; HAAC_EINVAL for NULL. */
haac_err_t traj_init(traj_cfg_t *cfg, const traj_params_t *p, uint8_t n, uint32_t period_us);

/* Fill in->qd, qd_dot, qd_ddot for step k (t = k h). */
void traj_eval(const traj_cfg_t *cfg, uint32_t k, ctrl_in_t *in);

#endif /* HAAC_TRAJ_H */
