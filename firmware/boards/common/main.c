/*
 * main.c - the drive image of every board on the STM32 drivers (the board's
 * facts: board.h): bring-up, boot report, main loop.
 *
 * Contexts (irq.h for the priorities):
 *   TIM2 tick ISR   port_app_tick(): drain the CAN RX ring into the
 *                   application, then one control period (the drive kicks
 *                   the watchdog from it)
 *   EXTI4 ISR       port_app_accel_ready(): hand the data-ready event on
 *   main            boot, then WFI; on each wake-up set the CAN filters if
 *                   the drive's node or protocol changed, run the update's flash
 *                   work and the erase after a store, print a status line once
 *                   a second, with the SysTick cycles of the tick ISR's work
 *                   (last, max per second): on hardware, the measured cycles
 *                   per control period
 * A CPU fault or a watchdog reset of a previous run (fault.c's no-init
 * records) boots the drive into a latched FAULT (HardFault, Watchdog),
 * reported on the bus; ClearFault ends it and the records are forgotten.
 */
#include <stddef.h>
#include <string.h>
#include "stm32f4_regs.h"
#include "board.h"
#include "rcc.h"
#include "usart.h"
#include "bxcan.h"
#include "tim.h"
#include "spi_adxl345.h"
#include "iwdg.h"
#include "gpio_power.h"
#include "fault.h"
#include "cycles.h"
#include "irq.h"
#include "config.h"
#include "drive.h"
#include "flash_nvm.h"
#include "flash_slot.h"
#include "update.h"
#include "gen/haac_can.h"
#include "gen/haac_layout.h"

#define PORT_CAN_DRAIN_MAX 16u /* frames per tick: bounds the tick ISR */

/* No acceptance filter until the drive chose its node and protocol
 * (follow_node): the bus is up for the boot report, nothing is received.
 * The bit rate: the stored 0x2005 (boot_store), else 1 Mbit/s. */
static port_can_config_t port_can_cfg = {1000000u, 0u, {{0u, 0u}}};
HAAC_STATIC_ASSERT(HAAC_CAN_SENSOR_J2_FRAME_ID == (HAAC_CAN_SENSOR_J1_FRAME_ID | 1u), sensor_pair);
HAAC_STATIC_ASSERT((HAAC_CAN_PARAM_SET_FRAME_ID & 0x7FCu) == HAAC_CAN_COMMAND_FRAME_ID &&
                       (HAAC_CAN_TRAJ_SET_FRAME_ID & 0x7FCu) == HAAC_CAN_COMMAND_FRAME_ID &&
                       (HAAC_CAN_PARAM_GET_FRAME_ID & 0x7FCu) == HAAC_CAN_COMMAND_FRAME_ID,
                   command_block);
HAAC_STATIC_ASSERT((HAAC_CAN_UPDATE_DATA_FRAME_ID & 0x7FCu) == HAAC_CAN_UPDATE_BEGIN_FRAME_ID &&
                       (HAAC_CAN_UPDATE_END_FRAME_ID & 0x7FCu) == HAAC_CAN_UPDATE_BEGIN_FRAME_ID,
                   update_block);
/* every node's blocks stay aligned for the masks */
HAAC_STATIC_ASSERT(HAAC_CAN_NODE_STRIDE % 4u == 0u, stride_keeps_blocks);

static drive_t port_drive;
/* the firmware update and this image's confirm (firmware/app/update.c) */
static update_t port_update;
/* cycles of the tick ISR's work (CAN drain + drive_on_tick), SysTick */
static volatile uint32_t tick_cyc_max;
static volatile uint32_t tick_cyc_last;
static volatile uint8_t tick_cyc_reset;
/* the post-mortem record: the last periods before a fault, a HardFault or a
 * watchdog reset, in no-init RAM (docs/trace.md) */
