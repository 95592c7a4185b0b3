/*
 * bench_sync.c - instructions per SYNC cycle of the drive on CANopen: the
 * drive application and the stack of the image (HAAC_CANOPEN=1), node 1,
 * CSP, HAAC with the paper preset, the cyclic set of docs/canopen.md at
 * 800 Hz for the paper's case 3 (closed loop on tests/unit/arm2_plant.h):
 * per cycle the encoder's TPDO1/TPDO2 (the drive's RPDO3/RPDO4, node 0x10),
 * the master's RPDO2 (target positions), then SYNC.
 *
 * The region is drive_on_frame() of the SYNC frame: the synchronous RPDOs
 * applied, the 402 checks, the control step (drive_take_set, the backend's
 * step, the outputs into the dictionary), the synchronous TPDOs sampled and
 * queued (TPDO2: torques and statusword). The HAL is in memory here
 * (firmware/port/sil/hal_mem.h): the frames are queued into an array, not
 * into bxCAN's mailboxes, and the receive path (the bxCAN ISR, the ring) is
 * outside. Output:
 *   BENCH target=T backend=B ctrl=haac region=sync_cycle steps=N min=.. median=.. max=.. mean=..
 *   (built for the host with BENCH_HOST: callgrind counts, mk/bench_callgrind.py prints them)
 *   BENCH-SYNC target=T cycles=N steps=S tpdo2=P errors=E final_e=[..] rad
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "drive.h"
#include "hal_mem.h"
#include "ctrl_backend.h"
#include "arm2_plant.h"
#include "bench_clock.h"

#ifndef BENCH_TARGET_NAME
#define BENCH_TARGET_NAME "?"
#endif
#ifndef BENCH_STEPS
#define BENCH_STEPS 8000u /* 10 s at 800 Hz */
#endif
#if HAAC_NUM_FIXED
#define BENCH_BACKEND ctrl_backend_q16
#else
#define BENCH_BACKEND ctrl_backend_f32
#endif
#define NODE 1u
#define ENCODER 0x10u
#define TXQ_LEN 64u

static hal_can_frame_t txq[TXQ_LEN];
static struct hal_can can;
static struct hal_tick tick;
static struct hal_accel accel;
static struct hal_power power;
static drive_t drive;
static uint32_t counts[BENCH_STEPS];
static uint32_t empty_counts;

/* ---- frames ---- */

static void put32(uint8_t *p, uint32_t v)
{
    p[0] = (uint8_t)v;
    p[1] = (uint8_t)(v >> 8);
    p[2] = (uint8_t)(v >> 16);
    p[3] = (uint8_t)(v >> 24);
}

static void frame(uint32_t id, uint8_t dlc, const uint8_t *data)
{
    hal_can_frame_t f;

    memset(&f, 0, sizeof f);
    f.id = id;
    f.dlc = dlc;
    memcpy(f.data, data, dlc);
    drive_on_frame(&drive, &f);
}

static void pdo_pair(uint32_t id, int32_t a, int32_t b)
{
    uint8_t d[8];

    put32(d, (uint32_t)a);
    put32(d + 4, (uint32_t)b);
    frame(id, 8u, d);
}

static int sdo_u32(uint16_t index, uint8_t sub, uint32_t v)
{
    uint8_t b[4];

    put32(b, v);
    return co_node_write(&drive.co.node, index, sub, b, 4u) == 0u ? 0 : 1;
}

static int32_t q16(double x) { return (int32_t)(x * 65536.0 + (x >= 0.0 ? 0.5 : -0.5)); }

/* the INTEGER24 at p, 2^-8 N m */
static double torque_of(const uint8_t *p)
{
    int32_t v = (int32_t)((uint32_t)p[0] | ((uint32_t)p[1] << 8) | ((uint32_t)p[2] << 16));
    if (v & 0x800000) {
        v -= 0x1000000;
    }
    return v / 256.0;
}

static int cmp_u32(const void *a, const void *b)
{
    uint32_t x = *(const uint32_t *)a;
    uint32_t y = *(const uint32_t *)b;
    return x < y ? -1 : (x > y ? 1 : 0);
}

/* The master's set-up (docs/canopen.md, "Using the drive from a master"),
 * through the dictionary's own access path; NMT start and the 402 path by
 * frames. */
