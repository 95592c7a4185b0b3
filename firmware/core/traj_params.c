#include <string.h>
#include <stdint.h>
#include "traj_params.h"

void traj_params_paper(traj_params_t *t)
{
    memset(t, 0, sizeof *t);
    t->amp_rad[0] = 1.0f;
    t->freq_hz[0] = 1.0f;
#if HAAC_MAX_JOINTS > 1
    t->amp_rad[1] = 1.0f;
    t->freq_hz[1] = 1.0f;
    t->phase_rad[1] = (float)(3.14159265358979323846 / 2.0); /* cos x = sin(x + pi/2) */
#endif
}

static int in_range(float x, float lo, float hi) { return x >= lo && x <= hi; }

static int finite(float x) { return x == x && x <= 3.0e38f && x >= -3.0e38f; }

/* The Fourier series of joint i: finite, within range, each harmonic's
 * position amplitude |c| / (w l) <= 1000 rad (so no coefficient without a
 * fundamental). */
static haac_err_t fourier_check(const traj_params_t *t, int i)
{
    double w = 6.283185307179586 * (double)t->fourier_hz[i];
    int l;

    if (!finite(t->fourier_hz[i])) {
        return HAAC_ENONFINITE;
    }
    if (!in_range(t->fourier_hz[i], 0.0f, 100.0f)) {
        return HAAC_ERANGE;
    }
    for (l = 0; l < TRAJ_HARMONICS; l++) {
        const float c[2] = {t->fourier_a[i][l], t->fourier_b[i][l]};
        int j;
        for (j = 0; j < 2; j++) {
            if (!finite(c[j])) {
                return HAAC_ENONFINITE;
            }
            if (!in_range(c[j], -1000.0f, 1000.0f) ||
                (c[j] != 0.0f && !((double)(c[j] < 0.0f ? -c[j] : c[j]) <= 1000.0 * w * (double)(l + 1)))) {
                return HAAC_ERANGE;
            }
        }
    }
    return HAAC_OK;
}

/* The excitation of joint i (traj_params.h). */
static haac_err_t excite_check(const traj_params_t *t, int i)
{
    const float v[3] = {t->exc_period_steps[i], t->exc_line_lo[i], t->exc_line_hi[i]};
    int j;

    if (!finite(t->exc_amp_nm[i])) {
        return HAAC_ENONFINITE;
    }
    if (!in_range(t->exc_amp_nm[i], 0.0f, TRAJ_EXC_AMP_MAX_NM)) {
        return HAAC_ERANGE;
    }
    for (j = 0; j < 3; j++) {
        if (!finite(v[j])) {
            return HAAC_ENONFINITE;
        }
        if (!in_range(v[j], 0.0f, (float)TRAJ_EXC_PERIOD_MAX) || v[j] != (float)(uint32_t)v[j]) {
            return HAAC_ERANGE;
        }
    }
    if (t->exc_amp_nm[i] > 0.0f &&
        !(v[0] >= 2.0f && v[1] >= 1.0f && v[1] <= v[2] && 2.0f * v[2] < v[0])) {
        return HAAC_ERANGE;
    }
    return HAAC_OK;
}

haac_err_t traj_params_check(const traj_params_t *t)
{
    int i;
    if (t == 0) {
        return HAAC_EINVAL;
    }
    for (i = 0; i < HAAC_MAX_JOINTS; i++) {
        const float v[5] = {t->amp_rad[i], t->freq_hz[i], t->phase_rad[i], t->offset_rad[i],
                            t->rate_rad_s[i]};
        int k;
        for (k = 0; k < 5; k++) {
            if (!(v[k] == v[k]) || v[k] > 3.0e38f || v[k] < -3.0e38f) {
                return HAAC_ENONFINITE;
            }
        }
        if (!in_range(t->amp_rad[i], -1000.0f, 1000.0f) || !in_range(t->freq_hz[i], 0.0f, 100.0f) ||
            !in_range(t->phase_rad[i], -1000.0f, 1000.0f) ||
            !in_range(t->offset_rad[i], -1000.0f, 1000.0f) ||
            !in_range(t->rate_rad_s[i], -1000.0f, 1000.0f)) {
            return HAAC_ERANGE;
        }
        haac_err_t err = fourier_check(t, i);
        if (err == HAAC_OK) {
            err = excite_check(t, i);
        }
        if (err != HAAC_OK) {
            return err;
        }
    }
    return HAAC_OK;
}
