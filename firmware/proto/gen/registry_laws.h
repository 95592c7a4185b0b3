/*
 * registry_laws.h - the public step of each law (ctrl_<name>.c), error contract of ctrl.h.
 * Generated from firmware/proto/haac_registry.toml by `make gen` (host/haac/proto/registry.py);
 * do not edit: tests/host/test_registry.py fails when it is stale.
 */
#ifndef HAAC_REGISTRY_LAWS_H
#define HAAC_REGISTRY_LAWS_H

/* eqs. (4)-(9), (29): super-twisting + adaptive + feedback (ctrl_haac.c) */
haac_err_t haac_step(const ctrl_cfg_t *cfg, ctrl_state_t *st, const ctrl_in_t *in, ctrl_out_t *out);
/* case 1: PD + adaptive model compensation (ctrl_pdac.c) */
haac_err_t pdac_step(const ctrl_cfg_t *cfg, ctrl_state_t *st, const ctrl_in_t *in, ctrl_out_t *out);
/* case 2: sliding mode + fixed model compensation (ctrl_smac.c) */
haac_err_t smac_step(const ctrl_cfg_t *cfg, ctrl_state_t *st, const ctrl_in_t *in, ctrl_out_t *out);

#endif /* HAAC_REGISTRY_LAWS_H */
