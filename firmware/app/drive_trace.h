/*
 * drive_trace.h - the trace and the post-mortem record in the drive
 * (docs/trace.md): the channels' sources (telemetry signals, dictionary
 * objects, k), the step's values into the capture and the record, the
 * triggers of faults and emergency frames, the setup and the readout over
 * the DBC protocol (TraceChannel .. TraceData, paced by the control
 * period) and over CANopen (0x200A the setup, 0x2009 the readout by SDO).
 *
 * drive.c calls the hooks below; all run in the context of drive_on_frame /
 * drive_on_tick. With HAAC_TRACE 0 (an image without room for it) the hooks
 * do nothing and no trace request is answered.
 */
#ifndef HAAC_DRIVE_TRACE_H
#define HAAC_DRIVE_TRACE_H

#include <stddef.h>
#include <stdint.h>
#include "haac_config.h"
#include "hal_can.h"
#include "ctrl_backend.h"
#include "trace.h"
#if HAAC_CANOPEN
#include "co_od.h"
#endif

struct drive;

#if HAAC_TRACE

/* TraceData frames per control period while the drive runs, and else:
 * below the control frames on the bus, never more than a transmit queue
 * holds (docs/trace.md, "Readout"). */
#define DRIVE_TRACE_FRAMES_RUN 2u
#define DRIVE_TRACE_FRAMES_IDLE 8u
#define DRIVE_TRACE_DATA_BYTES 7u

/* The readout: a header of DRIVE_TRACE_HEADER_WORDS + 3 words per channel,
 * then the records (docs/trace.md, "The readout"). */
#define DRIVE_TRACE_MAGIC 0x43525448u /* "HTRC" */
#define DRIVE_TRACE_VERSION 1u
#define DRIVE_TRACE_HEADER_WORDS 10u
#define DRIVE_TRACE_FLAG_POST_MORTEM 0x01u
#define DRIVE_TRACE_FLAG_ENDED_EARLY 0x02u
#define DRIVE_TRACE_FLAG_TRIGGERED 0x04u

/* The buffers a readout names (TraceRead.Buffer). */
#define DRIVE_TRACE_CAPTURE 0u
#define DRIVE_TRACE_POST_MORTEM 1u

/* TraceArm.Cmd */
#define DRIVE_TRACE_CMD_ARM 1u
#define DRIVE_TRACE_CMD_STOP 2u
#define DRIVE_TRACE_CMD_STATUS 3u
#define DRIVE_TRACE_CMD_CLEAR_PM 4u

typedef struct {
    trace_t cap;
    trace_setup_t next;                       /* the setup the next arm takes     */
    uint32_t source[TRACE_MAX_CHANNELS];      /* the next arm's channels           */
    uint32_t armed[TRACE_MAX_CHANNELS];       /* the capture's channels            */
    float scale[TRACE_MAX_CHANNELS];
    uint32_t period_us;                       /* the control period when armed     */
#if HAAC_CANOPEN
    const co_od_entry_t *entry[TRACE_MAX_CHANNELS]; /* the capture's dictionary channels */
#endif
    trace_pm_t *pm;                           /* NULL: no post-mortem record       */
    trace_pm_view_t pm_view;
    uint8_t pm_recording;                     /* the record is being written       */
    /* the DBC protocol's readout window */
    uint8_t win_active;
    uint8_t win_buffer;
    uint8_t win_frames;
    uint8_t win_sent;
    uint32_t win_offset;
} drive_trace_t;

/* ---- hooks ---- */

/* drive_init: nothing armed; the post-mortem record (the port's memory,
 * hal.pm) scanned, and announced when one is held (DBC: TraceAck Boot). */
void drive_trace_init(struct drive *d);

/* A control step ran with result r. */
void drive_trace_step(struct drive *d, const ctrl_result_t *r);

/* drive_fault: the fault trigger; the post-mortem record frozen (or, after
 * a watchdog reset or a HardFault, claimed). */
void drive_trace_fault(struct drive *d);

/* A frame went out: DriveFault or EMCY is the emergency trigger. */
void drive_trace_sent(struct drive *d, const hal_can_frame_t *f);

/* DBC protocol: a trace request (node 1's identifier id1); 1 if it was one. */
int drive_trace_on_frame(struct drive *d, uint32_t id1, const hal_can_frame_t *f);

/* One control period: the readout window's next frames; a capture whose
 * drive left RUN ends. */
void drive_trace_tick(struct drive *d);

/* ---- the setup and the readout, for both protocols ---- */

/* Channel slot's source (0 clears it). HAAC_EINVAL: no such slot or source;
 * HAAC_EUNSUPPORTED: a dictionary object that is no number in RAM;
 * HAAC_ESTATE: a capture runs. */
haac_err_t drive_trace_set_source(struct drive *d, uint32_t slot, uint32_t source);

/* The next capture's trigger (values of trace.h). HAAC_EINVAL outside them,
 * HAAC_ESTATE while a capture runs. */
