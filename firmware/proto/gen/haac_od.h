/*
 * haac_od.h - the drive's CANopen object dictionary.
 * Generated from firmware/proto/haac_od.toml by `make od` (host/haac/proto/od.py);
 * do not edit: tests/host/test_canopen_od.py fails when it is stale.
 */
#ifndef HAAC_OD_H
#define HAAC_OD_H

#include <stdint.h>
#include "haac_config.h"
#include "co_od.h"

#if HAAC_MAX_JOINTS != 2 || HAAC_MAX_PARAMS != 4
#error "haac_od.toml is made for 2 joints and 4 parameters (device.joints, params)"
#endif

#define HAAC_OD_ENTRY_COUNT 320u
#define HAAC_OD_STORED_COUNT 200u
#define HAAC_OD_STORE_FORMAT 1u
#define HAAC_OD_VENDOR_ID 0x00000000u
#define HAAC_OD_PRODUCT_CODE 0x48414143u
#define HAAC_OD_REVISION 0x00010000u

/* object indices */
#define HAAC_OD_DEVICE_TYPE 0x1000u
#define HAAC_OD_ERROR_REGISTER 0x1001u
#define HAAC_OD_ERROR_FIELD 0x1003u
#define HAAC_OD_SYNC_COB_ID 0x1005u
#define HAAC_OD_DEVICE_NAME 0x1008u
#define HAAC_OD_HARDWARE_VERSION 0x1009u
#define HAAC_OD_SOFTWARE_VERSION 0x100Au
#define HAAC_OD_STORE_PARAMETERS 0x1010u
#define HAAC_OD_RESTORE_DEFAULTS 0x1011u
#define HAAC_OD_EMCY_COB_ID 0x1014u
#define HAAC_OD_EMCY_INHIBIT_100US 0x1015u
#define HAAC_OD_HB_CONSUMER 0x1016u
#define HAAC_OD_HB_PRODUCER_MS 0x1017u
#define HAAC_OD_IDENTITY 0x1018u
#define HAAC_OD_SYNC_OVERFLOW 0x1019u
#define HAAC_OD_SDO_SERVER 0x1200u
#define HAAC_OD_RPDO_COMM1 0x1400u
#define HAAC_OD_RPDO_COMM2 0x1401u
#define HAAC_OD_RPDO_COMM3 0x1402u
#define HAAC_OD_RPDO_COMM4 0x1403u
#define HAAC_OD_RPDO_MAP1 0x1600u
#define HAAC_OD_RPDO_MAP2 0x1601u
#define HAAC_OD_RPDO_MAP3 0x1602u
#define HAAC_OD_RPDO_MAP4 0x1603u
#define HAAC_OD_TPDO_COMM1 0x1800u
#define HAAC_OD_TPDO_COMM2 0x1801u
#define HAAC_OD_TPDO_COMM3 0x1802u
#define HAAC_OD_TPDO_COMM4 0x1803u
#define HAAC_OD_TPDO_MAP1 0x1A00u
#define HAAC_OD_TPDO_MAP2 0x1A01u
#define HAAC_OD_TPDO_MAP3 0x1A02u
#define HAAC_OD_TPDO_MAP4 0x1A03u
#define HAAC_OD_NODE_ID 0x2000u
#define HAAC_OD_PROTOCOL 0x2001u
#define HAAC_OD_PARAM_SOURCE 0x2002u
#define HAAC_OD_LABEL 0x2003u
#define HAAC_OD_DRIVE_STATUS 0x2004u
#define HAAC_OD_CONTROLLER 0x2010u
#define HAAC_OD_REFERENCE_SOURCE 0x2011u
#define HAAC_OD_SUPERVISION 0x2020u
#define HAAC_OD_PARAM_PERIOD_US 0x2101u
#define HAAC_OD_PARAM_FEATURES 0x2102u
#define HAAC_OD_PARAM_LAMBDA 0x2103u
#define HAAC_OD_PARAM_ADAPT_GAIN 0x2104u
#define HAAC_OD_PARAM_P_HAT0 0x2105u
#define HAAC_OD_PARAM_P_MIN 0x2106u
#define HAAC_OD_PARAM_P_MAX 0x2107u
#define HAAC_OD_PARAM_TORQUE_MAX_NM 0x2108u
#define HAAC_OD_PARAM_Q_LIMIT_RAD 0x2109u
#define HAAC_OD_PARAM_QDOT_LIMIT_RAD_S 0x210Au
#define HAAC_OD_PARAM_QDDOT_LIMIT_RAD_S2 0x210Bu
#define HAAC_OD_PARAM_KF 0x210Cu
#define HAAC_OD_PARAM_KAPPA1 0x210Du
#define HAAC_OD_PARAM_KAPPA2_SCALE 0x210Eu
#define HAAC_OD_PARAM_KAPPA2_DELTA 0x210Fu
#define HAAC_OD_PARAM_KAPPA2_WINDOW_S 0x2110u
#define HAAC_OD_PARAM_KAPPA2_MAX 0x2111u
#define HAAC_OD_PARAM_KAPPA2_SOURCE 0x2112u
#define HAAC_OD_PARAM_QDDOT_FILTER_HZ 0x2113u
#define HAAC_OD_PARAM_Z_MAX_NM 0x2114u
#define HAAC_OD_PARAM_ST_INERTIA_KGM2 0x2115u
#define HAAC_OD_PARAM_KP 0x2116u
#define HAAC_OD_PARAM_KD 0x2117u
#define HAAC_OD_PARAM_SMAC_PBAR 0x2118u
#define HAAC_OD_PARAM_SMAC_PHI_OFFSET 0x2119u
#define HAAC_OD_PARAM_SMAC_ZETA_OFFSET 0x211Au
#define HAAC_OD_TRAJ_AMP_RAD 0x2201u
#define HAAC_OD_TRAJ_FREQ_HZ 0x2202u
#define HAAC_OD_TRAJ_PHASE_RAD 0x2203u
#define HAAC_OD_TRAJ_OFFSET_RAD 0x2204u
#define HAAC_OD_TRAJ_RATE_RAD_S 0x2205u
#define HAAC_OD_TRAJ_FOURIER_HZ 0x2206u
#define HAAC_OD_TRAJ_FOURIER_A1 0x2207u
#define HAAC_OD_TRAJ_FOURIER_A2 0x2208u
#define HAAC_OD_TRAJ_FOURIER_A3 0x2209u
#define HAAC_OD_TRAJ_FOURIER_A4 0x220Au
#define HAAC_OD_TRAJ_FOURIER_A5 0x220Bu
#define HAAC_OD_TRAJ_FOURIER_B1 0x220Cu
#define HAAC_OD_TRAJ_FOURIER_B2 0x220Du
#define HAAC_OD_TRAJ_FOURIER_B3 0x220Eu
#define HAAC_OD_TRAJ_FOURIER_B4 0x220Fu
#define HAAC_OD_TRAJ_FOURIER_B5 0x2210u
#define HAAC_OD_JOINT_Q 0x2300u
#define HAAC_OD_JOINT_QDOT 0x2301u
#define HAAC_OD_TORQUE_DEMAND 0x2310u
#define HAAC_OD_TELEM_S 0x2320u
#define HAAC_OD_TELEM_P_HAT 0x2321u
#define HAAC_OD_TELEM_KAPPA2 0x2322u
#define HAAC_OD_ABORT_CONNECTION 0x6007u
#define HAAC_OD_ERROR_CODE 0x603Fu
#define HAAC_OD_CONTROLWORD 0x6040u
#define HAAC_OD_STATUSWORD 0x6041u
#define HAAC_OD_QUICK_STOP_OPTION 0x605Au
#define HAAC_OD_FAULT_REACTION_OPTION 0x605Eu
#define HAAC_OD_MODE 0x6060u
#define HAAC_OD_MODE_DISPLAY 0x6061u
#define HAAC_OD_POSITION_ACTUAL1 0x6064u
#define HAAC_OD_VELOCITY_ACTUAL1 0x606Cu
#define HAAC_OD_TARGET_TORQUE1 0x6071u
#define HAAC_OD_RATED_TORQUE1 0x6076u
#define HAAC_OD_TORQUE_ACTUAL1 0x6077u
#define HAAC_OD_TARGET_POSITION1 0x607Au
#define HAAC_OD_INTERPOLATION_PERIOD 0x60C2u
#define HAAC_OD_SUPPORTED_MODES 0x6502u
#define HAAC_OD_POSITION_ACTUAL2 0x6864u
#define HAAC_OD_VELOCITY_ACTUAL2 0x686Cu
#define HAAC_OD_TARGET_TORQUE2 0x6871u
#define HAAC_OD_RATED_TORQUE2 0x6876u
#define HAAC_OD_TORQUE_ACTUAL2 0x6877u
#define HAAC_OD_TARGET_POSITION2 0x687Au

