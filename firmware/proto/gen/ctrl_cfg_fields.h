/*
 * ctrl_cfg_fields.h - the fields of ctrl_cfg_t (ctrl.h) converted one to one from
 * ctrl_params_t by ctrl_cfg_convert.h, in the backend's types.
 * Generated from firmware/proto/haac_params.toml by `make gen` (host/haac/proto/params.py);
 * do not edit: tests/host/test_params.py fails when it is stale.
 */
#ifndef HAAC_CTRL_CFG_FIELDS_H
#define HAAC_CTRL_CFG_FIELDS_H

/* Expanded inside ctrl_cfg_t, where num.h has defined num_t and num_gain_t. */
#define CTRL_CFG_PARAM_FIELDS \
    uint32_t period_us;                  /* period_us */ \
    uint32_t features;                   /* features */ \
    num_t lambda[HAAC_MAX_JOINTS];       /* lambda */ \
    num_gain_t adapt_h[HAAC_MAX_PARAMS]; /* period x adapt_gain */ \
    num_t p_hat0[HAAC_MAX_PARAMS];       /* p_hat0 */ \
    num_t p_min[HAAC_MAX_PARAMS];        /* p_min */ \
    num_t p_max[HAAC_MAX_PARAMS];        /* p_max */ \
    num_t torque_max[HAAC_MAX_JOINTS];   /* torque_max_nm */ \
    num_t q_limit;                       /* q_limit_rad */ \
    num_t qdot_limit;                    /* qdot_limit_rad_s */ \
    num_t qddot_limit;                   /* qddot_limit_rad_s2 */ \
    num_t kf[HAAC_MAX_JOINTS];           /* kf */ \
    num_t kappa1;                        /* kappa1 */ \
    num_t kappa2_scale;                  /* kappa2_scale */ \
    num_t kappa2_delta;                  /* kappa2_delta */ \
    num_t kappa2_max;                    /* kappa2_max */ \
    uint32_t kappa2_source;              /* kappa2_source */ \
    num_t z_max[HAAC_MAX_JOINTS];        /* z_max_nm */ \
    num_t kp[HAAC_MAX_JOINTS];           /* kp */ \
    num_t kd[HAAC_MAX_JOINTS];           /* kd */ \
    num_t smac_phi_offset;               /* smac_phi_offset */

#endif /* HAAC_CTRL_CFG_FIELDS_H */