#if HAAC_TRACE
__attribute__((section(".noinit"))) static trace_pm_t port_pm;
#define PORT_PM (&port_pm)
#else
#define PORT_PM NULL
#endif
static drive_hal_t port_drive_hal = {&port_can, &port_tick, &port_accel, &port_wdg, &port_power, PORT_PM,
#if HAAC_CANOPEN
                                     /* the stored parameters in flash sectors 2 and 3 (flash_nvm.c) */
                                     &port_nvm,
#endif
                                     NULL};

void port_app_tick(void)
{
    /* static: this ISR never nests with itself, and the frame buffer stays
     * off the stack of the control path */
    static hal_can_frame_t f;
    uint32_t c0 = port_cycles_now();
    uint32_t cyc;
    uint32_t n;

    for (n = 0; n < PORT_CAN_DRAIN_MAX && hal_can_recv(&port_can, &f) == HAAC_OK; n++) {
        drive_on_frame(&port_drive, &f);
    }
    drive_on_tick(&port_drive);
    port_accel_poll(&port_accel);
    cyc = port_cycles_between(c0, port_cycles_now());
    if (tick_cyc_reset || cyc > tick_cyc_max) {
        tick_cyc_reset = 0u;
        tick_cyc_max = cyc;
    }
    tick_cyc_last = cyc;
}

void port_app_accel_ready(void) { drive_on_accel_ready(&port_drive); }

static port_can_filter_t filter_of(uint32_t id, uint32_t mask)
{
    port_can_filter_t f;

    f.id = (uint16_t)id;
    f.mask = (uint16_t)mask;
    return f;
}

/* The receive filters of node_id and protocol (the drive's) into f: the
 * host-to-drive frames of haac.dbc that this port handles, on its node's
 * identifiers (AccelIn is for ports without a local sensor), or CANopen's
 * (docs/mcu.md, "Receive filters"); returns their count. */
static uint32_t node_filters(uint32_t node_id, drive_protocol_t protocol, port_can_filter_t *f)
{
    uint32_t n = 0u;

    (void)node_id; /* the drive's: its identifiers come from the drive */
#if HAAC_CANOPEN
    if (protocol == DRIVE_PROTOCOL_CANOPEN) {
        /* NMT, SYNC, SDO request, the valid RPDOs, the consumed heartbeats */
        uint16_t id[PORT_CAN_MAX_FILTERS];
        uint32_t k = drive_canopen_rx_ids(&port_drive, id, PORT_CAN_MAX_FILTERS);
        for (n = 0u; n < k; n++) {
            f[n] = filter_of(id[n], 0x7FFu);
        }
        return n;
    }
#else
    (void)protocol;
#endif
    /* SensorJ1/J2; Command/ParamSet/TrajSet/ParamGet; SegmentInfo; UpdateBegin/Data/End, UpdateGroupData; the trace's requests */
    f[n++] = filter_of(drive_can_id(&port_drive, HAAC_CAN_SENSOR_J1_FRAME_ID), 0x7FEu);
    f[n++] = filter_of(drive_can_id(&port_drive, HAAC_CAN_COMMAND_FRAME_ID), 0x7FCu);
    f[n++] = filter_of(drive_can_id(&port_drive, HAAC_CAN_SEGMENT_INFO_FRAME_ID), 0x7FFu);
    f[n++] = filter_of(drive_can_id(&port_drive, HAAC_CAN_UPDATE_BEGIN_FRAME_ID), 0x7FCu);
    f[n++] = filter_of(HAAC_CAN_UPDATE_GROUP_DATA_FRAME_ID, 0x7FFu); /* node-independent: every drive's */
#if HAAC_TRACE
    f[n++] = filter_of(drive_can_id(&port_drive, HAAC_CAN_TRACE_CHANNEL_FRAME_ID), 0x7FCu); /* TraceChannel/Trigger/Arm/Read */
#endif
    return n;
}