static int set_up(void)
{
    static const uint8_t start[2] = {0x01u, NODE};
    static const uint16_t path[3] = {0x06u, 0x07u, 0x0Fu};
    drive_config_t cfg;
    drive_hal_t hal;
    int bad = 0;
    uint32_t i;

    hal_mem_can_init(&can, txq, TXQ_LEN);
    drive_config_default(&cfg, &BENCH_BACKEND);
    cfg.protocol = DRIVE_PROTOCOL_CANOPEN;
    cfg.node_id = NODE;
    memset(&hal, 0, sizeof hal);
    hal.can = &can;
    hal.tick = &tick;
    hal.accel = &accel;
    hal.power = &power;
    if (drive_init(&drive, &cfg, &hal) != HAAC_OK) {
        return 1;
    }
    /* RPDO3/RPDO4 on the encoder's TPDO1/TPDO2 (mapping: the default) */
    bad |= sdo_u32(0x1402u, 1u, 0x80000180u + ENCODER);
    bad |= sdo_u32(0x1402u, 1u, 0x00000180u + ENCODER);
    bad |= sdo_u32(0x1403u, 1u, 0x80000280u + ENCODER);
    bad |= sdo_u32(0x1403u, 1u, 0x00000280u + ENCODER);
    frame(0x000u, 2u, start);
    for (i = 0u; i < 3u; i++) {
        uint8_t d[3] = {(uint8_t)path[i], (uint8_t)(path[i] >> 8), 8u /* CSP */};
        frame(0x200u + NODE, 3u, d);
    }
    return bad || drive.state != DRIVE_RUN;
}

int main(void)
{
    arm2_plant_t plant;
    bench_mark_t m;
    uint64_t sum = 0u;
    uint32_t tpdo2 = 0u;
    uint32_t errors = 0u;
    uint32_t k;
    uint32_t i;

    bench_clock_init();
    BENCH_BEGIN(m);
    empty_counts = BENCH_END(m, "empty");
    if (set_up() != 0) {
        printf("bench: the drive did not reach OPERATION ENABLED in CSP (state %d)\n", (int)drive.state);
        return 1;
    }
    arm2_plant_init(&plant);
    for (k = 0u; k < BENCH_STEPS; k++) {
        double tau[2] = {0.0, 0.0};
        hal_can_frame_t s;
        uint32_t c;

        hal_mem_tick(&tick);
        drive_on_tick(&drive);
        pdo_pair(0x180u + ENCODER, q16(plant.q[0]), q16(plant.qd[0]));
        pdo_pair(0x280u + ENCODER, q16(plant.q[1]), q16(plant.qd[1]));
        pdo_pair(0x300u + NODE, q16(plant.q[0]), q16(plant.q[1]));
        hal_mem_can_init(&can, txq, TXQ_LEN); /* the cycle's frames from txq[0] */
        memset(&s, 0, sizeof s);
        s.id = 0x080u;
        s.dlc = 0u;
        BENCH_BEGIN(m);
        drive_on_frame(&drive, &s);
        c = BENCH_END(m, "sync_cycle haac");
        counts[k] = bench_counts_to_insn(c > empty_counts ? c - empty_counts : 0u);
        for (i = 0u; i < can.head; i++) {
            if (txq[i].id == 0x280u + NODE && txq[i].dlc == 8u) {
                tau[0] = torque_of(&txq[i].data[0]);
                tau[1] = torque_of(&txq[i].data[3]);
                tpdo2++;
                break;
            }
        }
        if (i == can.head) {
            errors++;
        }
        arm2_plant_step(&plant, tau, 1.25e-3, 2);
    }
    for (k = 0u; k < BENCH_STEPS; k++) {
        sum += counts[k];
    }
    qsort(counts, BENCH_STEPS, sizeof counts[0], cmp_u32);
    printf("BENCH-SYNC target=%s cycles=%lu steps=%lu tpdo2=%lu errors=%lu final_e=[%.3g %.3g] rad\n",
           BENCH_TARGET_NAME, (unsigned long)BENCH_STEPS, (unsigned long)drive.stats.steps,
           (unsigned long)tpdo2, (unsigned long)errors,
           plant.q[0] - sin(6.283185307179586 * BENCH_STEPS / 800.0),
           plant.q[1] - cos(6.283185307179586 * BENCH_STEPS / 800.0));
#if !defined(BENCH_HOST) /* on the host mk/bench_callgrind.py prints the counts */
    printf("BENCH target=%s backend=%s ctrl=haac region=sync_cycle steps=%lu min=%lu median=%lu max=%lu "
           "mean=%lu\n",
           BENCH_TARGET_NAME, BENCH_BACKEND.name, (unsigned long)BENCH_STEPS, (unsigned long)counts[0],
           (unsigned long)counts[BENCH_STEPS / 2u], (unsigned long)counts[BENCH_STEPS - 1u],
           (unsigned long)((sum + BENCH_STEPS / 2u) / BENCH_STEPS));
#endif
    return (errors != 0u || drive.stats.steps != BENCH_STEPS) ? 1 : 0;
}
