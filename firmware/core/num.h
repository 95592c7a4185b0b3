/*
 * num.h - the numeric backend of the control core.
 *
 * The control law is written once against the types and functions below and
 * compiled twice: HAAC_NUM_FIXED=0 gives the single-precision float backend
 * (Cortex-M4F and the host), HAAC_NUM_FIXED=1 the Q16.16 fixed-point backend
 * (Cortex-M3, no FPU, no libm). docs/numerics.md gives formats, ranges and
 * error bounds.
 *
 *   num_t       working number       float        | int32 Q16.16, saturating
 *   num_acc_t   wide accumulator     float pair   | int64 Q32.32, saturating
 *               (compensated sum)
 *   num_gain_t  small positive gain  float        | mantissa * 2^-shift
 *               in [0, 0.5), e.g. h*gamma, used to scale a num_acc_t
 *
 *   num_dot_t   sum of products      float        | int64 Q32.32, exact
 *               used once per step (u_a = Phi P^, Phi^T s, increments)
 *
 * (Each operation is named for its type: num_ on num_t, num_acc_ on num_acc_t,
 * num_dot_ on num_dot_t.)
 *
 * Both backends provide the same function set:
 *   num_add num_sub num_mul num_div num_neg num_abs num_sgn num_sqrt
 *   num_mul_fits (num_mul where the caller proved no saturation)
 *   num_mul_sgn (num_mul by a value of num_sgn)
 *   num_sincos (radians) num_sincos_turns (uint32 phase, 2^32 = one turn)
 *   num_valid (finite and within a limit), num_finite
 *   num_range_key num_in_range (num_valid as one integer compare, key made once)
 *   num_from_float num_to_float num_from_q16 num_to_q16
 *   num_acc_from num_acc_round num_acc_add num_acc_mac num_acc_scale num_acc_clamp num_acc_neg
 *   num_acc_add_num (a plain addend) num_acc_add_small (an addend below 2^62 in Q32.32)
 *   num_acc_sub_scaled (a - g x, the adaptive law's and the integral's update)
 *   num_dot_zero num_dot_from num_dot_mul num_dot_mac num_dot_round
 *   num_gain_make
 * The fast forms (num_mul_fits, num_in_range, num_acc_add_small, num_dot_*, ...) give
 * the values of the plain definitions they stand for; docs/numerics.md
 * lists which results of a step changed and why.
 *
 * The exported symbols of the control core carry the backend's suffix
 * (_f32 or _q16, see names.h) so that both backends can be linked into
 * one program (the Linux drive selects one at run time).
 */
#ifndef HAAC_NUM_H
#define HAAC_NUM_H

#include <stdint.h>
#include "haac_config.h"
#include "haac_err.h"
#include "names.h"

#if HAAC_NUM_FIXED
#include "num_q16.h"
#else
#include "num_f32.h"
#endif

#define num_min(a, b) ((a) < (b) ? (a) : (b))
#define num_max(a, b) ((a) > (b) ? (a) : (b))

static inline num_t num_clamp(num_t x, num_t lo, num_t hi)
{
    return x < lo ? lo : (x > hi ? hi : x);
}

#endif /* HAAC_NUM_H */