/* The filters follow the drive's node and protocol (after drive_init, after
 * a CANopen reset that brought others from the store) and the COB-IDs its
 * CANopen node receives (changed over SDO). */
static void follow_node(void)
{
    static port_can_filter_t loaded[PORT_CAN_MAX_FILTERS];
    static uint32_t n_loaded = PORT_CAN_MAX_FILTERS + 1u; /* none loaded yet */
    port_can_filter_t f[PORT_CAN_MAX_FILTERS];
    uint8_t node_id = drive_node_id(&port_drive);
    drive_protocol_t protocol = drive_protocol(&port_drive);
    uint32_t n = node_filters(node_id, protocol, f);
    haac_err_t err;

    if (n == n_loaded && memcmp(f, loaded, n * sizeof f[0]) == 0) {
        return;
    }
    memcpy(loaded, f, n * sizeof f[0]);
    n_loaded = n;
    err = port_can_set_filters(&port_can, f, n);
    console_puts("can: filters of node ");
    console_put_u32(node_id);
    console_puts(protocol == DRIVE_PROTOCOL_CANOPEN ? ", CANopen: " : ", DBC: ");
    console_put_err(err);
    console_puts("\n");
}

static void report(const char *what, haac_err_t err, const char *if_failed);

#if HAAC_CANOPEN
/* the store's newest record (seq, copy) whose other copy is erased (prepare_next_store) */
static uint32_t prepared_seq;
static uint8_t prepared_copy = 0xFFu;
#endif

/* Before the CAN controller starts (nothing is received, no tick runs): the
 * bit rate stored in 0x2005 (set by SDO or LSS, in force from this reset on)
 * if it is one the drive takes, else 1 Mbit/s; and the copy the next store
 * writes erased now, so that the boot-up goes out only once the node can
 * receive and a store then programs only (docs/mcu.md, "A store and the bus"). */
static void boot_store(void)
{
#if HAAC_CANOPEN
    store_t st;
    uint8_t buf[CO_OD_MAX_SIZE];
    uint8_t len = 0u;
    haac_err_t err;

    memset(&st, 0, sizeof st);
    if (store_scan(&st, &port_nvm) != HAAC_OK || !st.valid) {
        return;
    }
    if (store_find(&st, &port_nvm, HAAC_OD_BIT_RATE_KBIT, 0u, buf, &len) && len == 2u &&
        drive_canopen_bit_rate_ok(co_get_u16(buf))) {
        port_can_cfg.bitrate_bps = 1000u * co_get_u16(buf);
    }
    err = store_prepare(&st, &port_nvm);
    if (err != HAAC_OK) {
        report("store: erasing the next copy", err, "the next store erases it");
        return;
    }
    prepared_seq = st.seq;
    prepared_copy = st.copy;
#endif
}

/* The heartbeat an erase keeps sending from RAM while it masks interrupts
 * (flash_nvm.h): the frame as of now, in bxCAN mailbox words. */
static port_flash_keep_t port_keep;

/* A frame's bxCAN mailbox words: TIR (TXRQ clear), TDTR, TDLR, TDHR. */
static void mailbox_words(const hal_can_frame_t *f, uint32_t w[4])
{
    uint32_t i;

    w[0] = f->id << CAN_TIR_STID_SHIFT;
    w[1] = f->dlc;
    w[2] = 0u;
    w[3] = 0u;
    for (i = 0u; i < 8u; i++) {
        w[2u + i / 4u] |= (uint32_t)f->data[i] << (8u * (i % 4u));
    }
}

