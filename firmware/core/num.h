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
 * (The operations keep the short prefixes hn_ on num_t, hw_ on num_acc_t
 * and hs_ on num_dot_t.)
 *
 * Both backends provide the same function set:
 *   hn_add hn_sub hn_mul hn_div hn_neg hn_abs hn_sgn hn_sqrt
 *   hn_mul_fits (hn_mul where the caller proved no saturation)
 *   hn_mul_sgn (hn_mul by a value of hn_sgn)
 *   hn_sincos (radians) hn_sincos_turns (uint32 phase, 2^32 = one turn)
 *   hn_valid (finite and within a limit), hn_finite
 *   hn_range_key hn_in_range (hn_valid as one integer compare, key made once)
 *   hn_from_float hn_to_float hn_from_q16 hn_to_q16
 *   hw_from hw_round hw_add hw_mac hw_scale hw_clamp hw_neg
 *   hw_add_hn (a plain addend) hw_add_small (an addend below 2^62 in Q32.32)
 *   hw_sub_scaled (a - g x, the adaptive law's and the integral's update)
 *   hs_zero hs_from hs_mul hs_mac hs_round
 *   hn_gain_make
 * The fast forms (hn_mul_fits, hn_in_range, hw_add_small, hs_*, ...) give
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

#define hn_min(a, b) ((a) < (b) ? (a) : (b))
#define hn_max(a, b) ((a) > (b) ? (a) : (b))

static inline num_t hn_clamp(num_t x, num_t lo, num_t hi)
{
    return x < lo ? lo : (x > hi ? hi : x);
}

#endif /* HAAC_NUM_H */
