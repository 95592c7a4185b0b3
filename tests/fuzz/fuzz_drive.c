/*
 * fuzz_drive.c - libFuzzer harness over the drive's whole receive path:
 * raw CAN frame in -> validation -> command handling -> controller state ->
 * frames out, through the real application (firmware/app/drive.c) and the
 * in-memory HAL of the SIL port (firmware/port/sil: sil_init, sil_rx,
 * sil_tick, sil_tx_pop, sil_exchange). Nothing of the drive is re-implemented
 * here; three hooks give the harness its oracles:
 *
 *   - the link option -Wl,--wrap=drive_init routes sil_init()'s call of
 *     drive_init() through __wrap_drive_init() below, which keeps a pointer
 *     to the drive (read-only: configuration, state, set assembly, sampler), applies the
 *     options the SIL face does not expose (sensor plausibility checks,
 *     heartbeat period) and substitutes a *checking backend*;
 *   - the checking backend forwards configure/reset/set_traj/step to the
 *     real numeric backend (f32 or q16) and checks every step's input and
 *     output against the configuration the controller was configured with;
 *   - -Wl,--wrap=hal_can_send lets an input make the next Heartbeat sends
 *     fail (HAAC_EIO or HAAC_EOVERFLOW), to reach the CAN transmit-error
 *     path: an I/O error in RUN must fault the drive (CanTx) at the next tick.
 *     Only Heartbeats, so that no other frame the checks expect goes missing
 *     (send() treats every id alike).
 *
 * Input format (docs/fuzzing.md): 3 header bytes, then operations.
 *   byte 0  bit 0 numeric (0 f32, 1 q16)      bit 1 sync (0 tick, 1 sensor)
 *           bits 2-3 controller (mod 3)       bit 4 preset (0 paper, 1 production)
 *           bits 5-6 model (mod 3)            bit 7 wall-clock timeout 4000 ticks
 *                                                   (sensor sync; else = comm timeout)
 *   byte 1  comm timeout = 1 + byte periods
 *   byte 2  bits 0-2 period (us) = {1250, 1000, 625, 500, 250, 100, 99, 1251}[i]
 *                    (99 and 1251 are rejected: BOOT -> FAULT(Config))
 *           bits 3-4 heartbeat period (ms) = {100, 10, 1, 1000}[i]
 *           bits 5-6 sensor plausibility: drive defaults (jump 0.1 rad, frozen
 *                    20 sets) / off / tight (0.01 rad, 3) / jump 10 rad only
 *   then op = byte % OP_COUNT (10) followed by its arguments (missing bytes read 0):
 *   OP_FRAME     sel, dlc, data[8] (+ id u16 if sel >= 0xE0): any frame,
 *                id = known_ids[sel % N] or the raw 16-bit id; dlc 0..15
 *   OP_TICKS     n: 1 + n % 128 control periods
 *   OP_SENSOR    flags, seq, q1, qdot1, q2, qdot2 (int16 LE each): a sensor
 *                set (flags: bit0/1 leave out J1/J2, bit2 J2 first, bit3
 *                automatic next seq, bits 4-5 scale 2^4/2^8/2^16/2^12)
 *   OP_COMMAND   cmd, arg, value u32
 *   OP_PARAM     param_id, index, value f32
 *   OP_TRAJ      joint, field, value f32
 *   OP_ACCEL     seq u16, accel i32 (micro-g): an AccelIn frame
 *   OP_RUN       n, amp, freq: 1 + n % 64 steps of (next sensor set, tick)
 *                on a triangle-wave trajectory
 *   OP_EXCHANGE  tick, n_in, max_out, n_in % 4 records of 16 bytes: one
 *                sil_exchange() call
 *   OP_TXFAIL    b: the next 1 + b % 8 Heartbeat sends fail, with HAAC_EIO
 *                (b < 128) or HAAC_EOVERFLOW
 *
 * Invariants, checked after every event (frame, tick, exchange) and inside
 * every control step (see docs/fuzzing.md for the list); a violation prints
 * what failed and aborts, which libFuzzer reports as a crash with the input.
 */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "drive.h"
#include "proto.h"
#include "gen/haac_telem.h"
#include "sil.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
haac_err_t __real_drive_init(drive_t *d, const drive_config_t *cfg, const drive_hal_t *hal);
haac_err_t __wrap_drive_init(drive_t *d, const drive_config_t *cfg, const drive_hal_t *hal);
haac_err_t __real_hal_can_send(hal_can_t *can, const hal_can_frame_t *f);
haac_err_t __wrap_hal_can_send(hal_can_t *can, const hal_can_frame_t *f);

#define N_J HAAC_MAX_JOINTS

/* ------------------------------------------------------------------ checks */

/* Events (frames, ticks) per input: a tick costs a byte of input but a
 * whole period of checks; the budget keeps the slowest input near 50 ms.
 * 8192 events still reach the 4000-tick wall-clock timeout. */
#define EVENT_BUDGET 8192u
static uint32_t g_events;

static uint32_t g_op_index;
static int g_trace = -1; /* FUZZ_TRACE=1 in the environment: print state changes */
static const char *g_op_name = "init";

