/*
 * registry_model_cases.inc - model_by_id's cases, one per model (inside its switch).
 * Generated from firmware/proto/haac_registry.toml by `make gen` (host/haac/proto/registry.py);
 * do not edit: tests/host/test_registry.py fails when it is stale.
 */
case MODEL_ARM2: return &model_arm2;
case MODEL_ARM2_PRINTED: return &model_arm2_printed;
case MODEL_RIG1: return &model_rig1;
