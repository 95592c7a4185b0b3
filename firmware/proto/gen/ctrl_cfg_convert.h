/*
 * ctrl_cfg_convert.h - the parameters of ctrl_params_t converted one to one into
 * ctrl_cfg_t; included by ctrl_common.c, whose ctrl_cfg_init calls them (once per backend:
 * the scalars, and in its loops over the joints and the model parameters, element i).
 * Generated from firmware/proto/haac_params.toml by `make gen` (host/haac/proto/params.py);
 * do not edit: tests/host/test_params.py fails when it is stale.
 * to = "num": num_from_float; "copy": the integer; "per_step": num_gain_make(h x value),
 * HAAC_EINVAL where the backend cannot represent it. What no row converts one to one
 * (to = "none") ctrl_cfg_init derives by hand. h: the period (s).
 */
#ifndef HAAC_CTRL_CFG_CONVERT_H
#define HAAC_CTRL_CFG_CONVERT_H

/* The scalars: HAAC_OK, or HAAC_EINVAL (a per-step gain out of range). */
static haac_err_t ctrl_cfg_convert_scalars(ctrl_cfg_t *cfg, const ctrl_params_t *p, float h)
{
    (void)h;
    cfg->period_us = p->period_us;
    cfg->features = p->features;
    cfg->q_limit = num_from_float(p->q_limit_rad);
    cfg->qdot_limit = num_from_float(p->qdot_limit_rad_s);
    cfg->qddot_limit = num_from_float(p->qddot_limit_rad_s2);
    cfg->kappa1 = num_from_float(p->kappa1);
    cfg->kappa2_scale = num_from_float(p->kappa2_scale);
    cfg->kappa2_delta = num_from_float(p->kappa2_delta);
    cfg->kappa2_max = num_from_float(p->kappa2_max);
    cfg->kappa2_source = p->kappa2_source;
    cfg->smac_phi_offset = num_from_float(p->smac_phi_offset);
    return HAAC_OK;
}

/* Element i of the per-joint rows: HAAC_OK, or HAAC_EINVAL (a per-step gain out of range). */
static haac_err_t ctrl_cfg_convert_joint(ctrl_cfg_t *cfg, const ctrl_params_t *p, float h, uint32_t i)
{
    (void)h;
    cfg->lambda[i] = num_from_float(p->lambda[i]);
    cfg->torque_max[i] = num_from_float(p->torque_max_nm[i]);
    cfg->kf[i] = num_from_float(p->kf[i]);
    cfg->z_max[i] = num_from_float(p->z_max_nm[i]);
    cfg->kp[i] = num_from_float(p->kp[i]);
    cfg->kd[i] = num_from_float(p->kd[i]);
    return HAAC_OK;
}

/* Element i of the per-model-parameter rows: HAAC_OK, or HAAC_EINVAL (a per-step gain out of range). */
static haac_err_t ctrl_cfg_convert_param(ctrl_cfg_t *cfg, const ctrl_params_t *p, float h, uint32_t i)
{
    if (num_gain_make(h * p->adapt_gain[i], &cfg->adapt_h[i]) != HAAC_OK) {
        return HAAC_EINVAL;
    }
    cfg->p_hat0[i] = num_from_float(p->p_hat0[i]);
    cfg->p_min[i] = num_from_float(p->p_min[i]);
    cfg->p_max[i] = num_from_float(p->p_max[i]);
    return HAAC_OK;
}

#endif /* HAAC_CTRL_CFG_CONVERT_H */
