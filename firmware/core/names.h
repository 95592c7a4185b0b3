/*
 * names.h - backend suffixes for every external symbol of the control core.
 *
 * The core is compiled once per numeric backend. Mapping each external name
 * to name_f32 or name_q16 here (the zlib Z_PREFIX technique) lets the sources
 * use plain names while both backends link into one program. The laws' steps
 * and the model objects are the registry's (gen/registry_names.h); any other
 * external symbol of a backend source is listed here. The build checks that
 * every backend object defines only names with its suffix
 * (mk/check_backend_symbols.sh): a symbol missing here is a build error, not
 * a silent link of one backend's definition into the other (an archive
 * supplies the first definition it has).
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

/* models (the model objects: the registry's, below) */
#define model_by_id NUM_SUFFIX(model_by_id)

/* trajectory */
#define traj_init NUM_SUFFIX(traj_init)
#define traj_eval NUM_SUFFIX(traj_eval)
#define excite_init NUM_SUFFIX(excite_init)
#define excite_add NUM_SUFFIX(excite_add)

/* controllers */
#define ctrl_cfg_init NUM_SUFFIX(ctrl_cfg_init)
#define ctrl_state_init NUM_SUFFIX(ctrl_state_init)
#define ctrl_step NUM_SUFFIX(ctrl_step)
#define ctrl_check_input NUM_SUFFIX(ctrl_check_input)
#define ctrl_safe_output NUM_SUFFIX(ctrl_safe_output)
#define ctrl_errors NUM_SUFFIX(ctrl_errors)
#define ctrl_saturate NUM_SUFFIX(ctrl_saturate)
#define ctrl_adapt NUM_SUFFIX(ctrl_adapt)

/* backend adapter */
#define ctrl_backend NUM_SUFFIX(ctrl_backend)

/* the laws' steps (X_step) and the model objects (model_X) of
 * firmware/proto/haac_registry.toml */
#include "gen/registry_names.h"

#endif /* HAAC_NAMES_H */
