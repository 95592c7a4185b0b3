/*
 * qemu_hardfault.c - the CAN side of the post-mortem image (make port-test,
 * QEMU's STM32F405 and STM32F205 boards, which have no bxCAN): linked in
 * place of bxcan.c, it plays the host inside the image. Once the drive has
 * set its filters it sends Enable and then one sensor set per tick (both
 * joints moving at a constant 0.5 rad/s), so that the drive runs control
 * steps in RUN. On a boot without a fault record, the send of the
 * QEMU_PM_FAULT_PERIOD-th Torque frame in RUN executes an undefined
 * instruction with interrupts masked: a UsageFault that cannot be taken, so
 * the core escalates it to a HardFault inside the control step. Before that it prints the Torque
 * frames of the run, and on every boot the TraceAck frames the drive sends,
 * for tests/port/run_qemu_hardfault.py to compare with the record in no-init
 * RAM.
 * The rest of the image is the drive's (mk/port.mk).
 */
#include <stddef.h>
#include <string.h>
#include "cortex_m.h"
#include "bxcan.h"
#include "fault.h"
#include "usart.h"
#include "proto.h"
#include "gen/haac_can.h"

#ifndef QEMU_PM_FAULT_PERIOD
#define QEMU_PM_FAULT_PERIOD 48u
#endif
#define QEMU_QDOT_Q16 32768             /* 0.5 rad/s                            */
#define QEMU_DQ_Q16 41                  /* q's step per 1,250 us period at it  */

struct hal_can {
    int up;
    uint32_t offset; /* the drive's node offset, from its SensorJ1 filter */
    int have_node;
    uint32_t rx_frames;
    uint32_t tx_frames;
};

hal_can_t port_can;

/* the Torque frames sent in RUN: seq, tau1, tau2 */
static struct {
    uint8_t seq;
    int32_t tau1;
    int32_t tau2;
} torque_log[QEMU_PM_FAULT_PERIOD];
static uint32_t torque_n;

/* the host's side: 0 Enable next, then sensor sets; the frame of the set
 * (J1, J2) next; whether this tick's frames are given out */
static uint32_t host_sets;
static uint8_t host_frame;
static uint8_t host_enabled;
static uint8_t host_tick_done;

void CAN1_TX_IRQHandler(void);
void CAN1_RX0_IRQHandler(void);
void CAN1_SCE_IRQHandler(void);
void CAN1_TX_IRQHandler(void) {}
void CAN1_RX0_IRQHandler(void) {}
void CAN1_SCE_IRQHandler(void) {}

haac_err_t port_can_init(hal_can_t *can, const port_clocks_t *clk, const port_can_config_t *cfg)
{
    (void)clk;
    (void)cfg;
    memset(can, 0, sizeof *can);
    can->up = 1;
    console_puts("can: the QEMU test's host in place of bxCAN (tests/port/qemu_hardfault.c)\n");
    return HAAC_OK;
}

haac_err_t port_can_set_filters(hal_can_t *can, const port_can_filter_t *filter, uint32_t n_filters)
{
    if (n_filters > 0u && (filter[0].id & 0x7FEu) >= HAAC_CAN_SENSOR_J1_FRAME_ID) {
        can->offset = (uint32_t)(filter[0].id & 0x7FEu) - HAAC_CAN_SENSOR_J1_FRAME_ID;
        can->have_node = 1;
    }
    return HAAC_OK;
}

void port_can_timing(const hal_can_t *can, port_can_timing_t *out)
{
    (void)can;
    memset(out, 0, sizeof *out);
}

void port_can_stats(const hal_can_t *can, port_can_stats_t *out)
{
    memset(out, 0, sizeof *out);
    out->rx_frames = can->rx_frames;
    out->tx_frames = can->tx_frames;
}

void hal_can_health(hal_can_t *can, hal_can_health_t *out)
{
    (void)can;
    memset(out, 0, sizeof *out);
    out->state = HAL_CAN_ERROR_ACTIVE;
}

static void print_torque_log(void)
{
    uint32_t i;

    for (i = 0u; i < torque_n; i++) {
        console_puts("qemu-host: torque ");
        console_put_u32(i);
        console_puts(" seq ");
        console_put_u32(torque_log[i].seq);
        console_puts(" tau1 ");
        console_put_i32(torque_log[i].tau1);
        console_puts(" tau2 ");
        console_put_i32(torque_log[i].tau2);
        console_puts("\n");
    }
}

