# registry.mk - the laws' and the models' sources (firmware/core), compiled once per backend.
# Generated from firmware/proto/haac_registry.toml by `make gen` (host/haac/proto/registry.py);
# do not edit: tests/host/test_registry.py fails when it is stale. mk/sources.mk includes it.
REGISTRY_MODEL_SRC := model_arm2.c model_rig1.c
REGISTRY_LAW_SRC := ctrl_haac.c ctrl_pdac.c ctrl_smac.c
