/*
 * registry_models.h - the model objects, one per model (model.h).
 * Generated from firmware/proto/haac_registry.toml by `make gen` (host/haac/proto/registry.py);
 * do not edit: tests/host/test_registry.py fails when it is stale.
 */
#ifndef HAAC_REGISTRY_MODELS_H
#define HAAC_REGISTRY_MODELS_H

extern const haac_model_t model_arm2; /* paper 2-link arm, gravity row with cos q1 (model_arm2.c) */
extern const haac_model_t model_arm2_printed; /* the same with the printed cos q2 (eq. 22) (model_arm2.c) */
extern const haac_model_t model_rig1; /* section IV single-joint test rig (model_rig1.c) */

#endif /* HAAC_REGISTRY_MODELS_H */
