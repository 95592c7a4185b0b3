/*
 * traj_params.h - desired trajectory, backend-neutral (SI units, float).
 *
 * Per joint:  q_d(t) = offset + amp sin(2 pi freq t + phase) + rate t
 * which covers the paper's eq. (23) (amp 1, freq 1 Hz, phase 0 and pi/2)
 * and the constant-speed segments of the section IV rig (amp 0, rate).
 * Time is t = k h with k the control step, so a run is reproducible.
 */
#ifndef HAAC_TRAJ_PARAMS_H
#define HAAC_TRAJ_PARAMS_H

#include "haac_config.h"
#include "haac_err.h"

typedef struct {
    float amp_rad[HAAC_MAX_JOINTS];
    float freq_hz[HAAC_MAX_JOINTS];
    float phase_rad[HAAC_MAX_JOINTS];
    float offset_rad[HAAC_MAX_JOINTS];
    float rate_rad_s[HAAC_MAX_JOINTS];
} traj_params_t;

/* Eq. (23): q_d = [sin 2 pi t, cos 2 pi t]. */
void traj_params_paper(traj_params_t *t);

/* HAAC_OK, HAAC_ENONFINITE or HAAC_ERANGE (|amp|, |offset| <= 1000 rad,
 * 0 <= freq <= 100 Hz, |rate| <= 1000 rad/s). */
haac_err_t traj_params_check(const traj_params_t *t);

#endif /* HAAC_TRAJ_PARAMS_H */
