/*
 * haac_layout.h - the DBC protocol's identifiers per node: base + node * stride.
 * Generated from firmware/proto/haac.dbc (attributes NodeIdStride, NodeIdMax) by
 * `make gen` (host/haac/proto/layout.py); do not edit. The DBC's identifiers are node 1's.
 */
#ifndef HAAC_LAYOUT_H
#define HAAC_LAYOUT_H

#include <stdint.h>

#define HAAC_CAN_NODE_STRIDE 0x2Cu
#define HAAC_CAN_NODE_MAX 5u

/* The offset of node n's identifiers from node 1's (HAAC_CAN_*_FRAME_ID). */
#define HAAC_CAN_NODE_OFFSET(n) (((uint32_t)(n) - 1u) * HAAC_CAN_NODE_STRIDE)

/* bases */
#define HAAC_CAN_DRIVE_FAULT_BASE 0x054u
#define HAAC_CAN_SENSOR_J1_BASE 0x0D4u
#define HAAC_CAN_SENSOR_J2_BASE 0x0D5u
#define HAAC_CAN_TORQUE_BASE 0x0E4u
#define HAAC_CAN_TELEM_S_BASE 0x0F4u
#define HAAC_CAN_TELEM_PHAT_A_BASE 0x0F5u
#define HAAC_CAN_TELEM_PHAT_B_BASE 0x0F6u
#define HAAC_CAN_TELEM_KAPPA2_BASE 0x0F7u
#define HAAC_CAN_TELEM_STATUS_BASE 0x0F8u
#define HAAC_CAN_ACCEL_BATCH_BASE 0x114u
#define HAAC_CAN_ACCEL_IN_BASE 0x115u
#define HAAC_CAN_ACCEL_STATUS_BASE 0x116u
#define HAAC_CAN_COMMAND_BASE 0x1D4u
#define HAAC_CAN_PARAM_SET_BASE 0x1D5u
#define HAAC_CAN_TRAJ_SET_BASE 0x1D6u
#define HAAC_CAN_PARAM_GET_BASE 0x1D7u
#define HAAC_CAN_ACK_BASE 0x1E4u
#define HAAC_CAN_TRACE_CHANNEL_BASE 0x1ECu
#define HAAC_CAN_TRACE_TRIGGER_BASE 0x1EDu
#define HAAC_CAN_TRACE_ARM_BASE 0x1EEu
#define HAAC_CAN_TRACE_READ_BASE 0x1EFu
#define HAAC_CAN_SEGMENT_INFO_BASE 0x2D4u
#define HAAC_CAN_UPDATE_ACK_BASE 0x3C4u
#define HAAC_CAN_UPDATE_HASH_BASE 0x3C5u
#define HAAC_CAN_UPDATE_BEGIN_BASE 0x3D4u
#define HAAC_CAN_UPDATE_DATA_BASE 0x3D5u
#define HAAC_CAN_UPDATE_END_BASE 0x3D6u
#define HAAC_CAN_TRACE_ACK_BASE 0x694u
#define HAAC_CAN_TRACE_DATA_BASE 0x695u
#define HAAC_CAN_HEARTBEAT_BASE 0x6D5u
#define HAAC_CAN_DRIVE_HEALTH_BASE 0x6D6u
#define HAAC_CAN_BOOT_INFO_BASE 0x6D7u
#define HAAC_CAN_FIRMWARE_INFO_BASE 0x6D8u

/* node 1's identifiers of every per-node message */
#define HAAC_CAN_MESSAGE_COUNT 33u
#define HAAC_CAN_MESSAGE_IDS {0x080u, 0x100u, 0x101u, 0x110u, 0x120u, 0x121u, 0x122u, 0x123u, 0x124u, 0x140u, 0x141u, 0x142u, 0x200u, 0x201u, 0x202u, 0x203u, 0x210u, 0x218u, 0x219u, 0x21Au, 0x21Bu, 0x300u, 0x3F0u, 0x3F1u, 0x400u, 0x401u, 0x402u, 0x6C0u, 0x6C1u, 0x701u, 0x702u, 0x703u, 0x704u}

/* the node-independent identifiers (NodeIndependent = 1): the same on every node, never offset */
#define HAAC_CAN_INDEPENDENT_COUNT 1u
#define HAAC_CAN_INDEPENDENT_IDS {0x7F0u}

/* The node (1..HAAC_CAN_NODE_MAX) whose message id is, or 0 for an id of no node. */
static inline uint32_t haac_can_node_of(uint32_t id)
{
    uint32_t n;

    for (n = 1u; n <= HAAC_CAN_NODE_MAX; n++) {
        switch (id - HAAC_CAN_NODE_OFFSET(n)) {
        case 0x080u: /* DriveFault */
        case 0x100u: /* SensorJ1 */
        case 0x101u: /* SensorJ2 */
        case 0x110u: /* Torque */
        case 0x120u: /* TelemS */
        case 0x121u: /* TelemPhatA */
        case 0x122u: /* TelemPhatB */
        case 0x123u: /* TelemKappa2 */
        case 0x124u: /* TelemStatus */
        case 0x140u: /* AccelBatch */
        case 0x141u: /* AccelIn */
        case 0x142u: /* AccelStatus */
        case 0x200u: /* Command */
        case 0x201u: /* ParamSet */
        case 0x202u: /* TrajSet */
        case 0x203u: /* ParamGet */
        case 0x210u: /* Ack */
        case 0x218u: /* TraceChannel */
        case 0x219u: /* TraceTrigger */
        case 0x21Au: /* TraceArm */
        case 0x21Bu: /* TraceRead */
        case 0x300u: /* SegmentInfo */
        case 0x3F0u: /* UpdateAck */
        case 0x3F1u: /* UpdateHash */
        case 0x400u: /* UpdateBegin */
        case 0x401u: /* UpdateData */
        case 0x402u: /* UpdateEnd */
        case 0x6C0u: /* TraceAck */
        case 0x6C1u: /* TraceData */
        case 0x701u: /* Heartbeat */
        case 0x702u: /* DriveHealth */
        case 0x703u: /* BootInfo */
        case 0x704u: /* FirmwareInfo */
            return n;
        default: break;
        }
    }
    return 0u;
}

#endif /* HAAC_LAYOUT_H */
