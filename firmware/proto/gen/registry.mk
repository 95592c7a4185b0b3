# registry.mk - the laws' and the models' sources (firmware/core), compiled once per backend.
# Generated from firmware/proto/haac_registry.toml by `make gen` (host/haac/proto/registry.py);
# do not edit: tests/host/test_registry.py fails when it is stale. mk/sources.mk includes it
# and checks with mk/check_registry.sh that the registry is still this one (its SHA-256) and that
# every row has its files and every law template or model file its row.
REGISTRY_SHA256 := 588bdf861b45ba005688253aa27a2691e20fc1f10d82191e43542e3b382e6275
REGISTRY_MODEL_SRC := model_arm2.c model_rig1.c
REGISTRY_LAW_SRC := ctrl_haac.c ctrl_pdac.c ctrl_smac.c
REGISTRY_LAWS := haac pdac smac
REGISTRY_MODELS := model_arm2=model_arm2.c model_arm2_printed=model_arm2.c model_rig1=model_rig1.c