typedef struct {
    uint8_t count;
    uint32_t value[8];
} haac_od_error_field_t;
typedef struct {
    uint32_t value[2];
} haac_od_hb_consumer_t;
typedef struct {
    uint32_t cob_id_rx;
    uint32_t cob_id_tx;
} haac_od_sdo_server_t;
typedef struct {
    uint32_t cob_id;
    uint8_t type;
} haac_od_rpdo_comm_t;
typedef struct {
    uint8_t count;
    uint32_t value[8];
} haac_od_rpdo_map_t;
typedef struct {
    uint32_t cob_id;
    uint8_t type;
    uint16_t inhibit_100us;
    uint16_t event_ms;
    uint8_t sync_start;
} haac_od_tpdo_comm_t;
typedef struct {
    uint8_t count;
    uint32_t value[8];
} haac_od_tpdo_map_t;
typedef struct {
    uint8_t state;
    uint8_t fault;
    int32_t fault_detail;
    uint32_t steps;
    uint32_t sensor_late;
    uint32_t sync_lost;
} haac_od_drive_status_t;
typedef struct {
    uint32_t comm_timeout_periods;
    uint32_t comm_timeout_wall_periods;
    uint32_t sensor_jump_q16;
    uint32_t sensor_frozen_sets;
} haac_od_supervision_t;
typedef struct {
    int32_t value[2];
} haac_od_joint_q_t;
typedef struct {
    int32_t value[2];
} haac_od_joint_qdot_t;
typedef struct {
    int32_t value[2];
} haac_od_torque_demand_t;
typedef struct {
    float value[2];
} haac_od_telem_s_t;
typedef struct {
    float value[4];
} haac_od_telem_p_hat_t;
typedef struct {
    float value[2];
} haac_od_telem_kappa2_t;