static void keep_heartbeat(void)
{
    hal_can_frame_t f;
    uint32_t now_us = (uint32_t)hal_tick_now_us(&port_tick); /* TIM5's count */
    uint32_t period_ms = drive_heartbeat_frame(&port_drive, &f);
    uint32_t w[4];

    memset(&port_keep, 0, sizeof port_keep);
    mailbox_words(&f, w);
    port_keep.tir = w[0];
    port_keep.tdtr = w[1];
    port_keep.tdlr = w[2];
    port_keep.tdhr = w[3];
    port_keep.period_us = period_ms * 1000u;
    port_keep.last_us = now_us - drive_heartbeat_age_us(&port_drive); /* the next one a period after the drive's */
    port_keep.base_us = now_us;
    port_keep.uptime_base_ms = port_keep.tdhr;
    port_keep.tdhr_uptime = drive_protocol(&port_drive) == DRIVE_PROTOCOL_DBC; /* the DBC's UptimeMs, bytes 4-7 */
}

/* The erase is over: no keep frame any more, and the drive's heartbeat period
 * counts from the keep's last one (the tick did not run meanwhile). */
static void keep_end(void)
{
    uint32_t primask = irq_save();

    if (port_keep.sent > 0u) {
        drive_heartbeat_sent(&port_drive, reg_read(TIM_CNT(TIM5_BASE)) - port_keep.last_us);
        port_keep.sent = 0u;
    }
    port_flash_keep(NULL);
    irq_restore(primask);
}

#if defined(HAAC_UPDATE_HOLD_BYTES) && HAAC_UPDATE_HOLD_BYTES > 0
/* The update's data during the erase (flash_nvm.h, docs/update.md "Data
 * during the erase"): the F405's CCM RAM, the F205's SRAM (stm32f4.ld). */
#if defined(HAAC_PORT_BENCH) && HAAC_PORT_BENCH
static uint8_t hold_buf[HAAC_UPDATE_HOLD_BYTES];
#else
static uint8_t hold_buf[HAAC_UPDATE_HOLD_BYTES] __attribute__((section(".update_hold")));
#endif
static port_flash_hold_t port_hold;
#define HOLD_CHUNK_BYTES 28u             /* 7 words between two looks at the bus */
#define HOLD_DRAIN_LIMIT_US 2000000u     /* the last answers wait at most this for a mailbox */

static void hold_init(const update_hold_plan_t *p)
{
    uint32_t w[4];

    memset(&port_hold, 0, sizeof port_hold);
    port_hold.data_stid = p->data_id;
    port_hold.group_stid = p->group_id;
    port_hold.stop_stid[0] = p->control_id[0];
    port_hold.stop_stid[1] = p->control_id[1];
    port_hold.buf = hold_buf;
    port_hold.cap = sizeof hold_buf;
    port_hold.base = p->base;
    port_hold.total = p->total;
    port_hold.seq = p->seq;
    mailbox_words(&p->begin, w);
    port_hold.ack_tir = w[0];
    port_hold.ack_tdtr = w[1];
    port_hold.begin_tdlr = w[2];
    mailbox_words(&p->ack, w);
    port_hold.ack_tdlr = w[2];
    mailbox_words(&p->nak, w);
    port_hold.nak_tdlr = w[2];
    port_hold.begin_due = 1u;
}

/* A DBC transfer erasing: its begin ack goes out now, and the data the host
 * sends meanwhile waits in RAM. One section with interrupts masked: the
 * erase (sector by sector, the keep and the hold served from RAM), then
 * the held bytes programmed while the hold takes what still comes (it acks
 * only while the host's window fits), until all is programmed; the last
 * ack out, UpdateData goes on in the tick. */