#define CHECK(cond, ...)                                                                     \
    do {                                                                                     \
        if (!(cond)) {                                                                       \
            fprintf(stderr, "fuzz_drive: invariant violated at op %u (%s): %s\n  ",         \
                    (unsigned)g_op_index, g_op_name, #cond);                                 \
            fprintf(stderr, __VA_ARGS__);                                                    \
            fprintf(stderr, "\n");                                                           \
            abort();                                                                         \
        }                                                                                    \
    } while (0)

/* ----------------------------------------------------- the checking backend */

typedef struct {
    const ctrl_backend_t *real;
    ctrl_backend_t face; /* what the drive is given: the real name, our functions */
    ctrl_params_t params; /* of the last successful configure */
    int configured;
    uint32_t steps_ok;
    uint32_t steps_err;
    uint32_t steps_since_cfg;
    /* successful steps of the current event, in order, for the frame checks */
    ctrl_result_t log[8];
    uint8_t log_seq[8];
    uint32_t n_log;
} checker_t;

static checker_t g_chk;
static drive_t *g_drive;      /* the drive inside the SIL instance */
static uint8_t g_plaus;       /* sensor plausibility mode (header byte 2) */
static uint8_t g_wall;        /* wall-clock timeout of sensor sync */
static uint32_t g_hb_ms;
/* transmit-error injection (OP_TXFAIL) */
static uint32_t g_txfail_n;
static haac_err_t g_txfail_err;
static uint32_t g_tx_injected;  /* sends failed on purpose, this input */
static int g_eio_pending;       /* an injected EIO since the last tick began */

/* shadow of the sensor frames the drive accepted in the current RUN session */
static int32_t g_sh_q[256][N_J];
static int32_t g_sh_qdot[256][N_J];
static uint8_t g_sh_valid[256]; /* joint bits: a frame of (seq, joint) may have been accepted */
static uint8_t g_sh_exact[256]; /* joint bits: and g_sh_q/qdot hold its values          */
static int g_in_exchange;       /* frames delivered in a batch: no per-frame shadow      */

static ctrl_ctx_t g_ctx_snap;

static int is_finite_f32(float x) { return isfinite(x) ? 1 : 0; }

static uint8_t model_n(model_id_t m) { return model_info(m) != NULL ? model_info(m)->n : 0u; }

static void step_uses_new_set(uint8_t seq);
static void session_start(void);

static haac_err_t chk_configure(ctrl_ctx_t *ctx, const ctrl_params_t *p, const traj_params_t *t)
{
    haac_err_t err = g_chk.real->configure(ctx, p, t);

    g_chk.configured = err == HAAC_OK;
    if (err == HAAC_OK) {
        /* Enable (or boot): the drive starts a new set assembly */
        memset(g_sh_valid, 0, sizeof g_sh_valid);
        memset(g_sh_exact, 0, sizeof g_sh_exact);
        session_start();
        g_chk.steps_since_cfg = 0;
        g_chk.params = *p;
        /* the configuration the drive runs with passed the parameter check */
        CHECK(ctrl_params_check(p) == HAAC_OK, "configured parameters fail ctrl_params_check");
        CHECK(traj_params_check(t) == HAAC_OK, "configured trajectory fails traj_params_check");
    }
    return err;
}

static haac_err_t chk_reset(ctrl_ctx_t *ctx) { return g_chk.real->reset(ctx); }

static haac_err_t chk_set_traj(ctrl_ctx_t *ctx, const traj_params_t *t)
{
    haac_err_t err = g_chk.real->set_traj(ctx, t);
    if (err == HAAC_OK) {
        CHECK(traj_params_check(t) == HAAC_OK, "trajectory accepted while running fails traj_params_check");
    }
    return err;
}

static haac_err_t chk_step(ctrl_ctx_t *ctx, uint32_t k, const ctrl_sample_t *in, ctrl_result_t *out)
{
    const ctrl_params_t *p = &g_chk.params;
    uint8_t n = model_n(p->model);
    uint8_t m = model_info(p->model) != NULL ? model_info(p->model)->m : 0u;
    uint8_t seq;
    haac_err_t err;
    uint8_t i;

    /* the drive steps only a configured controller, only in RUN */
    CHECK(g_drive != NULL && g_drive->state == DRIVE_RUN, "control step outside RUN (state %d)",
          g_drive != NULL ? (int)g_drive->state : -1);
    CHECK(g_chk.configured, "control step on a controller whose last configure failed");
    /* ... only on a complete set of accepted sensor frames of one sequence
     * number, exactly the values those frames carried ... */
    seq = g_drive->last_seq;
    CHECK(g_in_exchange || (g_sh_valid[seq] & ((1u << n) - 1u)) == ((1u << n) - 1u),
          "step on seq %u without an accepted frame of every joint (mask %#x)", seq, g_sh_valid[seq]);
    for (i = 0; i < n; i++) {
        CHECK(g_in_exchange || (g_sh_exact[seq] & (1u << i)) == 0u ||
                  (in->q_q16[i] == g_sh_q[seq][i] && in->qdot_q16[i] == g_sh_qdot[seq][i]),
              "joint %u: step input (%d, %d) differs from the frames of seq %u (%d, %d)", i,
              (int)in->q_q16[i], (int)in->qdot_q16[i], seq, (int)g_sh_q[seq][i], (int)g_sh_qdot[seq][i]);
        /* ... and within the configured input limits */
        CHECK(fabs((double)in->q_q16[i]) <= (double)p->q_limit_rad * 65536.0,
              "joint %u: q %d beyond q_limit %g rad", i, (int)in->q_q16[i], (double)p->q_limit_rad);
        CHECK(fabs((double)in->qdot_q16[i]) <= (double)p->qdot_limit_rad_s * 65536.0,
              "joint %u: qdot %d beyond qdot_limit %g rad/s", i, (int)in->qdot_q16[i],
              (double)p->qdot_limit_rad_s);
    }

    step_uses_new_set(seq);

    memcpy(&g_ctx_snap, ctx, sizeof g_ctx_snap);
    err = g_chk.real->step(ctx, k, in, out);
    if (err != HAAC_OK) {
        /* error contract (ctrl.h): zero torque, fault flag, state untouched */
        g_chk.steps_err++;
        for (i = 0; i < N_J; i++) {
            CHECK(out->torque_q16[i] == 0, "failed step (%d) with torque %d on joint %u", (int)err,
                  (int)out->torque_q16[i], i);
        }
        CHECK((out->flags & CTRL_OUT_FAULT) != 0u, "failed step (%d) without CTRL_OUT_FAULT", (int)err);
        CHECK(memcmp(&g_ctx_snap, ctx, sizeof g_ctx_snap) == 0, "failed step (%d) changed the controller state",
              (int)err);
        return err;
    }
    g_chk.steps_ok++;
    CHECK((out->flags & CTRL_OUT_FAULT) == 0u, "successful step with CTRL_OUT_FAULT");
    for (i = 0; i < N_J; i++) {
        double tau = (double)out->torque_q16[i];
        if (i >= n) {
            CHECK(out->torque_q16[i] == 0, "torque %d on joint %u the model does not have", (int)out->torque_q16[i], i);
            continue;
        }
        CHECK(is_finite_f32(out->s[i]) && is_finite_f32(out->kappa2[i]) && is_finite_f32(out->qd_rad[i]),
              "joint %u: non-finite s %g / kappa2 %g / qd %g", i, (double)out->s[i], (double)out->kappa2[i],
              (double)out->qd_rad[i]);
        CHECK(out->kappa2[i] >= 0.0f, "joint %u: negative kappa2 %g", i, (double)out->kappa2[i]);
        if ((p->features & CTRL_F_TORQUE_SAT) != 0u) {
            /* Q16.16 rounding of the limit: one LSB */
            CHECK(fabs(tau) <= (double)p->torque_max_nm[i] * 65536.0 + 1.0,
                  "joint %u: torque %.6f N m beyond the configured limit %g N m", i, tau / 65536.0,
                  (double)p->torque_max_nm[i]);
            CHECK((out->flags & CTRL_OUT_SAT(i)) == 0u || fabs(tau) >= (double)p->torque_max_nm[i] * 65536.0 - 1.0,
                  "joint %u: SAT flag with torque %.6f below the limit %g", i, tau / 65536.0,
                  (double)p->torque_max_nm[i]);
        } else {
            CHECK((out->flags & CTRL_OUT_SAT(i)) == 0u, "joint %u: SAT flag without CTRL_F_TORQUE_SAT", i);
        }
        if ((p->features & CTRL_F_KAPPA2_CAP) != 0u && p->kind == CTRL_HAAC) {
            CHECK((double)out->kappa2[i] <= (double)p->kappa2_max * (1.0 + 1e-6) + 2.0 / 65536.0,
                  "joint %u: kappa2 %g beyond the cap %g", i, (double)out->kappa2[i], (double)p->kappa2_max);
        }
    }
    for (i = 0; i < m; i++) {
        CHECK(is_finite_f32(out->p_hat[i]), "non-finite p_hat[%u] %g", i, (double)out->p_hat[i]);
        if ((p->features & CTRL_F_PROJECTION) != 0u && p->kind != CTRL_SMAC) {
            /* the estimate used in a step stays in the projection box
             * (Q16.16 / compensated-float rounding of the bounds allowed) */
            double lo = (double)p->p_min[i];
            double hi = (double)p->p_max[i];
            double tol = 1e-6 * (fabs(lo) > fabs(hi) ? fabs(lo) : fabs(hi)) + 2.0 / 65536.0;
            CHECK(g_chk.steps_since_cfg == 0u || ((double)out->p_hat[i] >= lo - tol && (double)out->p_hat[i] <= hi + tol),
                  "p_hat[%u] = %g outside the projection box [%g, %g] at step %u", i, (double)out->p_hat[i], lo,
                  hi, (unsigned)g_chk.steps_since_cfg);
        }
    }
    g_chk.steps_since_cfg++;
    if (g_chk.n_log < 8u) {
        g_chk.log[g_chk.n_log] = *out;
        g_chk.log_seq[g_chk.n_log] = seq;
    }
    g_chk.n_log++;
    return err;
}

haac_err_t __wrap_hal_can_send(hal_can_t *can, const hal_can_frame_t *f)
{
    if (g_txfail_n > 0u && f != NULL && f->id == HAAC_CAN_HEARTBEAT_FRAME_ID) {
        g_txfail_n--;
        g_tx_injected++;
        if (g_txfail_err == HAAC_EIO) {
            g_eio_pending = 1;
        }
        return g_txfail_err;
    }
    return __real_hal_can_send(can, f);
}

haac_err_t __wrap_drive_init(drive_t *d, const drive_config_t *cfg, const drive_hal_t *hal)
{
    drive_config_t c = *cfg;

    g_drive = d;
    memset(&g_chk, 0, sizeof g_chk);
    g_chk.real = cfg->backend;
    g_chk.face.name = cfg->backend->name;
    g_chk.face.configure = chk_configure;
    g_chk.face.reset = chk_reset;
    g_chk.face.set_traj = chk_set_traj;
    g_chk.face.step = chk_step;
    c.backend = &g_chk.face;
    switch (g_plaus) {
    case 1: c.sensor_jump_rad_q16 = 0u; c.sensor_frozen_sets = 0u; break;
    case 2: c.sensor_jump_rad_q16 = 655u; c.sensor_frozen_sets = 3u; break;
    case 3: c.sensor_jump_rad_q16 = 655360u; c.sensor_frozen_sets = 0u; break;
    default: break; /* the drive's defaults, as the SIL and Linux ports run */
    }
    c.comm_timeout_wall_periods = g_wall ? 4000u : 0u;
    c.heartbeat_period_ms = g_hb_ms;
    return __real_drive_init(d, &c, hal);
}

/* ------------------------------------------------------------ event checks */

/* short names of drive_state_t's values */
#define ST_IDLE DRIVE_IDLE
#define ST_RUN DRIVE_RUN
#define ST_FAULT DRIVE_FAULT

typedef struct {
    int ticks;
    int sensor_frames;
    int enable, disable, clear;
    uint32_t delivered;      /* frames that reached drive_on_frame */
    uint32_t single;         /* 1: exactly one frame, no tick      */
    /* Acks expected, in order: Ack.Cmd and Ack.Arg */
    uint8_t ack_cmd[8];
    uint8_t ack_arg[8];
    uint8_t ack_field[8];    /* TrajSet field (for the RUN rule)   */
    float ack_value[8];      /* ParamSet value                     */
    uint32_t n_ack;
} event_t;

typedef struct {
    sil_t *sil;
    uint8_t numeric;
    uint8_t sync;
    uint8_t n;
    drive_state_t state;
    uint32_t stats[DRIVE_STAT_COUNT];
    uint32_t popped;
    uint32_t steps_ok;
    /* RUN session: complete sets in order, one step per new set */
    uint8_t have_set_seq;
    uint8_t set_seq;     /* newest complete set */
    uint32_t sets_done;  /* complete sets seen (exchanges: at least one) */
    uint32_t sets_at_step;
    uint32_t ticks_no_set; /* ticks in RUN since Enable or the newest set */
    uint8_t auto_seq;
    uint32_t run_phase;
    /* accelerometer */
    int32_t accel_ug[65536];
    uint32_t accel_pushed;
    uint8_t accel_unknown[65536 / 8]; /* samples pushed inside an exchange */
    uint8_t have_batch;
    uint16_t batch_seq;
    drive_fault_t fault;
    uint32_t accel_last_index; /* + 1; 0 = none emitted */
} harness_t;

static harness_t g_h;

/* Before a sensor frame: the shadow of what the drive would take from it,
 * written tentatively (in sensor sync the step runs inside the delivery) and
 * undone afterwards unless the drive took the frame: it is then either in
 * the set being assembled (incoming_*), or it completed a set that became the
 * newest one (last_seq moved to its seq). Read from drive_t, not from the
 * drop counters: which counter a dropped or restarting frame bumps is the
 * application's choice, where the frame went is not. */
typedef struct {
    int active;
    uint8_t seq, joint, valid, exact;
    int32_t q, qdot;
    int32_t new_q, new_qdot;
    uint8_t had_last;
    uint8_t last_seq;
    uint8_t counted;  /* its completion already registered (by the step) */
} shadow_undo_t;

static shadow_undo_t *g_delivering; /* the sensor frame being delivered */

static int completes(const shadow_undo_t *u)
{
    const drive_t *d = g_drive;
    return d->have_last && d->last_seq == u->seq && !(u->had_last && u->last_seq == u->seq);
}

/* Enable (a successful configure): the drive restarts its set assembly. */
static void session_start(void)
{
    g_h.ticks_no_set = 0;
    g_h.have_set_seq = 0;
    g_h.sets_done = 0;
    g_h.sets_at_step = 0;
}

/* A set became the newest one: newer than the one before (modulo 256). */
static void set_completed(uint8_t seq)
{
    if (g_h.have_set_seq) {
        CHECK(proto_seq_newer(seq, g_h.set_seq), "set %u accepted after set %u", seq, g_h.set_seq);
        /* sequence-gap watchdog: more than comm_timeout lost sets is a fault */
        CHECK((uint8_t)(seq - g_h.set_seq) <= g_drive->cfg.comm_timeout_periods,
              "set %u accepted %u sets after %u (comm timeout %u)", seq, (unsigned)(uint8_t)(seq - g_h.set_seq),
              g_h.set_seq, (unsigned)g_drive->cfg.comm_timeout_periods);
    }
    g_h.ticks_no_set = 0;
    g_h.have_set_seq = 1;
    g_h.set_seq = seq;
    g_h.sets_done++;
}

/* A step: on the newest complete set, and on one not stepped before. Inside
 * an exchange the sets are not observed one by one: only the bookkeeping. */
static void step_uses_new_set(uint8_t seq)
{
    if (g_delivering != NULL && g_delivering->active && !g_delivering->counted && completes(g_delivering)) {
        /* sensor sync: the step runs inside the delivery of the frame that
         * completed its set */
        set_completed(g_delivering->seq);
        g_delivering->counted = 1;
    }
    if (!g_in_exchange) {
        CHECK(g_h.sets_done > g_h.sets_at_step, "second step on set %u", seq);
        CHECK(g_h.have_set_seq && seq == g_h.set_seq, "step on set %u, newest complete set %u", seq, g_h.set_seq);
    }
    g_h.sets_at_step = g_h.sets_done;
}

static const uint32_t known_ids[] = {
    HAAC_CAN_SENSOR_J1_FRAME_ID, HAAC_CAN_SENSOR_J2_FRAME_ID, HAAC_CAN_COMMAND_FRAME_ID,
    HAAC_CAN_PARAM_SET_FRAME_ID, HAAC_CAN_TRAJ_SET_FRAME_ID, HAAC_CAN_PARAM_GET_FRAME_ID,
    HAAC_CAN_ACCEL_IN_FRAME_ID, HAAC_CAN_SEGMENT_INFO_FRAME_ID, HAAC_CAN_TORQUE_FRAME_ID, HAAC_CAN_HEARTBEAT_FRAME_ID,
    HAAC_CAN_ACK_FRAME_ID, HAAC_CAN_DRIVE_FAULT_FRAME_ID, 0x000u, 0x7FFu,
};
#define N_KNOWN_IDS (sizeof known_ids / sizeof known_ids[0])

static int legal_transition(drive_state_t a, drive_state_t b, const event_t *ev)
{
    if (a == ST_IDLE && b == ST_RUN) {
        return ev->enable; /* RUN only entered by Enable from IDLE */
    }
    if (a == ST_RUN && b == ST_IDLE) {
        return ev->disable;
    }
    if (a == ST_RUN && b == ST_FAULT) {
        return ev->ticks > 0 || ev->sensor_frames > 0; /* timeout / control / CAN / sensor */
    }
    if (a == ST_FAULT && b == ST_IDLE) {
        return ev->clear; /* FAULT only left by ClearFault */
    }
    return 0;
}

static void read_stats(uint32_t *st)
{
    int i;
    for (i = 0; i < (int)DRIVE_STAT_COUNT; i++) {
        st[i] = sil_stat(g_h.sil, i);
    }
}

enum {
    S_RX_FRAMES, S_RX_UNKNOWN, S_RX_BAD_DLC, S_RX_BAD_RANGE, S_RX_STALE, S_RX_DUP, S_RX_REJECTED,
    S_RX_IGNORED, S_TX_FRAMES, S_TX_DROPPED, S_TX_TORQUE_DROPPED, S_STEPS, S_SENSOR_LATE, S_FAULTS
};
HAAC_STATIC_ASSERT(S_FAULTS + 1 == DRIVE_STAT_COUNT, stat_indices);

typedef struct {
    drive_state_t trace[64];
    uint32_t n_trace;
    uint32_t frames;
    uint32_t run_torques;
    uint32_t acks;
    uint32_t acks_bad;
    uint32_t to_fault;
    uint8_t telem_pending;   /* telemetry frames seen since the last torque */
    haac_telem_drive_t telem; /* their drive fields, gathered over the step's frames */
    drive_state_t start;   /* state before the event */
} out_summary_t;

static void record_state(out_summary_t *o, uint32_t st)
{
    CHECK(st <= 3u, "state field %u out of range", (unsigned)st);
    if (o->n_trace < 64u && (o->n_trace == 0 || o->trace[o->n_trace - 1] != (drive_state_t)st)) {
        o->trace[o->n_trace++] = (drive_state_t)st;
    }
}


/* Torque raw of a Q16.16 torque, computed independently of proto.c: the
 * nearest multiple of 2^-8 N m (halves up), clamped to the symmetric int24
 * range, so the sign always survives. */
static int32_t wire_torque(int32_t q16)
{
    double v = floor(((double)q16 + 128.0) / 256.0);
    if (v > 8388607.0) {
        v = 8388607.0;
    } else if (v < -8388607.0) {
        v = -8388607.0;
    }
    return (int32_t)v;
}

static void check_accel_batch(const struct haac_can_accel_batch_t *m)
{
    int16_t v[3];
    uint32_t k;

    v[0] = m->s0;
    v[1] = m->s1;
    v[2] = m->s2;
    if (g_h.have_batch) {
        uint16_t dseq = (uint16_t)(m->seq - g_h.batch_seq);
        CHECK(dseq >= 1u && dseq <= 32767u, "AccelBatch seq %u not after %u", m->seq, g_h.batch_seq);
    }
    g_h.have_batch = 1;
    g_h.batch_seq = m->seq;
    CHECK(v[0] != SAMPLER_NO_SAMPLE, "AccelBatch %u without its first sample", m->seq);
    for (k = 0; k < 3u; k++) {
        uint32_t idx = (uint32_t)m->seq + k; /* < 65536 samples per input: no wrap ambiguity */
        if (v[k] == SAMPLER_NO_SAMPLE) {
            continue;
        }
        CHECK(v[k] >= -32767 && v[k] <= 32767, "AccelBatch raw %d", v[k]);
        CHECK(idx < g_h.accel_pushed, "AccelBatch sample %u never signalled (%u pushed)", (unsigned)idx,
              (unsigned)g_h.accel_pushed);
        CHECK((g_h.accel_unknown[(idx & 0xFFFFu) / 8u] & (1u << (idx % 8u))) != 0u ||
                  v[k] == sampler_raw(g_h.accel_ug[idx & 0xFFFFu]),
              "AccelBatch sample %u: %d, pushed %d ug", (unsigned)idx, v[k], (int)g_h.accel_ug[idx & 0xFFFFu]);
        CHECK(idx + 1u > g_h.accel_last_index, "AccelBatch sample %u emitted twice or out of order", (unsigned)idx);
        g_h.accel_last_index = idx + 1u;
    }
}

/*
 * A telemetry frame (1), or 0 if id is none of the send list's. It must be the
 * next frame of the generated send list (haac_telem_frames: the table's order,
 * not the ids'), for a step whose torque follows; packed again from that
 * step's result as the checking backend logged it, with the drive's fields as
 * received, it must give the same bytes (every signal the table takes from
 * the result equals the step's, bit for bit), and its floats are finite.
 */
static int check_telemetry(out_summary_t *o, uint32_t id, uint32_t dlc, const uint8_t *data)
{
    uint32_t i = o->telem_pending;
    uint32_t j;
    ctrl_result_t got;
    uint8_t want[HAAC_TELEM_MAX_LENGTH];
    const ctrl_result_t *r = o->run_torques < 8u ? &g_chk.log[o->run_torques] : NULL;

    for (j = 0; j < HAAC_TELEM_FRAME_COUNT && haac_telem_frames[j].frame_id != id; j++) {
    }
    if (j == HAAC_TELEM_FRAME_COUNT) {
        return 0;
    }
    CHECK(j == i, "telemetry frame %#x out of order: frame %u of the send list, %u expected", (unsigned)id,
          (unsigned)j, (unsigned)i);
    CHECK(o->run_torques < g_chk.n_log, "telemetry without a step");
    memset(&got, 0, sizeof got);
    CHECK(haac_telem_unpack(i, data, (uint8_t)dlc, &got, &o->telem) == 0, "telemetry %#x does not unpack",
          (unsigned)id);
    o->telem_pending++;
    for (j = 0; j < HAAC_MAX_JOINTS; j++) {
        CHECK(is_finite_f32(got.s[j]) && is_finite_f32(got.kappa2[j]) && is_finite_f32(got.qd_rad[j]),
              "telemetry %#x not finite (joint %u)", (unsigned)id, (unsigned)j);
    }
    for (j = 0; j < HAAC_MAX_PARAMS; j++) {
        CHECK(is_finite_f32(got.p_hat[j]), "telemetry %#x not finite (P-hat %u)", (unsigned)id, (unsigned)j);
    }
    if (r != NULL) {
        CHECK(haac_telem_pack(i, r, &o->telem, want) == dlc && memcmp(want, data, dlc) == 0,
              "telemetry %#x differs from the step", (unsigned)id);
    }
    return 1;
}

/* One frame the drive sent. */
static void check_tx(out_summary_t *o, event_t *ev, uint32_t id, uint32_t dlc, const uint8_t *data)
{
    o->frames++;
    CHECK(dlc == 8u, "frame %#x with DLC %u (every drive frame has 8)", (unsigned)id, (unsigned)dlc);
    switch (id) {
    case HAAC_CAN_TORQUE_FRAME_ID: {
        struct haac_can_torque_t t;
        const ctrl_result_t *r;
        CHECK(haac_can_torque_unpack(&t, data, dlc) == 0, "Torque does not unpack");
        record_state(o, t.state);
        if (t.state != ST_RUN) {
            /* zero torque in every state but RUN */
            CHECK(t.tau1 == 0 && t.tau2 == 0, "Torque (%d, %d) in state %u", (int)t.tau1, (int)t.tau2, t.state);
            CHECK(t.sat1 == 0 && t.sat2 == 0, "SAT bits in state %u", t.state);
            CHECK(t.state != ST_FAULT || t.ctrl_fault == 1, "FAULT torque without CtrlFault");
            CHECK(o->telem_pending == 0u, "telemetry before a torque in state %u", t.state);
            break;
        }
        /* a control step: the result the checking backend saw, on the wire */
        CHECK(o->run_torques < g_chk.n_log, "RUN torque without a successful step (%u of %u)",
              (unsigned)o->run_torques, (unsigned)g_chk.n_log);
        r = o->run_torques < 8u ? &g_chk.log[o->run_torques] : NULL;
        CHECK(t.ctrl_fault == 0, "CtrlFault set in a RUN torque");
        if (r != NULL) {
            CHECK(t.seq == g_chk.log_seq[o->run_torques], "Torque seq %u, step used seq %u", t.seq,
                  g_chk.log_seq[o->run_torques]);
            CHECK(t.tau1 == wire_torque(r->torque_q16[0]), "Torque tau1 raw %d for a step torque of %d (Q16.16)",
                  (int)t.tau1, (int)r->torque_q16[0]);
#if N_J > 1
            CHECK(t.tau2 == wire_torque(r->torque_q16[1]), "Torque tau2 raw %d for a step torque of %d (Q16.16)",
                  (int)t.tau2, (int)r->torque_q16[1]);
#endif
            CHECK(t.sat1 == ((r->flags & CTRL_OUT_SAT(0)) != 0u) && t.sat2 == ((r->flags & CTRL_OUT_SAT(1)) != 0u),
                  "Torque SAT bits differ from the step's flags %#x", (unsigned)r->flags);
        }
        o->run_torques++;
        if ((g_chk.params.features & CTRL_F_TORQUE_SAT) != 0u) {
            /* torque limit on the wire: Torque raw is 2^-8 N m, rounded */
            CHECK(fabs((double)t.tau1) <= (double)g_chk.params.torque_max_nm[0] * 256.0 + 1.0,
                  "Torque tau1 %g N m beyond the limit %g", t.tau1 / 256.0, (double)g_chk.params.torque_max_nm[0]);
            CHECK(fabs((double)t.tau2) <= (double)g_chk.params.torque_max_nm[1] * 256.0 + 1.0,
                  "Torque tau2 %g N m beyond the limit %g", t.tau2 / 256.0, (double)g_chk.params.torque_max_nm[1]);
        }
        CHECK(o->telem_pending == 0u || o->telem_pending == HAAC_TELEM_FRAME_COUNT,
              "%u telemetry frames before a torque (the send list has %u)", o->telem_pending,
              (unsigned)HAAC_TELEM_FRAME_COUNT);
        if (o->telem_pending != 0u) {
            /* the drive's fields of the step's telemetry, whichever frames carry them */
            record_state(o, o->telem.state);
            CHECK(o->telem.state == ST_RUN, "telemetry in state %u", o->telem.state);
            CHECK(o->telem.numeric == g_h.numeric, "telemetry numeric %u", o->telem.numeric);
            CHECK(r == NULL || o->telem.seq == t.seq, "telemetry seq %u, torque seq %u", o->telem.seq, t.seq);
        }
        o->telem_pending = 0;
        break;
    }
    case HAAC_CAN_DRIVE_FAULT_FRAME_ID: {
        struct haac_can_drive_fault_t m;
        CHECK(haac_can_drive_fault_unpack(&m, data, dlc) == 0, "DriveFault does not unpack");
        record_state(o, m.state);
        CHECK(m.state == ST_FAULT, "DriveFault in state %u", m.state);
        CHECK(m.fault_code >= 1u && m.fault_code <= 8u, "DriveFault code %u", m.fault_code);
        break;
    }
    case HAAC_CAN_HEARTBEAT_FRAME_ID: {
        struct haac_can_heartbeat_t m;
        CHECK(haac_can_heartbeat_unpack(&m, data, dlc) == 0, "Heartbeat does not unpack");
        record_state(o, m.state);
        CHECK(m.numeric == g_h.numeric && m.sync == g_h.sync, "Heartbeat numeric %u sync %u", m.numeric, m.sync);
        CHECK((m.state == ST_FAULT) == (m.fault_code != 0u), "Heartbeat state %u with fault code %u", m.state,
              m.fault_code);
        break;
    }
    case HAAC_CAN_ACK_FRAME_ID: {
        struct haac_can_ack_t m;
        uint32_t i = o->acks;
        CHECK(haac_can_ack_unpack(&m, data, dlc) == 0, "Ack does not unpack");
        record_state(o, m.state);
        if (g_trace) {
            fprintf(stderr, "fuzz_drive: op %u (%s): Ack cmd %u result %d state %u arg %u value %g\n",
                    (unsigned)g_op_index, g_op_name, m.cmd, m.result, m.state, m.arg, (double)m.value);
        }
        o->acks++;
        CHECK(i < ev->n_ack, "Ack (cmd %u) without a command", m.cmd);
        CHECK(m.cmd == ev->ack_cmd[i] && m.arg == ev->ack_arg[i], "Ack cmd %u arg %u, expected %u %u", m.cmd,
              m.arg, ev->ack_cmd[i], ev->ack_arg[i]);
        CHECK(m.result <= 0 && m.result >= HAAC_EUNSUPPORTED, "Ack result %d", m.result);
        if (m.result != 0) {
            o->acks_bad++;
            break;
        }
        switch (m.cmd) {
        case PROTO_CMD_ENABLE: CHECK(m.state == ST_RUN, "Enable acked OK in state %u", m.state); break;
        case PROTO_CMD_DISABLE:
        case PROTO_CMD_CLEAR_FAULT:
        case PROTO_CMD_SELECT_CONTROLLER:
            CHECK(m.state == ST_IDLE, "command %u acked OK in state %u", m.cmd, m.state);
            break;
        case PROTO_ACK_PARAM_SET:
            /* docs/protocol.md: ParamSet accepted in IDLE only */
            CHECK(m.state == ST_IDLE, "ParamSet acked OK in state %u", m.state);
            CHECK(m.value == ev->ack_value[i], "ParamSet readback %g != %g", (double)m.value,
                  (double)ev->ack_value[i]);
            break;
        case PROTO_ACK_TRAJ_SET:
            /* IDLE only; the ramp rate also while running (docs/design.md) */
            CHECK(m.state == ST_IDLE || (m.state == ST_RUN && ev->ack_field[i] == PROTO_TRAJ_RATE_RAD_S),
                  "TrajSet field %u acked OK in state %u", ev->ack_field[i], m.state);
            break;
        default: break;
        }
        break;
    }
    case HAAC_CAN_ACCEL_BATCH_FRAME_ID: {
        struct haac_can_accel_batch_t m;
        CHECK(haac_can_accel_batch_unpack(&m, data, dlc) == 0, "AccelBatch does not unpack");
        check_accel_batch(&m);
        break;
    }
    case HAAC_CAN_ACCEL_STATUS_FRAME_ID: {
        struct haac_can_accel_status_t m;
        CHECK(haac_can_accel_status_unpack(&m, data, dlc) == 0, "AccelStatus does not unpack");
        CHECK(m.pending <= SAMPLER_RING_LEN, "AccelStatus pending %u", m.pending);
        CHECK(m.overruns <= m.produced, "AccelStatus overruns %u > produced %u", m.overruns, (unsigned)m.produced);
        break;
    }
    case HAAC_CAN_DRIVE_HEALTH_FRAME_ID: {
        struct haac_can_drive_health_t m;
        CHECK(haac_can_drive_health_unpack(&m, data, dlc) == 0, "DriveHealth does not unpack");
        /* the SIL bus has no errors and simulated time never overruns */
        CHECK(m.can_state == 0u && m.tec == 0u && m.rec == 0u && m.bus_off_count == 0u && m.err_passive_count == 0u,
              "DriveHealth reports CAN errors on an error-free bus (state %u tec %u rec %u)", m.can_state, m.tec,
              m.rec);
        CHECK(m.ctrl_overruns == 0u, "DriveHealth reports %u control overruns in simulated time", m.ctrl_overruns);
        break;
    }
    case HAAC_CAN_BOOT_INFO_FRAME_ID: {
        struct haac_can_boot_info_t m;
        CHECK(haac_can_boot_info_unpack(&m, data, dlc) == 0, "BootInfo does not unpack");
        CHECK(m.node_id == 1u && m.protocol == 0u, "BootInfo node %u protocol %u", m.node_id, m.protocol);
        break;
    }
    case HAAC_CAN_TRACE_ACK_FRAME_ID: {
        struct haac_can_trace_ack_t m;
        CHECK(haac_can_trace_ack_unpack(&m, data, dlc) == 0, "TraceAck does not unpack");
        CHECK(m.request >= 1u && m.request <= 8u && m.state <= 3u, "TraceAck request %u state %u", m.request,
              m.state);
        break;
    }
    case HAAC_CAN_TRACE_DATA_FRAME_ID: {
        struct haac_can_trace_data_t m;
        CHECK(haac_can_trace_data_unpack(&m, data, dlc) == 0, "TraceData does not unpack");
        break;
    }
    default: CHECK(check_telemetry(o, id, dlc, data), "the drive sent an unknown id %#x", (unsigned)id);
    }
}

static void begin_event(event_t *ev, out_summary_t *o)
{
    g_events++;
    memset(ev, 0, sizeof *ev);
    memset(o, 0, sizeof *o);
    o->start = g_h.state;
    g_chk.n_log = 0;
}

static void end_event(event_t *ev, out_summary_t *o)
{
    uint32_t st[DRIVE_STAT_COUNT];
    drive_state_t now = (drive_state_t)sil_state(g_h.sil);
    drive_state_t prev = g_h.state;
    uint32_t i;
    uint32_t id;
    uint32_t dlc;
    uint8_t buf[8];

    while (sil_tx_pop(g_h.sil, &id, &dlc, buf)) {
        check_tx(o, ev, id, dlc, buf);
    }
    CHECK(o->telem_pending == 0u, "telemetry without its torque");
    /* every well-formed command answered, in order, within the event */
    CHECK(o->acks == ev->n_ack, "%u Acks for %u commands", (unsigned)o->acks, (unsigned)ev->n_ack);
    /* the state trace: every change announced on the bus, every change legal */
    for (i = 0; i < o->n_trace; i++) {
        drive_state_t s = o->trace[i];
        if (s != prev) {
            CHECK(legal_transition(prev, s, ev), "transition %d -> %d (ticks %d, sensor %d, enable %d, "
                  "disable %d, clear %d)", (int)prev, (int)s, ev->ticks, ev->sensor_frames, ev->enable,
                  ev->disable, ev->clear);
            if (s == ST_FAULT) {
                o->to_fault++;
            }
            CHECK(!(prev == ST_FAULT && g_h.fault == DRIVE_FAULT_CONFIG), "FAULT(Config) left for state %d",
                  (int)s);
            if (g_trace) {
                fprintf(stderr, "fuzz_drive: op %u (%s): state %d -> %d, fault %d detail %d\n", (unsigned)g_op_index,
                        g_op_name, (int)prev, (int)s, (int)g_drive->fault, (int)g_drive->fault_detail);
            }
            prev = s;
        }
    }
    CHECK(prev == now, "state %d not announced on the bus (last announced %d)", (int)now, (int)prev);
    if (now == ST_FAULT) {
        CHECK(g_drive->fault != DRIVE_FAULT_NONE, "FAULT without a fault code");
        CHECK(o->to_fault > 0u || g_drive->fault == g_h.fault, "fault code changed in FAULT: %d -> %d",
              (int)g_h.fault, (int)g_drive->fault);
        CHECK(g_drive->fault != DRIVE_FAULT_CONFIG || g_h.state == ST_FAULT, "FAULT(Config) after boot");
    } else {
        CHECK(g_drive->fault == DRIVE_FAULT_NONE, "fault code %d in state %d", (int)g_drive->fault, (int)now);
    }

    /* counters: monotonic, and they account for this event */
    read_stats(st);
    for (i = 0; i < DRIVE_STAT_COUNT; i++) {
        CHECK(st[i] >= g_h.stats[i], "counter %s went back: %u -> %u", drive_stat_names[i],
              (unsigned)g_h.stats[i], (unsigned)st[i]);
    }
    CHECK(st[S_RX_FRAMES] - g_h.stats[S_RX_FRAMES] == ev->delivered, "rx_frames +%u for %u frames",
          (unsigned)(st[S_RX_FRAMES] - g_h.stats[S_RX_FRAMES]), (unsigned)ev->delivered);
    g_h.popped += o->frames;
    CHECK(st[S_TX_FRAMES] == g_h.popped, "tx_frames %u, %u frames on the bus", (unsigned)st[S_TX_FRAMES],
          (unsigned)g_h.popped);
    CHECK(st[S_TX_DROPPED] == g_tx_injected, "%u frames dropped, %u sends failed on purpose",
          (unsigned)st[S_TX_DROPPED], (unsigned)g_tx_injected);
    CHECK(st[S_TX_TORQUE_DROPPED] == 0u, "%u torque frames dropped (only Heartbeats fail on purpose)",
          (unsigned)st[S_TX_TORQUE_DROPPED]);
    CHECK(st[S_STEPS] - g_h.stats[S_STEPS] == o->run_torques, "steps +%u, %u RUN torques",
          (unsigned)(st[S_STEPS] - g_h.stats[S_STEPS]), (unsigned)o->run_torques);
    CHECK(g_chk.steps_ok - g_h.steps_ok == o->run_torques, "%u successful steps, %u RUN torques",
          (unsigned)(g_chk.steps_ok - g_h.steps_ok), (unsigned)o->run_torques);
    CHECK(st[S_FAULTS] - g_h.stats[S_FAULTS] == o->to_fault, "faults +%u, %u transitions to FAULT",
          (unsigned)(st[S_FAULTS] - g_h.stats[S_FAULTS]), (unsigned)o->to_fault);
    CHECK(st[S_RX_REJECTED] - g_h.stats[S_RX_REJECTED] == o->acks_bad, "rx_rejected +%u, %u refusals",
          (unsigned)(st[S_RX_REJECTED] - g_h.stats[S_RX_REJECTED]), (unsigned)o->acks_bad);
    if (ev->single) {
        uint32_t drops = (st[S_RX_UNKNOWN] - g_h.stats[S_RX_UNKNOWN]) + (st[S_RX_BAD_DLC] - g_h.stats[S_RX_BAD_DLC]) +
                         (st[S_RX_BAD_RANGE] - g_h.stats[S_RX_BAD_RANGE]) + (st[S_RX_STALE] - g_h.stats[S_RX_STALE]) +
                         (st[S_RX_IGNORED] - g_h.stats[S_RX_IGNORED]) + (st[S_RX_REJECTED] - g_h.stats[S_RX_REJECTED]);
        CHECK(drops <= 1u, "one frame counted %u times", (unsigned)drops);
    }
    if (ev->ticks == 0) {
        CHECK(st[S_SENSOR_LATE] == g_h.stats[S_SENSOR_LATE], "sensor_late without a tick");
    }
    /* steps happen where the sync mode says */
    if (o->run_torques > 0u) {
        CHECK(g_h.sync == DRIVE_SYNC_SENSOR ? ev->sensor_frames > 0 : ev->ticks > 0,
              "step in sync mode %u without its trigger", g_h.sync);
        CHECK(o->run_torques <= (uint32_t)(g_h.sync == DRIVE_SYNC_SENSOR ? ev->sensor_frames : ev->ticks),
              "%u steps for %d triggers", (unsigned)o->run_torques, ev->sensor_frames + ev->ticks);
    }
    memcpy(g_h.stats, st, sizeof st);
    g_h.steps_ok = g_chk.steps_ok;
    g_h.state = now;
    g_h.fault = g_drive->fault;
}

/* ------------------------------------------------------------- delivering */

/* Classify a frame before it goes to the bus: what the event may trigger and
 * which Ack it must produce. Returns 1 if it reaches drive_on_frame. */
static int note_frame(event_t *ev, uint32_t id, uint32_t dlc, const uint8_t *data)
{
    if (dlc > 15u) {
        return 0; /* sil_rx refuses it */
    }
    if (id == HAAC_CAN_ACCEL_IN_FRAME_ID) {
        return 0; /* the virtual accelerometer's data-ready, not the application */
    }
    ev->delivered++;
    if (id == HAAC_CAN_SENSOR_J1_FRAME_ID || id == HAAC_CAN_SENSOR_J2_FRAME_ID) {
        ev->sensor_frames++;
    }
    if (id == HAAC_CAN_COMMAND_FRAME_ID && dlc == HAAC_CAN_COMMAND_LENGTH && ev->n_ack < 8u) {
        ev->enable |= data[0] == PROTO_CMD_ENABLE;
        ev->disable |= data[0] == PROTO_CMD_DISABLE;
        ev->clear |= data[0] == PROTO_CMD_CLEAR_FAULT;
        ev->ack_cmd[ev->n_ack] = data[0];
        ev->ack_arg[ev->n_ack] = data[1];
        ev->n_ack++;
    } else if (id == HAAC_CAN_PARAM_SET_FRAME_ID && dlc == HAAC_CAN_PARAM_SET_LENGTH && ev->n_ack < 8u) {
        ev->ack_cmd[ev->n_ack] = PROTO_ACK_PARAM_SET;
        ev->ack_arg[ev->n_ack] = data[0];
        memcpy(&ev->ack_value[ev->n_ack], data + 2, 4);
        if (data[0] == PARAM_PERIOD_US || data[0] == PARAM_FEATURES || data[0] == PARAM_KAPPA2_SOURCE) {
            /* stored as uint32, read back as float of that */
            float v = ev->ack_value[ev->n_ack];
            ev->ack_value[ev->n_ack] = v >= 0.0f && v < 4294967040.0f ? (float)(uint32_t)v : v;
        }
        ev->n_ack++;
    } else if (id == HAAC_CAN_TRAJ_SET_FRAME_ID && dlc == HAAC_CAN_TRAJ_SET_LENGTH && ev->n_ack < 8u) {
        ev->ack_cmd[ev->n_ack] = PROTO_ACK_TRAJ_SET;
        ev->ack_arg[ev->n_ack] = data[1];
        ev->ack_field[ev->n_ack] = data[1];
        ev->n_ack++;
    } else if (id == HAAC_CAN_PARAM_GET_FRAME_ID && dlc == HAAC_CAN_PARAM_GET_LENGTH && ev->n_ack < 8u) {
        ev->ack_cmd[ev->n_ack] = PROTO_ACK_PARAM_GET; /* in any state */
        ev->ack_arg[ev->n_ack] = data[0];
        ev->n_ack++;
    }
    return 1;
}

static void shadow_before(shadow_undo_t *u, uint32_t id, uint32_t dlc, const uint8_t *data)
{
    int32_t qdot;

    u->active = 0;
    u->counted = 0;
    if ((id != HAAC_CAN_SENSOR_J1_FRAME_ID && id != HAAC_CAN_SENSOR_J2_FRAME_ID) || dlc != 8u) {
        return;
    }
    u->active = 1;
    u->joint = (uint8_t)(id - HAAC_CAN_SENSOR_J1_FRAME_ID);
    u->seq = data[7];
    u->valid = g_sh_valid[u->seq];
    u->exact = g_sh_exact[u->seq];
    u->q = g_sh_q[u->seq][u->joint];
    u->qdot = g_sh_qdot[u->seq][u->joint];
    u->had_last = g_drive->have_last;
    u->last_seq = g_drive->last_seq;
    u->new_q = (int32_t)((uint32_t)data[0] | ((uint32_t)data[1] << 8) | ((uint32_t)data[2] << 16) |
                         ((uint32_t)data[3] << 24));
    qdot = (int32_t)((uint32_t)data[4] | ((uint32_t)data[5] << 8) | ((uint32_t)data[6] << 16));
    if (qdot & 0x800000) {
        qdot -= 0x1000000;
    }
    u->new_qdot = qdot * 4;
    g_sh_q[u->seq][u->joint] = u->new_q;
    g_sh_qdot[u->seq][u->joint] = u->new_qdot;
    g_sh_valid[u->seq] = (uint8_t)(g_sh_valid[u->seq] | (1u << u->joint));
    g_sh_exact[u->seq] = (uint8_t)(g_sh_exact[u->seq] | (1u << u->joint));
}

static void shadow_after(const shadow_undo_t *u)
{
    const drive_t *d = g_drive;
    int completed;
    int pending;

    if (!u->active) {
        return;
    }
    completed = completes(u);
    pending = (d->dbc.incoming_mask & (1u << u->joint)) != 0u && d->dbc.incoming_seq == u->seq && d->dbc.incoming_q[u->joint] == u->new_q &&
              d->dbc.incoming_qdot[u->joint] == u->new_qdot;
    if (g_trace) {
        fprintf(stderr, "fuzz_drive: op %u (%s): sensor J%u seq %u -> %s (last_seq %u)\n", (unsigned)g_op_index,
                g_op_name, u->joint + 1u, u->seq, completed ? "set complete" : pending ? "pending" : "dropped",
                d->last_seq);
    }
    if (completed && !u->counted) {
        set_completed(u->seq);
    }
    if (completed || pending) {
        return;
    }
    g_sh_valid[u->seq] = u->valid;
    g_sh_exact[u->seq] = u->exact;
    g_sh_q[u->seq][u->joint] = u->q;
    g_sh_qdot[u->seq][u->joint] = u->qdot;
}

static void accel_before(uint32_t id, uint32_t dlc, const uint8_t *data, uint32_t *seen)
{
    *seen = g_drive->sampler.seen;
    if (id == HAAC_CAN_ACCEL_IN_FRAME_ID && dlc == HAAC_CAN_ACCEL_IN_LENGTH) {
        int32_t ug = (int32_t)((uint32_t)data[2] | ((uint32_t)data[3] << 8) | ((uint32_t)data[4] << 16) |
                               ((uint32_t)data[5] << 24));
        g_h.accel_ug[*seen & 0xFFFFu] = ug;
    }
}

static void accel_after(uint32_t seen_before)
{
    uint32_t seen = g_drive->sampler.seen;
    CHECK(seen - seen_before <= 1u, "one frame, %u accelerometer samples", (unsigned)(seen - seen_before));
    g_h.accel_pushed = seen;
}

/* One frame through sil_rx(), as its own event. */
static void rx_frame(uint32_t id, uint32_t dlc, const uint8_t *data)
{
    event_t ev;
    out_summary_t o;
    shadow_undo_t u;
    uint32_t seen;

    begin_event(&ev, &o);
    ev.single = 1;
    (void)note_frame(&ev, id, dlc, data);
    if (g_h.state == ST_RUN && dlc <= 15u) {
        shadow_before(&u, id, dlc, data);
    } else {
        u.active = 0;
    }
    accel_before(id, dlc, data, &seen);
    g_delivering = &u;
    (void)sil_rx(g_h.sil, id, dlc, data);
    g_delivering = NULL;
    accel_after(seen);
    shadow_after(&u);
    end_event(&ev, &o);
}

static void tick(void)
{
    event_t ev;
    out_summary_t o;
    int eio_before = g_eio_pending;

    begin_event(&ev, &o);
    ev.ticks = 1;
    g_eio_pending = 0; /* the tick consumes the drive's error flag first */
    sil_tick(g_h.sil);
    end_event(&ev, &o);
    if (eio_before && o.start == ST_RUN) {
        /* CAN I/O error -> FAULT(CanTx), zero torque (docs/design.md) */
        CHECK(g_h.state == ST_FAULT && g_drive->fault == DRIVE_FAULT_CAN_TX,
              "a send failed with EIO and the next tick left state %d, fault %d", (int)g_h.state,
              (int)g_drive->fault);
    }
    if (o.start == ST_RUN) {
        /* tick watchdog: comm_timeout periods (sensor sync: the wall-clock
         * limit if larger) without a new complete set -> FAULT */
        const drive_config_t *c = &g_drive->cfg;
        uint32_t limit = c->comm_timeout_periods;
        if (c->sync == DRIVE_SYNC_SENSOR && c->comm_timeout_wall_periods > limit) {
            limit = c->comm_timeout_wall_periods;
        }
        g_h.ticks_no_set++;
        CHECK(g_h.ticks_no_set < limit || g_h.state == ST_FAULT,
              "%u ticks without a new set (limit %u) and still in state %d", (unsigned)g_h.ticks_no_set,
              (unsigned)limit, (int)g_h.state);
    }
}

/* ------------------------------------------------------------ the input */

typedef struct {
    const uint8_t *p;
    size_t n;
} reader_t;

static uint8_t rd8(reader_t *r)
{
    uint8_t v = 0;
    if (r->n > 0u) {
        v = *r->p++;
        r->n--;
    }
    return v;
}

static uint16_t rd16(reader_t *r)
{
    uint16_t lo = rd8(r);
    return (uint16_t)(lo | (uint16_t)(rd8(r) << 8));
}

static uint32_t rd32(reader_t *r)
{
    uint32_t lo = rd16(r);
    return lo | ((uint32_t)rd16(r) << 16);
}

static void put32(uint8_t *p, uint32_t v)
{
    p[0] = (uint8_t)v;
    p[1] = (uint8_t)(v >> 8);
    p[2] = (uint8_t)(v >> 16);
    p[3] = (uint8_t)(v >> 24);
}

static void sensor_frame(uint8_t joint, uint8_t seq, int32_t q_q16, int32_t qdot_q16)
{
    uint8_t d[8];
    uint32_t raw = (uint32_t)(qdot_q16 / 4);

    put32(d, (uint32_t)q_q16);
    d[4] = (uint8_t)raw;
    d[5] = (uint8_t)(raw >> 8);
    d[6] = (uint8_t)(raw >> 16);
    d[7] = seq;
    rx_frame(HAAC_CAN_SENSOR_J1_FRAME_ID + joint, 8u, d);
}

enum { OP_FRAME, OP_TICKS, OP_SENSOR, OP_COMMAND, OP_PARAM, OP_TRAJ, OP_ACCEL, OP_RUN, OP_EXCHANGE, OP_TXFAIL,
       OP_COUNT };
static const char *const op_names[OP_COUNT] = {"frame", "ticks", "sensor", "command", "param",
                                               "traj",  "accel", "run",    "exchange", "txfail"};

static void op_sensor(reader_t *r)
{
    uint8_t flags = rd8(r);
    uint8_t seq = rd8(r);
    int32_t v[4];
    static const int shift[4] = {4, 8, 16, 12};
    int s = shift[(flags >> 4) & 3u];
    int k;
    int first = (flags & 4u) != 0u ? 1 : 0;

    for (k = 0; k < 4; k++) {
        v[k] = (int32_t)(int16_t)rd16(r);
        v[k] = (int32_t)((uint32_t)v[k] << s);
    }
    if (flags & 8u) {
        seq = ++g_h.auto_seq;
    }
    for (k = 0; k < 2; k++) {
        int j = k == 0 ? first : 1 - first;
        if (flags & (1u << j)) {
            continue;
        }
        sensor_frame((uint8_t)j, seq, v[2 * j], v[2 * j + 1]);
    }
}

static void op_run(reader_t *r)
{
    uint32_t n = 1u + rd8(r) % 64u;
    int32_t amp = rd8(r);
    uint32_t freq = 1u + rd8(r);
    uint32_t i;
    int j;
    int64_t rate = (int64_t)(1000000u / (g_drive->tick_period_us != 0u ? g_drive->tick_period_us : 1250u));

    for (i = 0; i < n && g_events < EVENT_BUDGET; i++) {
        uint8_t seq = ++g_h.auto_seq;
        g_h.run_phase += freq * 16u;
        for (j = 0; j < (int)g_h.n && j < N_J; j++) {
            /* triangle wave, period 65536 / (16 freq) steps, |q| <= 4 rad;
             * qdot is its slope, so the drive's jump check sees a consistent
             * sensor (except at the corners, by 2 slopes x h) */
            uint32_t ph = (g_h.run_phase + (uint32_t)j * 16384u) & 0xFFFFu;
            int32_t tri = ph < 32768u ? (int32_t)ph - 16384 : 49151 - (int32_t)ph;
            int32_t q = tri * amp / 16;
            int64_t qdot = (ph < 32768u ? 1 : -1) * (int64_t)freq * amp * rate;
            if (qdot > 8388607 * 4) {
                qdot = 8388607 * 4;
            } else if (qdot < -8388607 * 4) {
                qdot = -8388607 * 4;
            }
            sensor_frame((uint8_t)j, seq, q, (int32_t)qdot);
        }
        tick();
    }
}

static uint32_t rec32(const uint8_t *p)
{
    return (uint32_t)p[0] | ((uint32_t)p[1] << 8) | ((uint32_t)p[2] << 16) | ((uint32_t)p[3] << 24);
}

/* One sil_exchange() call: optionally a tick, up to three frames, part of
 * the output through the call and the rest through sil_tx_pop(). The frames
 * go in as one batch, so the harness cannot tell which sensor frames or
 * accelerometer samples the drive kept: steps inside the call skip the
 * value shadow, the sets and samples involved are marked as not exactly
 * known; every other invariant applies unchanged. */
static void op_exchange(reader_t *r)
{
    event_t ev;
    out_summary_t o;
    uint8_t in[4 * 16];
    uint8_t out[16 * 16];
    int do_tick = rd8(r) & 1;
    int n_in = rd8(r) % 4;
    int max_out = rd8(r) % 17;
    int i;
    int n;
    uint32_t seen = g_drive->sampler.seen;
    uint32_t k;
    uint8_t had_last;
    uint8_t last_seq;

    begin_event(&ev, &o);
    ev.ticks = do_tick;
    for (i = 0; i < n_in; i++) {
        uint8_t *rec = in + 16 * i;
        int b;
        for (b = 0; b < 16; b++) {
            rec[b] = rd8(r);
        }
        rec[1] &= 0x07; /* mostly 11-bit ids; rec[2..3] can still make it large */
        rec[4] &= 0x1F; /* dlc 0..31: sil_rx refuses > 15 */
        rec[5] = rec[6] = rec[7] = 0;
        (void)note_frame(&ev, rec32(rec), rec[4], rec + 8);
    }
    had_last = g_drive->have_last;
    last_seq = g_drive->last_seq;
    if (do_tick && o.start == ST_RUN) {
        g_h.ticks_no_set++; /* sil_exchange ticks before it delivers the frames */
    }
    if (do_tick) {
        g_eio_pending = 0; /* consumed by the tick (not checked inside an exchange) */
    }
    g_in_exchange = 1;
    n = sil_exchange(g_h.sil, do_tick, in, n_in, out, max_out);
    g_in_exchange = 0;
    if (g_drive->state == ST_RUN && g_drive->have_last && (!had_last || g_drive->last_seq != last_seq)) {
        /* at least one set completed inside; its order is not checked */
        g_h.have_set_seq = 1;
        g_h.set_seq = g_drive->last_seq;
        g_h.sets_done++;
        g_h.ticks_no_set = 0;
    }
    CHECK(n >= 0 && n <= max_out, "sil_exchange returned %d for max_out %d", n, max_out);
    for (i = 0; i < n_in; i++) {
        const uint8_t *rec = in + 16 * i;
        uint32_t id = rec32(rec);
        if ((id == HAAC_CAN_SENSOR_J1_FRAME_ID || id == HAAC_CAN_SENSOR_J2_FRAME_ID) && rec[4] == 8u) {
            uint8_t bit = (uint8_t)(1u << (id - HAAC_CAN_SENSOR_J1_FRAME_ID));
            g_sh_valid[rec[8 + 7]] = (uint8_t)(g_sh_valid[rec[8 + 7]] | bit);
            g_sh_exact[rec[8 + 7]] = (uint8_t)(g_sh_exact[rec[8 + 7]] & ~bit);
        }
    }
    for (k = seen; k != g_drive->sampler.seen; k++) {
        g_h.accel_unknown[(k & 0xFFFFu) / 8u] = (uint8_t)(g_h.accel_unknown[(k & 0xFFFFu) / 8u] | (1u << (k % 8u)));
    }
    g_h.accel_pushed = g_drive->sampler.seen;
    for (i = 0; i < n; i++) {
        const uint8_t *rec = out + 16 * i;
        check_tx(&o, &ev, rec32(rec), rec32(rec + 4), rec + 8);
    }
    end_event(&ev, &o);
}

static int setup(reader_t *r)
{
    static const uint32_t periods[8] = {1250u, 1000u, 625u, 500u, 250u, 100u, 99u, 1251u};
    static const uint32_t hb[4] = {100u, 10u, 1u, 1000u};
    uint8_t c0 = rd8(r);
    uint8_t c1 = rd8(r);
    uint8_t c2 = rd8(r);
    int kind = ((c0 >> 2) & 3) % 3;
    int preset = (c0 >> 4) & 1;
    int model = ((c0 >> 5) & 3) % 3;
    out_summary_t o;
    event_t ev;
    int err;

    memset(&g_h, 0, sizeof g_h);
    g_txfail_n = 0;
    g_tx_injected = 0;
    g_eio_pending = 0;
    memset(g_sh_valid, 0, sizeof g_sh_valid);
    memset(g_sh_exact, 0, sizeof g_sh_exact);
    g_h.numeric = c0 & 1u;
    g_h.sync = (c0 >> 1) & 1u;
    g_h.n = model_n((model_id_t)model);
    g_wall = (c0 >> 7) & 1u;
    g_plaus = (c2 >> 5) & 3u;
    g_hb_ms = hb[(c2 >> 3) & 3u];
    g_h.sil = malloc(sil_size()); /* malloc: ASan red zones right after the instance */
    if (g_h.sil == NULL) {
        return -1;
    }
    g_drive = NULL;
    g_op_name = "init";
    g_op_index = 0;
    err = sil_init(g_h.sil, g_h.numeric ? "q16" : "f32", kind, preset, model, g_h.sync, periods[c2 & 7u],
                   1u + (uint32_t)c1);
    CHECK(g_drive != NULL, "sil_init did not call drive_init");
    /* boot: BOOT -> IDLE, or BOOT -> FAULT(Config), announced on the bus */
    g_h.state = (drive_state_t)sil_state(g_h.sil);
    if (err == HAAC_OK) {
        CHECK(g_h.state == ST_IDLE, "booted OK into state %d", (int)g_h.state);
    } else {
        CHECK(g_h.state == ST_FAULT && g_drive->fault == DRIVE_FAULT_CONFIG, "boot error %d: state %d fault %d",
              err, (int)g_h.state, (int)g_drive->fault);
    }
    begin_event(&ev, &o);
    {
        uint32_t id;
        uint32_t dlc;
        uint8_t buf[8];
        while (sil_tx_pop(g_h.sil, &id, &dlc, buf)) {
            check_tx(&o, &ev, id, dlc, buf);
        }
    }
    CHECK(o.n_trace >= 1u && o.trace[o.n_trace - 1] == g_h.state, "boot state %d not announced", (int)g_h.state);
    g_h.popped = o.frames;
    read_stats(g_h.stats);
    CHECK(g_h.stats[S_TX_FRAMES] == g_h.popped, "boot: tx_frames %u, %u on the bus",
          (unsigned)g_h.stats[S_TX_FRAMES], (unsigned)g_h.popped);
    g_h.steps_ok = g_chk.steps_ok;
    g_h.fault = g_drive->fault;
    return 0;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    reader_t r;

    if (g_trace < 0) {
        const char *t = getenv("FUZZ_TRACE");
        g_trace = t != NULL && t[0] == '1';
    }
    if (size < 3u) {
        return 0;
    }
    r.p = data;
    r.n = size;
    if (setup(&r) != 0) {
        return 0;
    }
    g_events = 0;
    while (r.n > 0u && g_events < EVENT_BUDGET) {
        uint8_t op = (uint8_t)(rd8(&r) % OP_COUNT);
        g_op_index++;
        g_op_name = op_names[op];
        switch (op) {
        case OP_FRAME: {
            uint8_t sel = rd8(&r);
            uint32_t dlc = rd8(&r) & 0x0Fu;
            uint8_t d[8];
            uint32_t id;
            int i;
            for (i = 0; i < 8; i++) {
                d[i] = rd8(&r);
            }
            id = sel >= 0xE0u ? rd16(&r) : known_ids[sel % N_KNOWN_IDS];
            rx_frame(id, dlc, d);
            break;
        }
        case OP_TICKS: {
            uint32_t n = 1u + rd8(&r) % 128u;
            while (n-- > 0u && g_events < EVENT_BUDGET) {
                tick();
            }
            break;
        }
        case OP_SENSOR: op_sensor(&r); break;
        case OP_COMMAND: {
            uint8_t d[6];
            d[0] = rd8(&r);
            d[1] = rd8(&r);
            put32(d + 2, rd32(&r));
            rx_frame(HAAC_CAN_COMMAND_FRAME_ID, 6u, d);
            break;
        }
        case OP_PARAM:
        case OP_TRAJ: {
            uint8_t d[6];
            d[0] = rd8(&r);
            d[1] = rd8(&r);
            put32(d + 2, rd32(&r));
            rx_frame(op == OP_PARAM ? HAAC_CAN_PARAM_SET_FRAME_ID : HAAC_CAN_TRAJ_SET_FRAME_ID, 6u, d);
            break;
        }
        case OP_ACCEL: {
            uint8_t d[6];
            uint16_t seq = rd16(&r);
            d[0] = (uint8_t)seq;
            d[1] = (uint8_t)(seq >> 8);
            put32(d + 2, rd32(&r));
            rx_frame(HAAC_CAN_ACCEL_IN_FRAME_ID, 6u, d);
            break;
        }
        case OP_RUN: op_run(&r); break;
        case OP_EXCHANGE: op_exchange(&r); break;
        case OP_TXFAIL: {
            uint8_t b = rd8(&r);
            g_txfail_n = 1u + b % 8u;
            g_txfail_err = b < 128u ? HAAC_EIO : HAAC_EOVERFLOW;
            break;
        }
        default: break;
        }
    }
    free(g_h.sil);
    g_h.sil = NULL;
    g_drive = NULL;
    return 0;
}
