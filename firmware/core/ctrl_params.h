/*
 * ctrl_params.h - controller parameters, backend-neutral (SI units, float).
 *
 * Every tunable of the three controllers is a row of one table,
 * firmware/proto/haac_params.toml (id, name, dimension, type, range,
 * default, unit): `make gen` generates from it ctrl_param_id_t and
 * ctrl_params_t (gen/ctrl_params_gen.h), the ranges and defaults of
 * ctrl_params.c and the DBC's ParamId tables; the host checks against the
 * same file. The presets
 * reproduce the paper (section III, cases 1-3) or add the production
 * protections. Each numeric backend converts a ctrl_params_t into its own
 * ctrl_cfg_t (ctrl.h) at configuration time, as the table's `to` says
 * (gen/ctrl_cfg_convert.h; derived quantities by hand in ctrl_cfg_init);
 * the control path never sees floats in the fixed build.
 *
 * Parameters can also be set one at a time by identifier (ctrl_params_set),
 * which is what the CAN "set parameter" command and the host tools use.
 */
#ifndef HAAC_CTRL_PARAMS_H
#define HAAC_CTRL_PARAMS_H

#include <stdint.h>
#include "haac_config.h"
#include "haac_err.h"
#include "model_info.h"

/* ctrl_kind_t (the laws), ctrl_preset_t and model_id_t come from the registry,
 * firmware/proto/haac_registry.toml (gen/registry.h, through model_info.h). */

/* Feature flags: protections beyond the paper (all 0 in the paper preset). */
#define CTRL_F_TORQUE_SAT (1u << 0)  /* clamp |tau_i| <= torque_max_nm[i]          */
#define CTRL_F_ANTIWINDUP (1u << 1)  /* clamp and freeze the super-twisting integral */
#define CTRL_F_PROJECTION (1u << 2)  /* keep P-hat inside [p_min, p_max]           */
#define CTRL_F_ST_SEMI_IMPLICIT (1u << 3) /* semi-implicit discretisation of u_r (7) */
#define CTRL_F_KAPPA2_CAP (1u << 4)  /* kappa2 <= kappa2_max                       */
#define CTRL_F_ALL 0x1Fu

/* Flags of a step's output (ctrl_out_t.flags, ctrl_result_t.flags). */
#define CTRL_OUT_SAT(i) (1u << (i))   /* torque of joint i was clamped     */
#define CTRL_OUT_K2CAP (1u << 8)      /* a kappa2 was capped               */
#define CTRL_OUT_AW (1u << 9)         /* anti-windup held the integral     */
#define CTRL_OUT_PROJ (1u << 10)      /* projection held a parameter       */
#define CTRL_OUT_FAULT (1u << 15)     /* step failed, torque is zero       */

/* Where the maxima of eq. (29) come from. */
typedef enum {
    KAPPA2_SRC_MEASURED = 0, /* measured qdot, filtered difference for qddot */
    KAPPA2_SRC_DESIRED = 1   /* desired trajectory qd_dot, qd_ddot            */
} kappa2_src_t;

/* ctrl_param_id_t (PARAM_*) and ctrl_params_t, generated from the table */
#include "gen/ctrl_params_gen.h"

/*
 * Fill p with a preset for (kind, model): the table's defaults, the model's
 * catalogue values, the model's overrides, then the law's preset
 * (haac_registry.toml). Returns HAAC_OK, or HAAC_EINVAL for an unknown kind,
 * model or preset, or a preset the law does not have (p is then left zeroed).
 */
haac_err_t ctrl_params_preset(ctrl_params_t *p, ctrl_kind_t kind, model_id_t model,
                              ctrl_preset_t preset);

/*
 * Set one parameter (index selects the joint or parameter element; scalars
 * take index 0). Returns HAAC_OK; HAAC_EINVAL for an unknown id or an index
 * out of range; HAAC_ENONFINITE for NaN/inf; HAAC_ERANGE for a value outside
 * the parameter's range. p is unchanged on error.
 */
haac_err_t ctrl_params_set(ctrl_params_t *p, uint32_t id, uint32_t index, float value);

/* Read one parameter; HAAC_EINVAL for an unknown id or index. */
haac_err_t ctrl_params_get(const ctrl_params_t *p, uint32_t id, uint32_t index, float *value);

/*
 * Check a whole parameter set (the same ranges as ctrl_params_set, plus
 * cross-checks such as p_min <= p_max). Returns HAAC_OK or the first error.
 */
haac_err_t ctrl_params_check(const ctrl_params_t *p);

#endif /* HAAC_CTRL_PARAMS_H */
