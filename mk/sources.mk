# Source lists of the firmware, by layer.
#   CORE_NEUTRAL  compiled once (backend-neutral: parameters, catalogue)
#   CORE_BACKEND  compiled once per numeric backend (f32, q16)
CORE_DIR := firmware/core
CORE_NEUTRAL := haac_err.c ctrl_params.c model_info.c traj_params.c ctrl_backend_find.c
#   the laws' and the models' sources are the registry's (firmware/proto/haac_registry.toml,
#   `make gen`: REGISTRY_LAW_SRC, REGISTRY_MODEL_SRC)
include firmware/proto/gen/registry.mk
#   before any build: every row has its files, every law template and model file its row, and the
#   registry is the one gen/ was made from (not for the goals that regenerate it)
REGISTRY_CHECK_SKIP := gen gen-check proto params telemetry od trace protocol-doc deps venv clean help
ifeq ($(filter $(REGISTRY_CHECK_SKIP),$(MAKECMDGOALS)),)
ifneq ($(shell sh mk/check_registry.sh $(CORE_DIR) firmware/proto/haac_registry.toml "$(REGISTRY_SHA256)" \
               "$(REGISTRY_LAWS)" "$(REGISTRY_MODELS)" && echo ok),ok)
$(error the registry (firmware/proto/haac_registry.toml) and firmware/core disagree: see the errors above)
endif
endif
CORE_BACKEND := models.c $(REGISTRY_MODEL_SRC) model_eval.c ctrl_common.c $(REGISTRY_LAW_SRC) traj.c excite.c ctrl_backend.c
CORE_NUM_f32 := num_f32.c
CORE_NUM_q16 := num_q16.c
#   APP_SRC       the drive application (firmware/app), backend-neutral
#   PROTO_SRC     protocol helpers and the code generated from haac.dbc
APP_SRC := drive.c drive_dbc.c sampler.c trace.c drive_trace.c
#   APP_CANOPEN_SRC  the drive on CANopen and the parameter store (HAAC_CANOPEN=1)
#   CANOPEN_SRC   the CiA 301 / 402 stack (firmware/canopen); CANOPEN_GEN_SRC its
#                 dictionary, generated from firmware/proto/haac_od.toml (make gen)
APP_CANOPEN_SRC := drive_canopen.c store.c
CANOPEN_DIR := firmware/canopen
CANOPEN_SRC := co_od.c co_node.c co_nmt.c co_sdo.c co_lss.c co_pdo.c co_emcy.c co402.c
CANOPEN_GEN_SRC := gen/haac_od.c
FW_INC += -I$(CANOPEN_DIR)
PROTO_SRC := proto.c gen/haac_can.c gen/haac_telem.c gen/haac_trace.c