static void update_erase_holding(void)
{
    update_hold_plan_t plan;
    uint32_t primask = irq_save();
    uint32_t done = 0u;
    uint32_t t0;

    if (!update_hold_plan(&port_update, &port_drive, &plan)) {
        irq_restore(primask);
        return;
    }
    hold_init(&plan);
    keep_heartbeat();
    port_keep.hold = &port_hold;
    port_flash_keep(&port_keep);
    port_flash_service(); /* the begin ack */
    while (port_update.state == UPDATE_ERASING) {
        update_poll(&port_update, &port_drive);
    }
    t0 = reg_read(TIM_CNT(TIM5_BASE));
    while (port_update.state == UPDATE_RECEIVING && done < port_hold.len) {
        uint32_t n = port_hold.len - done < HOLD_CHUNK_BYTES ? port_hold.len - done : HOLD_CHUNK_BYTES;
        if (update_hold_take(&port_update, &port_drive, &hold_buf[done], n) != HAAC_OK) {
            break;
        }
        done += n;
        port_flash_service(); /* more may come: the host's window past the last ack */
    }
    /* all held bytes programmed: acknowledged, and the bus left to the driver again */
    port_hold.closed = 1u;
    if (port_update.state == UPDATE_RECEIVING) {
        port_hold.ack_to = port_hold.base + port_hold.len;
    }
    while ((port_hold.acked_to != port_hold.ack_to || port_hold.nak_due || port_hold.begin_due) &&
           reg_read(TIM_CNT(TIM5_BASE)) - t0 < HOLD_DRAIN_LIMIT_US) {
        port_flash_service();
    }
    update_hold_done(&port_update, port_hold.seq, port_hold.nak_sent);
    port_keep.hold = NULL;
    keep_end();
    irq_restore(primask);
}
#endif

/* After a store (in the tick, programming only) the main loop erases the copy
 * the next one writes, so that no store erases inside the tick. The erase
 * masks every interrupt (flash_nvm.c) and keeps the heartbeat going: never
 * in RUN, the power stage off (docs/mcu.md, "A store and the bus"). */
static void prepare_next_store(void)
{
#if HAAC_CANOPEN
    uint32_t primask;
    haac_err_t err = HAAC_OK;
    int done = 0;
    drive_store_info_t si;

    drive_store_info(&port_drive, &si);
    if (!si.has_nvm || !si.valid || (si.seq == prepared_seq && si.copy == prepared_copy)) {
        return;
    }
    primask = irq_save(); /* the store and the state stay as checked */
    if (drive_store_preparable(&port_drive)) {
        (void)hal_power_set(&port_power, 0);
        keep_heartbeat();
        port_flash_keep(&port_keep);
        err = drive_store_prepare(&port_drive);
        keep_end();
        drive_store_info(&port_drive, &si);
        prepared_seq = si.seq;
        prepared_copy = si.copy;
        done = 1;
    }
    irq_restore(primask);
    if (done && err != HAAC_OK) {
        report("store: erasing the next copy", err, "the next store erases it");
    }
#endif
}

static void update_reset(void *ctx)
{
    (void)ctx;
    port_reset(); /* into the bootloader, which starts the new image on trial */
}

/* The running image (its slot from VTOR, which the bootloader set) and why
 * it runs (boot_report: on trial, or the other slot's revert). */
static void update_start(void)
{
    uint8_t running = port_slot_running(reg_read(SCB_VTOR));

    update_init(&port_update, port_slots, IMAGE_BOARD_ID, port_slot_vectors, image_public_key, running,
                boot_report(port_slots, running));
    port_update.reset = update_reset;
    port_drive_hal.update = update_ops(&port_update);
}

static void report_firmware(void)
{
    static const char *const reason_name[] = {"confirmed",
                                              "on trial",
                                              "reverted: the new image did not confirm",
                                              "reverted: watchdog reset on trial",
                                              "reverted: CPU fault on trial",
                                              "reverted: the new image does not verify",
                                              "refused: older than the confirmed image",
                                              "no image header (not started by the bootloader)"};
    const update_t *u = &port_update;

    console_puts("firmware: slot ");
    console_puts(u->running == 0u ? "A" : u->running == 1u ? "B" : "none");
    console_puts(", version ");
    console_put_u32(u->version >> 24);
    console_puts(".");
    console_put_u32((u->version >> 16) & 0xFFu);
    console_puts(".");
    console_put_u32(u->version & 0xFFFFu);
    console_puts(", ");
    console_puts((unsigned)u->reason < sizeof reason_name / sizeof reason_name[0] ? reason_name[u->reason] : "?");
    console_puts("\n");
}