/* The fault under test: an undefined instruction inside a critical section. */
static void undefined_instruction(void)
{
    uint32_t primask = irq_save();

    __asm volatile("udf #0" ::: "memory");
    irq_restore(primask);
}

static void on_torque(const hal_can_frame_t *f)
{
    struct haac_can_torque_t m;

    if (haac_can_torque_unpack(&m, f->data, f->dlc) != 0 || m.state != HAAC_CAN_TORQUE_STATE_RUN_CHOICE) {
        return;
    }
    if (torque_n < QEMU_PM_FAULT_PERIOD) {
        torque_log[torque_n].seq = m.seq;
        torque_log[torque_n].tau1 = m.tau1;
        torque_log[torque_n].tau2 = m.tau2;
        torque_n++;
    }
    if (torque_n == QEMU_PM_FAULT_PERIOD && port_fault_previous() == NULL) {
        print_torque_log();
        console_puts("qemu-host: Torque frame ");
        console_put_u32(torque_n - 1u);
        console_puts(" in RUN: the control step executes an undefined instruction with interrupts masked\n");
        undefined_instruction();
    }
}

static void on_trace_ack(const hal_can_frame_t *f)
{
    struct haac_can_trace_ack_t m;

    if (haac_can_trace_ack_unpack(&m, f->data, f->dlc) != 0) {
        return;
    }
    console_puts("qemu-host: TraceAck request ");
    console_put_u32(m.request);
    console_puts(" result ");
    console_put_i32(m.result);
    console_puts(" post-mortem ");
    console_put_u32(m.post_mortem);
    console_puts(" value ");
    console_put_u32(m.value);
    console_puts("\n");
}

haac_err_t hal_can_send(hal_can_t *can, const hal_can_frame_t *f)
{
    if (!can->up) {
        return HAAC_EIO;
    }
    can->tx_frames++;
    if (can->have_node && f->id == HAAC_CAN_TORQUE_FRAME_ID + can->offset) {
        on_torque(f);
    } else if (can->have_node && f->id == HAAC_CAN_TRACE_ACK_FRAME_ID + can->offset) {
        on_trace_ack(f);
    }
    return HAAC_OK;
}

/* Per tick (port_app_tick drains until nothing is left): Enable once, then
 * SensorJ1 and SensorJ2 of the next set. The host stays silent on the boot
 * after a fault: the drive is in its latched FAULT. */
haac_err_t hal_can_recv(hal_can_t *can, hal_can_frame_t *f)
{
    struct haac_can_sensor_j1_t s;
    struct haac_can_command_t c;

    if (!can->up || !can->have_node || port_fault_previous() != NULL) {
        return HAAC_EIO;
    }
    if (host_tick_done) {
        host_tick_done = 0u; /* this call starts the next tick's drain */
        return HAAC_EIO;
    }
    memset(f, 0, sizeof *f);
    if (!host_enabled) {
        memset(&c, 0, sizeof c);
        c.cmd = PROTO_CMD_ENABLE;
        f->id = HAAC_CAN_COMMAND_FRAME_ID + can->offset;
        f->dlc = HAAC_CAN_COMMAND_LENGTH;
        (void)haac_can_command_pack(f->data, &c, sizeof f->data);
        host_enabled = 1u;
        can->rx_frames++;
        return HAAC_OK;
    }
    memset(&s, 0, sizeof s);
    s.q = (int32_t)(host_sets * QEMU_DQ_Q16);
    s.qdot = QEMU_QDOT_Q16 / 4;
    s.seq = (uint8_t)host_sets;
    f->id = HAAC_CAN_SENSOR_J1_FRAME_ID + can->offset + host_frame;
    f->dlc = HAAC_CAN_SENSOR_J1_LENGTH;
    (void)haac_can_sensor_j1_pack(f->data, &s, sizeof f->data);
    if (++host_frame == 2u) {
        host_frame = 0u;
        host_sets++;
        host_tick_done = 1u;
    }
    can->rx_frames++;
    return HAAC_OK;
}