/* The dictionary's variables (caller-owned: one per node). */
typedef struct {
    uint8_t error_register;
    haac_od_error_field_t error_field;
    uint32_t sync_cob_id;
    uint32_t emcy_cob_id;
    uint16_t emcy_inhibit_100us;
    haac_od_hb_consumer_t hb_consumer;
    uint16_t hb_producer_ms;
    uint8_t sync_overflow;
    haac_od_sdo_server_t sdo_server;
    haac_od_rpdo_comm_t rpdo_comm[4];
    haac_od_rpdo_map_t rpdo_map[4];
    haac_od_tpdo_comm_t tpdo_comm[4];
    haac_od_tpdo_map_t tpdo_map[4];
    uint8_t node_id;
    uint8_t protocol;
    uint8_t param_source;
    char label[24];
    haac_od_drive_status_t drive_status;
    uint8_t reference_source;
    haac_od_supervision_t supervision;
    haac_od_joint_q_t joint_q;
    haac_od_joint_qdot_t joint_qdot;
    haac_od_torque_demand_t torque_demand;
    haac_od_telem_s_t telem_s;
    haac_od_telem_p_hat_t telem_p_hat;
    haac_od_telem_kappa2_t telem_kappa2;
    int16_t abort_connection;
    uint16_t error_code;
    uint16_t controlword;
    uint16_t statusword;
    int16_t quick_stop_option;
    int8_t mode;
    int8_t mode_display;
    int32_t position_actual[2];
    int32_t velocity_actual[2];
    int16_t target_torque[2];
    uint32_t rated_torque[2];
    int16_t torque_actual[2];
    int32_t target_position[2];
} haac_od_ram_t;

/* Its constants. */
typedef struct {
    uint32_t device_type;
    char device_name[17];
    char software_version[4];
    uint32_t identity_vendor_id;
    uint32_t identity_product_code;
    uint32_t identity_revision_number;
    int16_t fault_reaction_option;
    uint32_t supported_modes;
} haac_od_rom_t;

extern const co_od_def_t haac_od;

/* Areas of haac_od_defaults: the communication profile (0x1000-0x1FFF) and the rest. */
#define HAAC_OD_AREA_COMM 1u
#define HAAC_OD_AREA_APP 2u

/* The variables of the areas to their defaults, COB-IDs relative to node_id (1..127). */
void haac_od_defaults(haac_od_ram_t *ram, uint8_t node_id, unsigned areas);

#endif /* HAAC_OD_H */