static haac_err_t app_start(void)
{
    drive_config_t cfg;

    port_config_load(&cfg);
    console_puts("app: drive application on the ");
    console_puts(cfg.backend != NULL ? cfg.backend->name : "?");
    console_puts(" core (starts the tick and the watchdog)\n");
    return drive_init(&port_drive, &cfg, &port_drive_hal);
}

/* What BootInfo tells the host, on the console too: the node, the protocol
 * and where the parameters came from (the store's copies, docs/canopen.md). */
static void report_boot_info(void)
{
    uint32_t pm_periods;
    uint32_t pm_fault;
#if HAAC_CANOPEN
    /* BootInfo's ParamSource (store_source_t) */
    static const char *const src_name[] = {"defaults",          "copy A",   "copy B", "defaults (bad CRC)",
                                           "defaults (version)", "restored", "defaults (refused)"};
    drive_store_info_t st;
#endif

    console_puts("boot: node ");
    console_put_u32(drive_node_id(&port_drive));
    console_puts(drive_protocol(&port_drive) == DRIVE_PROTOCOL_CANOPEN ? ", CANopen" : ", DBC");
    console_puts(", parameters: ");
#if HAAC_CANOPEN
    drive_store_info(&port_drive, &st);
    if (!st.has_nvm) {
        console_puts("defaults (no store)");
    } else {
        console_puts((unsigned)st.source < sizeof src_name / sizeof src_name[0] ? src_name[st.source] : "?");
        if (st.valid) {
            console_puts(", record ");
            console_put_u32(st.seq);
        }
    }
#else
    console_puts("defaults (this image has no store)");
#endif
    console_puts("\n");
    pm_fault = drive_trace_pm_reason(&port_drive, &pm_periods);
    if (pm_fault != 0u) {
        console_puts("boot: post-mortem record of fault ");
        console_put_u32(pm_fault);
        console_puts(", ");
        console_put_u32(pm_periods);
        console_puts(" periods\n");
    }
}

static void app_status(void)
{
    static const char *const state_name[] = {"BOOT", "IDLE", "RUN", "FAULT"};
    drive_status_t st;
    port_can_stats_t cs;

    drive_status(&port_drive, &st);
    port_can_stats(&port_can, &cs);
    console_puts("status: state ");
    console_puts((unsigned)st.state < 4u ? state_name[st.state] : "?");
    console_puts(" ticks ");
    console_put_u32(st.ticks);
    console_puts(" steps ");
    console_put_u32(st.stats.steps);
    console_puts(" rx ");
    console_put_u32(cs.rx_frames);
    console_puts(" tx ");
    console_put_u32(cs.tx_frames);
    console_puts(" tx dropped ");
    console_put_u32(cs.tx_dropped);
    console_puts(" faults ");
    console_put_u32(st.stats.faults);
    console_puts(" tick cycles last ");
    console_put_u32(tick_cyc_last);
    console_puts(" max ");
    console_put_u32(tick_cyc_max);
    console_puts("\n");
    tick_cyc_reset = 1u;
}

static void report(const char *what, haac_err_t err, const char *if_failed)
{
    console_puts(what);
    console_puts(": ");
    console_put_err(err);
    if (err != HAAC_OK && if_failed != NULL) {
        console_puts(" - ");
        console_puts(if_failed);
    }
    console_puts("\n");
}

/* ppm as a percentage with two decimals */
static void put_ppm_percent(uint32_t ppm)
{
    uint32_t hundredths = (ppm + 50u) / 100u;

    console_put_u32(hundredths / 100u);
    console_puts(hundredths % 100u < 10u ? ".0" : ".");
    console_put_u32(hundredths % 100u);
    console_puts(" %");
}

