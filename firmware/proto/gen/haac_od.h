/*
 * haac_od.h - the drive's CANopen object dictionary.
 * Generated from firmware/proto/haac_od.toml by `make gen` (host/haac/proto/od.py);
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

#define HAAC_OD_ENTRY_COUNT 370u
#define HAAC_OD_STORED_COUNT 201u
#define HAAC_OD_STORE_FORMAT 1u
#define HAAC_OD_VENDOR_ID 0x00000000u
#define HAAC_OD_PRODUCT_CODE 0x48414143u
#define HAAC_OD_REVISION 0x00010000u
/* the bit rates (kbit/s) the drive takes (LSS, 0x2005): [DeviceInfo] BaudRate_* of the EDS */
#define HAAC_OD_BIT_RATES_KBIT {1000u, 500u, 250u, 125u}
#define HAAC_OD_BIT_RATE_COUNT 4u
#define HAAC_OD_RPDO_COUNT 4u
#define HAAC_OD_TPDO_COUNT 4u

/* object indices */
#define HAAC_OD_DEVICE_TYPE 0x1000u /* VAR */
#define HAAC_OD_ERROR_REGISTER 0x1001u /* VAR */
#define HAAC_OD_ERROR_FIELD 0x1003u /* ARRAY */
#define HAAC_OD_SYNC_COB_ID 0x1005u /* VAR */
#define HAAC_OD_DEVICE_NAME 0x1008u /* VAR */
#define HAAC_OD_HARDWARE_VERSION 0x1009u /* VAR */
#define HAAC_OD_SOFTWARE_VERSION 0x100Au /* VAR */
#define HAAC_OD_STORE_PARAMETERS 0x1010u /* ARRAY */
#define HAAC_OD_RESTORE_DEFAULTS 0x1011u /* ARRAY */
#define HAAC_OD_EMCY_COB_ID 0x1014u /* VAR */
#define HAAC_OD_EMCY_INHIBIT_100US 0x1015u /* VAR */
#define HAAC_OD_HB_CONSUMER 0x1016u /* ARRAY */
#define HAAC_OD_HB_PRODUCER_MS 0x1017u /* VAR */
#define HAAC_OD_IDENTITY 0x1018u /* RECORD */
#define HAAC_OD_SYNC_OVERFLOW 0x1019u /* VAR */
#define HAAC_OD_SDO_SERVER 0x1200u /* RECORD */
#define HAAC_OD_RPDO_COMM1 0x1400u /* RECORD */
#define HAAC_OD_RPDO_COMM2 0x1401u /* RECORD */
#define HAAC_OD_RPDO_COMM3 0x1402u /* RECORD */
#define HAAC_OD_RPDO_COMM4 0x1403u /* RECORD */
#define HAAC_OD_RPDO_MAP1 0x1600u /* RECORD */
#define HAAC_OD_RPDO_MAP2 0x1601u /* RECORD */
#define HAAC_OD_RPDO_MAP3 0x1602u /* RECORD */
#define HAAC_OD_RPDO_MAP4 0x1603u /* RECORD */
#define HAAC_OD_TPDO_COMM1 0x1800u /* RECORD */
#define HAAC_OD_TPDO_COMM2 0x1801u /* RECORD */
#define HAAC_OD_TPDO_COMM3 0x1802u /* RECORD */
#define HAAC_OD_TPDO_COMM4 0x1803u /* RECORD */
#define HAAC_OD_TPDO_MAP1 0x1A00u /* RECORD */
#define HAAC_OD_TPDO_MAP2 0x1A01u /* RECORD */
#define HAAC_OD_TPDO_MAP3 0x1A02u /* RECORD */
#define HAAC_OD_TPDO_MAP4 0x1A03u /* RECORD */
#define HAAC_OD_PROGRAM_DATA 0x1F50u /* ARRAY */
#define HAAC_OD_PROGRAM_CONTROL 0x1F51u /* ARRAY */
#define HAAC_OD_PROGRAM_IDENT 0x1F56u /* ARRAY */
#define HAAC_OD_FLASH_STATUS 0x1F57u /* ARRAY */
#define HAAC_OD_NODE_ID 0x2000u /* VAR */
#define HAAC_OD_PROTOCOL 0x2001u /* VAR */
#define HAAC_OD_PARAM_SOURCE 0x2002u /* VAR */
#define HAAC_OD_LABEL 0x2003u /* VAR */
#define HAAC_OD_DRIVE_STATUS 0x2004u /* RECORD */
#define HAAC_OD_BIT_RATE_KBIT 0x2005u /* VAR */
#define HAAC_OD_PARAM_RECORD 0x2006u /* VAR */
#define HAAC_OD_FIRMWARE 0x2008u /* RECORD */
#define HAAC_OD_TRACE 0x2009u /* RECORD */
#define HAAC_OD_TRACE_SETUP 0x200Au /* RECORD */
#define HAAC_OD_CONTROLLER 0x2010u /* RECORD */
#define HAAC_OD_REFERENCE_SOURCE 0x2011u /* VAR */
#define HAAC_OD_SUPERVISION 0x2020u /* RECORD */
#define HAAC_OD_PARAM_PERIOD_US 0x2101u /* VAR */
#define HAAC_OD_PARAM_FEATURES 0x2102u /* VAR */
#define HAAC_OD_PARAM_LAMBDA 0x2103u /* ARRAY */
#define HAAC_OD_PARAM_ADAPT_GAIN 0x2104u /* ARRAY */
#define HAAC_OD_PARAM_P_HAT0 0x2105u /* ARRAY */
#define HAAC_OD_PARAM_P_MIN 0x2106u /* ARRAY */
#define HAAC_OD_PARAM_P_MAX 0x2107u /* ARRAY */
#define HAAC_OD_PARAM_TORQUE_MAX_NM 0x2108u /* ARRAY */
#define HAAC_OD_PARAM_Q_LIMIT_RAD 0x2109u /* VAR */
#define HAAC_OD_PARAM_QDOT_LIMIT_RAD_S 0x210Au /* VAR */
#define HAAC_OD_PARAM_QDDOT_LIMIT_RAD_S2 0x210Bu /* VAR */
#define HAAC_OD_PARAM_KF 0x210Cu /* ARRAY */
#define HAAC_OD_PARAM_KAPPA1 0x210Du /* VAR */
#define HAAC_OD_PARAM_KAPPA2_SCALE 0x210Eu /* VAR */
#define HAAC_OD_PARAM_KAPPA2_DELTA 0x210Fu /* VAR */
#define HAAC_OD_PARAM_KAPPA2_WINDOW_S 0x2110u /* VAR */
#define HAAC_OD_PARAM_KAPPA2_MAX 0x2111u /* VAR */
#define HAAC_OD_PARAM_KAPPA2_SOURCE 0x2112u /* VAR */
#define HAAC_OD_PARAM_QDDOT_FILTER_HZ 0x2113u /* VAR */
#define HAAC_OD_PARAM_Z_MAX_NM 0x2114u /* ARRAY */
#define HAAC_OD_PARAM_ST_INERTIA_KGM2 0x2115u /* ARRAY */
#define HAAC_OD_PARAM_KP 0x2116u /* ARRAY */
#define HAAC_OD_PARAM_KD 0x2117u /* ARRAY */
#define HAAC_OD_PARAM_SMAC_PBAR 0x2118u /* ARRAY */
#define HAAC_OD_PARAM_SMAC_PHI_OFFSET 0x2119u /* VAR */
#define HAAC_OD_PARAM_SMAC_ZETA_OFFSET 0x211Au /* VAR */
#define HAAC_OD_TRAJ_AMP_RAD 0x2201u /* ARRAY */
#define HAAC_OD_TRAJ_FREQ_HZ 0x2202u /* ARRAY */
#define HAAC_OD_TRAJ_PHASE_RAD 0x2203u /* ARRAY */
#define HAAC_OD_TRAJ_OFFSET_RAD 0x2204u /* ARRAY */
#define HAAC_OD_TRAJ_RATE_RAD_S 0x2205u /* ARRAY */
#define HAAC_OD_TRAJ_FOURIER_HZ 0x2206u /* ARRAY */
#define HAAC_OD_TRAJ_FOURIER_A1 0x2207u /* ARRAY */
#define HAAC_OD_TRAJ_FOURIER_A2 0x2208u /* ARRAY */
#define HAAC_OD_TRAJ_FOURIER_A3 0x2209u /* ARRAY */
#define HAAC_OD_TRAJ_FOURIER_A4 0x220Au /* ARRAY */
#define HAAC_OD_TRAJ_FOURIER_A5 0x220Bu /* ARRAY */
#define HAAC_OD_TRAJ_FOURIER_B1 0x220Cu /* ARRAY */
#define HAAC_OD_TRAJ_FOURIER_B2 0x220Du /* ARRAY */
#define HAAC_OD_TRAJ_FOURIER_B3 0x220Eu /* ARRAY */
#define HAAC_OD_TRAJ_FOURIER_B4 0x220Fu /* ARRAY */
#define HAAC_OD_TRAJ_FOURIER_B5 0x2210u /* ARRAY */
#define HAAC_OD_TRAJ_EXC_AMP_NM 0x2211u /* ARRAY */
#define HAAC_OD_TRAJ_EXC_PERIOD_STEPS 0x2212u /* ARRAY */
#define HAAC_OD_TRAJ_EXC_LINE_LO 0x2213u /* ARRAY */
#define HAAC_OD_TRAJ_EXC_LINE_HI 0x2214u /* ARRAY */
#define HAAC_OD_JOINT_Q 0x2300u /* ARRAY */
#define HAAC_OD_JOINT_QDOT 0x2301u /* ARRAY */
#define HAAC_OD_TORQUE_DEMAND 0x2310u /* ARRAY */
#define HAAC_OD_TELEM_S 0x2320u /* ARRAY */
#define HAAC_OD_TELEM_P_HAT 0x2321u /* ARRAY */
#define HAAC_OD_TELEM_KAPPA2 0x2322u /* ARRAY */
#define HAAC_OD_ABORT_CONNECTION 0x6007u /* VAR */
#define HAAC_OD_ERROR_CODE 0x603Fu /* VAR */
#define HAAC_OD_CONTROLWORD 0x6040u /* VAR */
#define HAAC_OD_STATUSWORD 0x6041u /* VAR */
#define HAAC_OD_QUICK_STOP_OPTION 0x605Au /* VAR */
#define HAAC_OD_FAULT_REACTION_OPTION 0x605Eu /* VAR */
#define HAAC_OD_MODE 0x6060u /* VAR */
#define HAAC_OD_MODE_DISPLAY 0x6061u /* VAR */
#define HAAC_OD_POSITION_ACTUAL1 0x6064u /* VAR */
#define HAAC_OD_VELOCITY_ACTUAL1 0x606Cu /* VAR */
#define HAAC_OD_TARGET_TORQUE1 0x6071u /* VAR */
#define HAAC_OD_RATED_TORQUE1 0x6076u /* VAR */
#define HAAC_OD_TORQUE_ACTUAL1 0x6077u /* VAR */
#define HAAC_OD_TARGET_POSITION1 0x607Au /* VAR */
#define HAAC_OD_INTERPOLATION_PERIOD 0x60C2u /* RECORD */
#define HAAC_OD_SUPPORTED_MODES 0x6502u /* VAR */
#define HAAC_OD_POSITION_ACTUAL2 0x6864u /* VAR */
#define HAAC_OD_VELOCITY_ACTUAL2 0x686Cu /* VAR */
#define HAAC_OD_TARGET_TORQUE2 0x6871u /* VAR */
#define HAAC_OD_RATED_TORQUE2 0x6876u /* VAR */
#define HAAC_OD_TORQUE_ACTUAL2 0x6877u /* VAR */
#define HAAC_OD_TARGET_POSITION2 0x687Au /* VAR */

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
    uint16_t bit_rate_kbit;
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
