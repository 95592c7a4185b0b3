/*
 * excite.h - the drive's identification excitation (docs/identification.md,
 * "The drive's excitation"): a periodic linear chirp of torque that a
 * backend adds to its law's torque at every control step.
 *
 * Per joint, with N = exc_period_steps, m_lo = exc_line_lo, m_hi = exc_line_hi
 * and n = k mod N (k the control step):
 *   r(k) = A sin(2 pi phi(n)),   phi(n) = m_lo n / N + (m_hi - m_lo) n^2 / (2 N^2)
 * so the frequency sweeps from m_lo to m_hi cycles per period and the signal
 * repeats every N steps: its spectrum is on the lines j / (N h). The phase is
 * computed exactly in integers (excite_phase_q32), so the host reproduces
 * r(k) from the four fields. A is exc_amp_nm, at most the joint's torque
 * limit (clamped when the controller is configured). Off (r = 0) with A = 0.
 */
#ifndef HAAC_EXCITE_H
#define HAAC_EXCITE_H

#include <stdint.h>
#include "num.h"
#include "traj_params.h"
#include "ctrl.h"

typedef struct {
    uint32_t period_steps[N_MAX]; /* 0: off */
    uint32_t line_lo[N_MAX];
    uint32_t line_span[N_MAX]; /* m_hi - m_lo */
    num_t amp[N_MAX];
    uint8_t on; /* some joint is excited */
} excite_cfg_t;

/* The chirp's phase at n (< period_steps <= TRAJ_EXC_PERIOD_MAX) in turns
 * times 2^32, rounded down: floor(2^32 frac(P / D)) with D = 2 N^2,
 * P = 2 m_lo n N + span n^2 (exact in 64 bits). */
static inline uint32_t excite_phase_q32(uint32_t n, uint32_t period_steps, uint32_t line_lo, uint32_t span)
{
    uint64_t nn = (uint64_t)period_steps;
    uint64_t d = 2u * nn * nn;
    uint64_t p = (2u * (uint64_t)line_lo * (uint64_t)n * nn + (uint64_t)span * (uint64_t)n * (uint64_t)n) % d;
    return (uint32_t)((p << 32) / d);
}

/* cfg from t's exc_* fields for n joints; the amplitude clamped to
 * torque_max[i] where that is > 0. HAAC_OK (t was checked by traj_init). */
void excite_init(excite_cfg_t *cfg, const traj_params_t *t, uint8_t n, const num_t *torque_max);

/* Add r(k) of each joint to torque[i]. */
void excite_add(const excite_cfg_t *cfg, uint8_t n, uint32_t k, num_t *torque);

#endif /* HAAC_EXCITE_H */
