/*
 * registry_names.h - the laws' steps and the model objects with the backend's suffix
 * (names.h includes it, after NUM_SUFFIX).
 * Generated from firmware/proto/haac_registry.toml by `make gen` (host/haac/proto/registry.py);
 * do not edit: tests/host/test_registry.py fails when it is stale.
 */
#ifndef HAAC_REGISTRY_NAMES_H
#define HAAC_REGISTRY_NAMES_H

#define haac_step NUM_SUFFIX(haac_step)
#define pdac_step NUM_SUFFIX(pdac_step)
#define smac_step NUM_SUFFIX(smac_step)
#define model_arm2 NUM_SUFFIX(model_arm2)
#define model_arm2_printed NUM_SUFFIX(model_arm2_printed)
#define model_rig1 NUM_SUFFIX(model_rig1)

#endif /* HAAC_REGISTRY_NAMES_H */