static void report_can(const port_clocks_t *clk, haac_err_t err)
{
    port_can_timing_t t;

    port_can_timing(&port_can, &t);
    console_puts("can: ");
    console_put_err(err);
    console_puts(", ");
    console_put_u32(port_can_cfg.bitrate_bps / 1000u);
    console_puts(" kbit/s");
    if (t.tolerance_ppm != 0u) {
        console_puts(", ");
        console_put_u32(1u + t.bs1 + t.bs2);
        console_puts(" tq, sample point ");
        console_put_u32(t.sample_point_permille / 10u);
        console_puts(".");
        console_put_u32(t.sample_point_permille % 10u);
        console_puts(" %, SJW ");
        console_put_u32(t.sjw);
        console_puts(", oscillator tolerance +-");
        put_ppm_percent(t.tolerance_ppm);
    }
    if (err == HAAC_EUNSUPPORTED && t.tolerance_ppm != 0u) {
        console_puts(" - the clock runs from the HSI (+-");
        put_ppm_percent(clk->accuracy_ppm);
        console_puts("), more than the bit timing tolerates: the drive stays off the bus");
    } else if (err == HAAC_ETIMEOUT) {
        console_puts(" - the controller did not join the bus (no clock, or the bus held dominant): it stays off");
    } else if (err != HAAC_OK) {
        console_puts(" - no CAN: the drive stays off the bus");
    }
    console_puts("\n");
}

static void report_boot(const port_clocks_t *clk, uint32_t rst)
{
    static const char *const src_name[] = {"PLL from HSE", "PLL from HSI (HSE fallback)",
                                           "HSI 16 MHz (PLL fallback)"};
    const port_fault_record_t *fr = port_fault_previous();

    console_puts("\nhaac-drive " CHIP_NAME " ");
    console_puts(PORT_BACKEND.name);
    console_puts(" build " __DATE__ " " __TIME__ "\n");
    console_puts("clock: ");
    console_puts(src_name[clk->source]);
    console_puts(", sysclk ");
    console_put_u32(clk->sysclk_hz);
    console_puts(" Hz, pclk1 ");
    console_put_u32(clk->pclk1_hz);
    console_puts(", pclk2 ");
    console_put_u32(clk->pclk2_hz);
    if (clk->timeouts != 0u) {
        console_puts(", timeouts");
        if (clk->timeouts & CLK_TO_HSE) console_puts(" HSE");
        if (clk->timeouts & CLK_TO_HSI) console_puts(" HSI");
        if (clk->timeouts & CLK_TO_PLL) console_puts(" PLL");
        if (clk->timeouts & CLK_TO_FLASH) console_puts(" flash-latency");
        if (clk->timeouts & CLK_TO_SWITCH) console_puts(" switch");
    }
    console_puts("\nreset:");
    if (rst == 0u) console_puts(" (no flag)");
    if (rst & PORT_RESET_WATCHDOG) console_puts(" watchdog");
    if (rst & PORT_RESET_WINDOW_WATCHDOG) console_puts(" window-watchdog");
    if (rst & PORT_RESET_SOFTWARE) console_puts(" software");
    if (rst & PORT_RESET_POWER_ON) console_puts(" power-on");
    if (rst & PORT_RESET_PIN) console_puts(" pin");
    if (rst & PORT_RESET_BROWN_OUT) console_puts(" brown-out");
    if (rst & PORT_RESET_LOW_POWER) console_puts(" low-power");
    console_puts("\n");
    if (fr != NULL) {
        console_puts("previous fault: exception ");
        console_put_u32(fr->exception);
        console_puts(" pc ");
        console_put_hex32(fr->pc);
        console_puts(" cfsr ");
        console_put_hex32(fr->cfsr);
        console_puts(" hfsr ");
        console_put_hex32(fr->hfsr);
        console_puts(" count ");
        console_put_u32(fr->count);
        if ((fr->flags & PORT_FAULT_STACK_OVERFLOW) != 0u) {
            console_puts(" (main stack overflow)");
        }
        console_puts("\n");
    }
}

