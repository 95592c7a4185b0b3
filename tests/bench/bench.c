/*
 * bench.c - instructions per control step of HAAC, PD-AC and SM-AC over the
 * paper's case 3 run: eq. (23) trajectory, eq. (24) initial state, the
 * disturbance of eq. (26), 800 Hz, closed loop on the double-precision 2-link
 * plant of tests/unit/arm2_plant.h (same plant as the unit tests), paper
 * presets. One numeric backend per build (HAAC_NUM_FIXED=0/1).
 *
 * Two regions are measured at every step k:
 *   ctrl_step   the controller alone (eqs. 4-9, 29): what the targets
 *               (<= 1000 instructions float/M4, <= 1500 fixed/M3) are about
 *   backend_step     the backend step the drive calls each tick: Q16.16 wire
 *               samples in, trajectory at step k, ctrl_step, Q16.16 out
 * Both run on identical state (the bench keeps its own cfg/state next to the
 * backend context) and the torques are checked to agree.
 * The plant, the sample conversion and the bookkeeping are outside the
 * regions. Output: one line per controller and region,
 *   BENCH target=T backend=B ctrl=C region=R steps=N min=.. median=.. max=.. mean=..
 * (the host build prints no counts: callgrind's dumps carry them).
 *
 * Build knobs: BENCH_SECONDS (10), BENCH_SUBSTEPS (plant RK4 substeps, 2),
 * BENCH_STEPS and BENCH_KINDS (the short profiling run, mk/qemu_profile.py).
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "ctrl.h"
#include "traj.h"
#include "ctrl_backend.h"
#include "arm2_plant.h"
#include "bench_clock.h"

#ifndef BENCH_SECONDS
#define BENCH_SECONDS 10
#endif
#ifndef BENCH_SUBSTEPS
#define BENCH_SUBSTEPS 2
#endif
/* Host (callgrind) only: measure every BENCH_STRIDE-th step; a dump per
 * measured region costs ~1 ms of valgrind time, and 48000 of them take
 * minutes. The emulated targets measure every step. */
#ifndef BENCH_STRIDE
#if defined(BENCH_HOST)
#define BENCH_STRIDE 8u
#else
#define BENCH_STRIDE 1u
#endif
#endif
#ifndef BENCH_TARGET_NAME
#define BENCH_TARGET_NAME "?"
#endif
#define BENCH_RATE_HZ 800
#ifndef BENCH_STEPS
#define BENCH_STEPS (BENCH_SECONDS * BENCH_RATE_HZ)
#endif
/* controllers measured: the first BENCH_KINDS of the registry's laws (the
 * profiling build runs HAAC only, for a few steps) */
#ifndef BENCH_KINDS
#define BENCH_KINDS CTRL_KIND_COUNT
#endif

#if HAAC_NUM_FIXED
#define BENCH_BACKEND ctrl_backend_q16
#else
#define BENCH_BACKEND ctrl_backend_f32
#endif

/* the registry's names (firmware/proto/haac_registry.toml) */
static const char *const kind_name[CTRL_KIND_COUNT] = CTRL_KIND_NAMES;

#if !defined(BENCH_HOST)
static uint32_t counts_ctrl[BENCH_STEPS];
static uint32_t counts_be[BENCH_STEPS];
static uint32_t bench_empty_counts;

static int cmp_u32(const void *a, const void *b)
{
    uint32_t x = *(const uint32_t *)a;
    uint32_t y = *(const uint32_t *)b;
    return x < y ? -1 : (x > y ? 1 : 0);
}

static uint32_t insn_of(uint32_t counts)
{
    uint32_t c = counts > bench_empty_counts ? counts - bench_empty_counts : 0u;
    return bench_counts_to_insn(c);
}

static void report(const char *kind, const char *region, uint32_t *counts, uint32_t n)
{
    uint64_t sum = 0;
    uint32_t i;

    for (i = 0; i < n; i++) {
        counts[i] = insn_of(counts[i]);
        sum += counts[i];
    }
    qsort(counts, n, sizeof counts[0], cmp_u32);
    printf("BENCH target=%s backend=%s ctrl=%s region=%s steps=%lu min=%lu median=%lu max=%lu "
           "mean=%lu\n",
           BENCH_TARGET_NAME, BENCH_BACKEND.name, kind, region, (unsigned long)n,
           (unsigned long)counts[0], (unsigned long)counts[n / 2], (unsigned long)counts[n - 1],
           (unsigned long)((sum + n / 2) / n));
}

/* Exactly 4096 NOPs and the return: with the call, 4098 instructions. */
__attribute__((naked, noinline)) static void bench_nops(void)
{
    __asm volatile(".rept 4096\n\tnop\n\t.endr\n\tbx lr");
}

/* The instruction count of a region of known length: checks that the
 * emulator runs with the -icount shift this build assumes. */
static int calibrate(void)
{
    bench_mark_t m;
    uint32_t c_empty;
    uint32_t c_nops;
    uint32_t insn;

    BENCH_BEGIN(m);
    c_empty = BENCH_END(m, "empty");
    bench_empty_counts = c_empty;
    BENCH_BEGIN(m);
    bench_nops();
    c_nops = BENCH_END(m, "nops");
    insn = insn_of(c_nops);
    printf("BENCH-CAL target=%s empty=%lu counts call+4096 nops+return=4098 measured=%lu "
           "instructions (icount shift %d, SysTick %lu Hz)\n",
           BENCH_TARGET_NAME, (unsigned long)c_empty, (unsigned long)insn, BENCH_ICOUNT_SHIFT,
           (unsigned long)BENCH_SYSTICK_HZ);
    return insn + 2u >= 4098u && insn <= 4098u + 2u; /* +-2: register reuse around the reads */
}
#endif