haac_err_t drive_trace_set_trigger(struct drive *d, uint32_t kind, uint32_t channel, uint32_t direction,
                                   uint32_t level);

/* Arm with channels, mode, pre-trigger and decimation (trace_arm's errors;
 * HAAC_EINVAL for a slot without a source; HAAC_EUNSUPPORTED for the SYNC
 * trigger on CANopen without a SYNC counter, 0x1019 < 2). */
haac_err_t drive_trace_arm(struct drive *d, uint32_t channels, uint32_t mode, uint32_t pre_pct, uint32_t decimation);

/* DRIVE_TRACE_CMD_STOP, _STATUS (nothing), _CLEAR_PM: HAAC_OK or HAAC_EINVAL. */
haac_err_t drive_trace_command(struct drive *d, uint32_t cmd);

/* The capture's state and records. */
trace_state_t drive_trace_state(const struct drive *d);
uint32_t drive_trace_records(const struct drive *d);

/* The post-mortem record held: the fault that froze it, 0 without one;
 * *periods (may be NULL) its valid periods. */
uint32_t drive_trace_pm_reason(const struct drive *d, uint32_t *periods);

/* The readout of buffer (DRIVE_TRACE_CAPTURE, _POST_MORTEM): its size in
 * bytes, or 0 with *err: HAAC_ESTATE while the capture runs, HAAC_EINVAL
 * for nothing to read (no capture, no record) or another buffer. */
uint32_t drive_trace_size(const struct drive *d, uint32_t buffer, haac_err_t *err);

/* n bytes of buffer's readout from offset into out (beyond the end: 0);
 * returns the bytes that lie within it. */
uint32_t drive_trace_bytes(const struct drive *d, uint32_t buffer, uint32_t offset, uint8_t *out, uint32_t n);

/* CANopen images: the setup object 0x200A by sub-index (firmware/proto/haac_od.toml):
 * the channels' sources, the trigger, the next arm's channels, mode, pre-trigger
 * and decimation, the command (TraceArm.Cmd; arm takes the subs above), the
 * state and records (read only). The errors are those of the DBC requests. */
#define DRIVE_TRACE_SUB_SOURCE 1u /* 1..8 */
#define DRIVE_TRACE_SUB_TRIGGER 9u
#define DRIVE_TRACE_SUB_TRIGGER_CHANNEL 10u
#define DRIVE_TRACE_SUB_DIRECTION 11u
#define DRIVE_TRACE_SUB_LEVEL 12u
#define DRIVE_TRACE_SUB_CHANNELS 13u
#define DRIVE_TRACE_SUB_MODE 14u
#define DRIVE_TRACE_SUB_PRE_PCT 15u
#define DRIVE_TRACE_SUB_DECIMATION 16u
#define DRIVE_TRACE_SUB_COMMAND 17u
#define DRIVE_TRACE_SUB_STATE 18u
#define DRIVE_TRACE_SUB_RECORDS 19u
haac_err_t drive_trace_setup_get(struct drive *d, uint32_t sub, uint32_t *v);
haac_err_t drive_trace_setup_set(struct drive *d, uint32_t sub, uint32_t v);

/* CANopen images: the readout's DOMAIN objects (0x2009 sub 1, 2), after co_node_init;
 * HAAC_EOVERFLOW: no room for them (CO_DOMAINS_MAX). */
haac_err_t drive_trace_canopen(struct drive *d);

#else /* !HAAC_TRACE: hooks that do nothing */

typedef struct {
    uint8_t none;
} drive_trace_t;

static inline void drive_trace_init(struct drive *d) { (void)d; }
static inline void drive_trace_step(struct drive *d, const ctrl_result_t *r) { (void)d; (void)r; }
static inline void drive_trace_fault(struct drive *d) { (void)d; }
static inline void drive_trace_sent(struct drive *d, const hal_can_frame_t *f) { (void)d; (void)f; }
static inline void drive_trace_tick(struct drive *d) { (void)d; }
static inline haac_err_t drive_trace_canopen(struct drive *d) { (void)d; return HAAC_OK; }
static inline haac_err_t drive_trace_setup_get(struct drive *d, uint32_t sub, uint32_t *v)
{
    (void)d;
    (void)sub;
    *v = 0u;
    return HAAC_EUNSUPPORTED;
}
static inline haac_err_t drive_trace_setup_set(struct drive *d, uint32_t sub, uint32_t v)
{
    (void)d;
    (void)sub;
    (void)v;
    return HAAC_EUNSUPPORTED;
}
static inline int drive_trace_on_frame(struct drive *d, uint32_t id1, const hal_can_frame_t *f)
{
    (void)d;
    (void)id1;
    (void)f;
    return 0;
}
static inline uint32_t drive_trace_pm_reason(const struct drive *d, uint32_t *periods)
{
    (void)d;
    if (periods != NULL) {
        *periods = 0u;
    }
    return 0u;
}

#endif /* HAAC_TRACE */

#endif /* HAAC_DRIVE_TRACE_H */