/* The fault a previous run left (a CPU fault record, a watchdog reset),
 * latched in the drive until the host clears it: 1 if there is one. */
static drive_fault_t boot_fault;

static void latch_boot_fault(void)
{
    uint32_t wdg_resets = 0u;
    uint32_t cause = port_boot_cause(&wdg_resets);
    const port_fault_record_t *fr = port_fault_previous();

    if ((cause & PORT_BOOT_HARD_FAULT) != 0u && fr != NULL) {
        boot_fault = DRIVE_FAULT_HARD;
        drive_fault(&port_drive, DRIVE_FAULT_HARD, (int32_t)fr->pc);
    } else if ((cause & PORT_BOOT_WATCHDOG) != 0u) {
        boot_fault = DRIVE_FAULT_WATCHDOG;
        drive_fault(&port_drive, DRIVE_FAULT_WATCHDOG, (int32_t)wdg_resets);
    } else {
        return;
    }
    console_puts("app: latched FAULT from the previous run (");
    console_puts(boot_fault == DRIVE_FAULT_HARD ? "HardFault" : "Watchdog");
    console_puts("), until ClearFault\n");
}

/* After ClearFault (the drive left that fault), forget the records. */
static void release_boot_fault(void)
{
    drive_status_t st;

    if (boot_fault == DRIVE_FAULT_NONE) {
        return;
    }
    drive_status(&port_drive, &st);
    if (st.state != DRIVE_FAULT || st.fault != boot_fault) {
        port_boot_cause_clear();
        boot_fault = DRIVE_FAULT_NONE;
    }
}

int main(void)
{
    port_clocks_t clk;
    uint32_t rst;
    uint64_t last_status_us;
    haac_err_t err;
    int app_ok;

    port_outputs_init(); /* gate driver off before anything else */
    rst = port_reset_latch(port_reset_cause());
    port_clock_init(&clk);
    port_cycles_init();
    console_init(&clk, BOARD_CONSOLE_BAUD);
    report_boot(&clk, rst);

    (void)port_wdg_init(&port_wdg, &clk);
    boot_store();
    err = port_can_init(&port_can, &clk, &port_can_cfg);
    report_can(&clk, err);
    (void)port_accel_init(&port_accel, &clk);
    err = port_accel_probe(&port_accel);
    report("accel", err, "ADXL345 not answering; vibration sampling unavailable");
    (void)port_tick_init(&port_tick, &clk);
    update_start();
    err = app_start(); /* sends the boot-up: the filters follow at once */
    follow_node();
    report("app", err, "control not running (outputs stay off)");
    app_ok = err != HAAC_EINVAL; /* the drive is usable (its configuration may be refused) */
    if (app_ok) {
        latch_boot_fault();
        update_send_info(&port_update, &port_drive); /* FirmwareInfo after BootInfo */
        report_boot_info(); /* after the filters: frames are received meanwhile */
        report_firmware();
    }

    console_puts("main loop\n");
    last_status_us = hal_tick_now_us(&port_tick);
    for (;;) {
        uint64_t now_us = hal_tick_now_us(&port_tick);

        release_boot_fault();
        follow_node();
        if (app_ok) {
#if defined(HAAC_UPDATE_HOLD_BYTES) && HAAC_UPDATE_HOLD_BYTES > 0
            update_erase_holding();
#endif
            if (port_update.state == UPDATE_ERASING) {
                keep_heartbeat(); /* the erase masks interrupts for up to 1 s a sector */
                port_flash_keep(&port_keep);
            }
            update_poll(&port_update, &port_drive); /* erase, verify, confirm: outside the tick */
            keep_end();
            prepare_next_store();
        }
        if (now_us - last_status_us >= 1000000u) {
            last_status_us = now_us;
            app_status();
        }
        cpu_wfi();
    }
}
