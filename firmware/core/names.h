/*
 * names.h - backend suffixes for every external symbol of the control core.
 *
 * The core is compiled once per numeric backend. Mapping each external name
 * to name_f32 or name_q16 here (the zlib Z_PREFIX technique) lets the sources
 * use plain names while both backends link into one program. A symbol that
 * is added to the core and not listed here shows up as a duplicate-symbol
 * link error in the Linux drive, which links both.
 */
#ifndef HAAC_NAMES_H
#define HAAC_NAMES_H

#if HAAC_NUM_FIXED
#define HN_SUFFIX(x) x##_q16
#else
#define HN_SUFFIX(x) x##_f32
#endif

/* numeric backend */
#define hn_div HN_SUFFIX(hn_div)
#define hn_sqrt HN_SUFFIX(hn_sqrt)
#define hn_sincos HN_SUFFIX(hn_sincos)
#define hn_sincos_turns HN_SUFFIX(hn_sincos_turns)
#define hn_from_float HN_SUFFIX(hn_from_float)
#define hn_to_q16 HN_SUFFIX(hn_to_q16)
#define hw_scale HN_SUFFIX(hw_scale)
#define hn_mul_sat HN_SUFFIX(hn_mul_sat)
#define hw_round_sat HN_SUFFIX(hw_round_sat)
#define hw_add_sat HN_SUFFIX(hw_add_sat)
#define hn_gain_make HN_SUFFIX(hn_gain_make)
#define hn_gain_to_float HN_SUFFIX(hn_gain_to_float)

/* models */
#define model_arm2 HN_SUFFIX(model_arm2)
#define model_arm2_printed HN_SUFFIX(model_arm2_printed)
#define model_rig1 HN_SUFFIX(model_rig1)
#define model_by_id HN_SUFFIX(model_by_id)

/* trajectory */
#define traj_init HN_SUFFIX(traj_init)
#define traj_eval HN_SUFFIX(traj_eval)

/* controllers */
#define ctrl_cfg_init HN_SUFFIX(ctrl_cfg_init)
#define ctrl_state_init HN_SUFFIX(ctrl_state_init)
#define ctrl_step HN_SUFFIX(ctrl_step)
#define ctrl_check_input HN_SUFFIX(ctrl_check_input)
#define ctrl_safe_output HN_SUFFIX(ctrl_safe_output)
#define ctrl_errors HN_SUFFIX(ctrl_errors)
#define ctrl_saturate HN_SUFFIX(ctrl_saturate)
#define ctrl_adapt HN_SUFFIX(ctrl_adapt)
#define haac_step HN_SUFFIX(haac_step)
#define pdac_step HN_SUFFIX(pdac_step)
#define smac_step HN_SUFFIX(smac_step)

/* backend adapter */
#define ctrl_backend HN_SUFFIX(ctrl_backend)

#endif /* HAAC_NAMES_H */
