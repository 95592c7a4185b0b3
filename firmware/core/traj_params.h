/*
 * traj_params.h - desired trajectory, backend-neutral (SI units, float).
 *
 * Per joint:  q_d(t) = offset + amp sin(2 pi freq t + phase) + rate t
 *                      + sum_l [a_l / (w l) sin(l w t) - b_l / (w l) cos(l w t)]
 * which covers the paper's eq. (23) (amp 1, freq 1 Hz, phase 0 and pi/2),
 * the constant-speed segments of the section IV rig (amp 0, rate) and the
 * identification excitation (docs/identification.md): a finite Fourier
 * series of TRAJ_HARMONICS harmonics of w = 2 pi fourier_hz, whose velocity
 * is sum_l a_l cos(l w t) + b_l sin(l w t) (a_l, b_l in rad/s).
 * Time is t = k h with k the control step, so a run is reproducible.
 */
#ifndef HAAC_TRAJ_PARAMS_H
#define HAAC_TRAJ_PARAMS_H

#include "haac_config.h"
#include "haac_err.h"

#define TRAJ_HARMONICS 5

/* The excitation (excite.h): the largest amplitude and period accepted. */
#define TRAJ_EXC_AMP_MAX_NM 1000.0f
#define TRAJ_EXC_PERIOD_MAX 32768u

typedef struct {
    float amp_rad[HAAC_MAX_JOINTS];
    float freq_hz[HAAC_MAX_JOINTS];
    float phase_rad[HAAC_MAX_JOINTS];
    float offset_rad[HAAC_MAX_JOINTS];
    float rate_rad_s[HAAC_MAX_JOINTS];
    float fourier_hz[HAAC_MAX_JOINTS];                 /* fundamental; 0: no series */
    float fourier_a[HAAC_MAX_JOINTS][TRAJ_HARMONICS];  /* rad/s, cosine part of q_d' */
    float fourier_b[HAAC_MAX_JOINTS][TRAJ_HARMONICS];  /* rad/s, sine part of q_d'   */
    float exc_amp_nm[HAAC_MAX_JOINTS];       /* the excitation's amplitude; 0: off */
    float exc_period_steps[HAAC_MAX_JOINTS]; /* its period N, control steps        */
    float exc_line_lo[HAAC_MAX_JOINTS];      /* first and last line, cycles per N  */
    float exc_line_hi[HAAC_MAX_JOINTS];
} traj_params_t;

/* Eq. (23): q_d = [sin 2 pi t, cos 2 pi t]. */
void traj_params_paper(traj_params_t *t);

/* HAAC_OK, HAAC_ENONFINITE or HAAC_ERANGE (|amp|, |offset| <= 1000 rad,
 * 0 <= freq, fourier_hz <= 100 Hz, |rate|, |a_l|, |b_l| <= 1000 rad/s, each
 * harmonic's position amplitude |a_l|/(w l), |b_l|/(w l) <= 1000 rad: no
 * coefficient without a fundamental); the excitation's fields integral in
 * [0, TRAJ_EXC_PERIOD_MAX], its amplitude in [0, TRAJ_EXC_AMP_MAX_NM] and,
 * with an amplitude, 2 <= period, 1 <= line_lo <= line_hi < period / 2. */
haac_err_t traj_params_check(const traj_params_t *t);

#endif /* HAAC_TRAJ_PARAMS_H */
