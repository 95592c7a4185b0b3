# Source lists of the firmware, by layer.
#   CORE_NEUTRAL  compiled once (backend-neutral: parameters, catalogue)
#   CORE_BACKEND  compiled once per numeric backend (f32, q16)
CORE_DIR := firmware/core
CORE_NEUTRAL := haac_err.c ctrl_params.c model_info.c traj_params.c ctrl_backend_find.c
CORE_BACKEND := models.c model_arm2.c model_rig1.c model_eval.c ctrl_common.c ctrl_haac.c ctrl_pdac.c ctrl_smac.c \
                traj.c ctrl_backend.c
CORE_NUM_f32 := num_f32.c
CORE_NUM_q16 := num_q16.c
#   APP_SRC       the drive application (firmware/app), backend-neutral
#   PROTO_SRC     protocol helpers and the code generated from haac.dbc
APP_SRC := drive.c sampler.c
#   APP_CANOPEN_SRC  the drive on CANopen and the parameter store (HAAC_CANOPEN=1)
#   CANOPEN_SRC   the CiA 301 / 402 stack (firmware/canopen); CANOPEN_GEN_SRC its
#                 dictionary, generated from firmware/proto/haac_od.toml (make od)
APP_CANOPEN_SRC := drive_canopen.c store.c
CANOPEN_DIR := firmware/canopen
CANOPEN_SRC := co_od.c co_node.c co_nmt.c co_sdo.c co_pdo.c co_emcy.c co402.c
CANOPEN_GEN_SRC := gen/haac_od.c
FW_INC += -I$(CANOPEN_DIR)
PROTO_SRC := proto.c gen/haac_can.c gen/haac_telem.c
