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
#define NUM_SUFFIX(x) x##_q16
#else
#define NUM_SUFFIX(x) x##_f32
#endif

/* numeric backend */
#define num_div NUM_SUFFIX(num_div)
#define num_sqrt NUM_SUFFIX(num_sqrt)
#define num_sincos NUM_SUFFIX(num_sincos)
#define num_sincos_turns NUM_SUFFIX(num_sincos_turns)
#define num_from_float NUM_SUFFIX(num_from_float)
#define num_to_q16 NUM_SUFFIX(num_to_q16)
#define num_acc_scale NUM_SUFFIX(num_acc_scale)
#define num_mul_sat NUM_SUFFIX(num_mul_sat)
#define num_acc_round_sat NUM_SUFFIX(num_acc_round_sat)
#define num_acc_add_sat NUM_SUFFIX(num_acc_add_sat)
#define num_gain_make NUM_SUFFIX(num_gain_make)
#define num_gain_to_float NUM_SUFFIX(num_gain_to_float)

/* models */
#define model_arm2 NUM_SUFFIX(model_arm2)
#define model_arm2_printed NUM_SUFFIX(model_arm2_printed)
#define model_rig1 NUM_SUFFIX(model_rig1)
#define model_by_id NUM_SUFFIX(model_by_id)

/* trajectory */
#define traj_init NUM_SUFFIX(traj_init)
#define traj_eval NUM_SUFFIX(traj_eval)

/* controllers */
#define ctrl_cfg_init NUM_SUFFIX(ctrl_cfg_init)
#define ctrl_state_init NUM_SUFFIX(ctrl_state_init)
#define ctrl_step NUM_SUFFIX(ctrl_step)
#define ctrl_check_input NUM_SUFFIX(ctrl_check_input)
#define ctrl_safe_output NUM_SUFFIX(ctrl_safe_output)
#define ctrl_errors NUM_SUFFIX(ctrl_errors)
#define ctrl_saturate NUM_SUFFIX(ctrl_saturate)
#define ctrl_adapt NUM_SUFFIX(ctrl_adapt)
#define haac_step NUM_SUFFIX(haac_step)
#define pdac_step NUM_SUFFIX(pdac_step)
#define smac_step NUM_SUFFIX(smac_step)

/* backend adapter */
#define ctrl_backend NUM_SUFFIX(ctrl_backend)

#endif /* HAAC_NAMES_H */