static int run_kind(ctrl_kind_t kind)
{
    ctrl_params_t p;
    traj_params_t tp;
    static ctrl_ctx_t ctx;
    ctrl_cfg_t cfg;
    ctrl_state_t st;
    traj_cfg_t tc;
    arm2_plant_t plant;
    double h;
    uint32_t k;
    uint32_t mismatches = 0;
    uint32_t errors = 0;
    char label_ctrl[32];
    char label_backend[32];

    if (ctrl_params_preset(&p, kind, MODEL_ARM2, CTRL_PRESET_PAPER) != HAAC_OK) {
        return 1;
    }
    traj_params_paper(&tp);
    if (BENCH_BACKEND.configure(&ctx, &p, &tp) != HAAC_OK || ctrl_cfg_init(&cfg, &p) != HAAC_OK ||
        ctrl_state_init(&cfg, &st) != HAAC_OK || traj_init(&tc, &tp, cfg.n, cfg.period_us) != HAAC_OK) {
        printf("bench: configuration of %s failed\n", kind_name[kind]);
        return 1;
    }
    snprintf(label_ctrl, sizeof label_ctrl, "ctrl_step %s", kind_name[kind]);
    snprintf(label_backend, sizeof label_backend, "backend_step %s", kind_name[kind]);
    h = (double)p.period_us * 1e-6;
    arm2_plant_init(&plant);
    for (k = 0; k < BENCH_STEPS; k++) {
        ctrl_sample_t in;
        ctrl_result_t res;
        ctrl_in_t ci;
        ctrl_out_t co;
        double tau[2];
        bench_mark_t m;
        uint32_t c_be;
        uint32_t c_ctrl;
        haac_err_t e1;
        haac_err_t e2;
        int i;

        memset(&in, 0, sizeof in);
        memset(&ci, 0, sizeof ci);
        for (i = 0; i < 2; i++) {
            in.q_q16[i] = arm2_to_q16(plant.q[i]);
            in.qdot_q16[i] = arm2_to_q16(plant.qd[i]);
            ci.q[i] = num_from_q16(in.q_q16[i]);
            ci.qdot[i] = num_from_q16(in.qdot_q16[i]);
        }
        traj_eval(&tc, k, &ci);

        if (k % BENCH_STRIDE == 0u) {
            BENCH_BEGIN(m);
            e1 = BENCH_BACKEND.step(&ctx, k, &in, &res);
            c_be = BENCH_END(m, label_backend);
            BENCH_BEGIN(m);
            e2 = ctrl_step(&cfg, &st, &ci, &co);
            c_ctrl = BENCH_END(m, label_ctrl);
        } else {
            e1 = BENCH_BACKEND.step(&ctx, k, &in, &res);
            e2 = ctrl_step(&cfg, &st, &ci, &co);
            c_be = c_ctrl = 0u;
        }
#if !defined(BENCH_HOST)
        counts_be[k] = c_be;
        counts_ctrl[k] = c_ctrl;
#else
        (void)c_be;
        (void)c_ctrl;
#endif
        if (e1 != HAAC_OK || e2 != HAAC_OK) {
            errors++;
        }
        for (i = 0; i < 2; i++) {
            if (num_to_q16(co.torque_nm[i]) != res.torque_q16[i]) {
                mismatches++;
            }
            tau[i] = res.torque_q16[i] / 65536.0;
        }
        arm2_plant_step(&plant, tau, h, BENCH_SUBSTEPS);
    }
    printf("BENCH-RUN target=%s backend=%s ctrl=%s steps=%lu errors=%lu mismatches=%lu "
           "final_e=[%.3g %.3g] rad\n",
           BENCH_TARGET_NAME, BENCH_BACKEND.name, kind_name[kind], (unsigned long)BENCH_STEPS,
           (unsigned long)errors, (unsigned long)mismatches,
           plant.q[0] - sin(6.283185307179586 * BENCH_STEPS / BENCH_RATE_HZ),
           plant.q[1] - cos(6.283185307179586 * BENCH_STEPS / BENCH_RATE_HZ));
#if !defined(BENCH_HOST)
    report(kind_name[kind], "ctrl_step", counts_ctrl, BENCH_STEPS);
    report(kind_name[kind], "backend_step", counts_be, BENCH_STEPS);
#endif
    return (errors != 0u || mismatches != 0u) ? 1 : 0;
}

int main(void)
{
    int rc = 0;
    int kind;

#if defined(BENCH_HOST)
    {
        /* the cost of the client requests themselves, subtracted by
         * mk/bench_callgrind.py */
        bench_mark_t m;
        BENCH_BEGIN(m);
        (void)BENCH_END(m, "empty");
    }
#else
    bench_clock_init();
#ifndef BENCH_CHECK_CAL
#define BENCH_CHECK_CAL 1 /* 0: the profiling run, which has no -icount */
#endif
    if (!calibrate() && BENCH_CHECK_CAL) {
        printf("bench: the emulator does not run with -icount shift=%d; counts invalid\n",
               BENCH_ICOUNT_SHIFT);
        return 2;
    }
#endif
    for (kind = 0; kind < BENCH_KINDS; kind++) {
        rc |= run_kind((ctrl_kind_t)kind);
    }
    return rc;
}
