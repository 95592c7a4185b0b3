/*
 * trace.h - the drive's oscilloscope and its post-mortem record
 * (docs/trace.md). Platform- and protocol-free, no heap; state in structs
 * the caller owns. drive_trace.c feeds both from the control step and reads
 * them out over either protocol.
 *
 * The capture (trace_t): up to TRACE_MAX_CHANNELS raw 32-bit values per
 * control step. A record is one sample of every channel (TRACE_SAMPLE: the
 * first step of each bin of `decimation` steps) or the minimum and maximum
 * of each channel over the bin (TRACE_MINMAX). The records go into a ring of
 * HAAC_TRACE_WORDS words until the trigger; from the trigger's record on,
 * capacity - pre more records are taken (the trigger's included), so that
 * the capture ends with up to `pre` records before the trigger. A trigger
 * is taken as soon as the capture is armed (fewer pre-trigger records then
 * exist), except "immediate", which fires when the pre-trigger part is full.
 *
 *   trace_arm     IDLE/DONE -> ARMED (the setup checked)
 *   trace_step    one control step's values: trigger, bin, record
 *   trace_event   a fault or an emergency frame (their triggers)
 *   trace_stop    ARMED, TRIGGERED -> DONE, ended early (IDLE if nothing was taken)
 *
 * The post-mortem record (trace_pm_t) lives in memory that survives a reset
 * (no-init RAM on the MCU, a mapped file on Linux): a ring of the last
 * HAAC_TRACE_PM_SLOTS control steps, each slot with its own CRC-32, so that
 * a reset in the middle of a write loses that slot only. A fault freezes it;
 * after a reset that left it running (watchdog, HardFault) the boot fault the
 * port reports claims it; any other reset discards it at the first step.
 */
#ifndef HAAC_TRACE_H
#define HAAC_TRACE_H

#include <stdint.h>
#include "haac_config.h"
#include "haac_err.h"

#define TRACE_MAX_CHANNELS 8u
#define TRACE_NONE 0xFFFFFFFFu
#define TRACE_DECIMATION_MAX 65535u

/* How a channel's raw word is compared (level and edge triggers, min/max). */
typedef enum { TRACE_T_F32 = 0, TRACE_T_I32 = 1, TRACE_T_U32 = 2 } trace_type_t;

typedef enum { TRACE_SAMPLE = 0, TRACE_MINMAX = 1 } trace_mode_t;

typedef enum {
    TRACE_TRIG_IMMEDIATE = 0, /* when the pre-trigger part is full        */
    TRACE_TRIG_LEVEL = 1,     /* the channel at or beyond the level        */
    TRACE_TRIG_EDGE = 2,      /* the channel crossing the level            */
    TRACE_TRIG_FAULT = 3,     /* the drive enters FAULT                    */
    TRACE_TRIG_EMCY = 4,      /* the drive sends DriveFault or an EMCY     */
    TRACE_TRIG_SYNC = 5       /* the step's tag (SYNC counter, sensor Seq) */
} trace_trig_t;

typedef enum { TRACE_RISING = 0, TRACE_FALLING = 1, TRACE_EITHER = 2 } trace_dir_t;

typedef enum { TRACE_IDLE = 0, TRACE_ARMED = 1, TRACE_TRIGGERED = 2, TRACE_DONE = 3 } trace_state_t;

typedef struct {
    uint8_t channels;                     /* 1..TRACE_MAX_CHANNELS            */
    uint8_t type[TRACE_MAX_CHANNELS];     /* trace_type_t                     */
    uint8_t mode;                         /* trace_mode_t                     */
    uint8_t pre_pct;                      /* 0..100                           */
    uint8_t trigger;                      /* trace_trig_t                     */
    uint8_t trigger_channel;              /* level, edge: 0..channels-1       */
    uint8_t direction;                    /* trace_dir_t (level: not EITHER)  */
    uint32_t decimation;                  /* 1..TRACE_DECIMATION_MAX steps    */
    uint32_t level;                       /* raw, in the channel's type; SYNC: the tag */
} trace_setup_t;

typedef struct {
    trace_setup_t setup;
    uint8_t state;           /* trace_state_t                                */
    uint8_t pending;         /* the record being binned is the trigger's      */
    uint8_t have_prev;       /* prev holds the trigger channel's last value   */
    uint8_t ended_early;     /* DONE before the post-trigger part was full    */
    uint32_t rec_words;      /* words per record                              */
    uint32_t capacity;       /* records the buffer holds                      */
    uint32_t pre;            /* records kept before the trigger (at most)     */
    uint32_t post_left;      /* records still to take after the trigger       */
    uint32_t head;           /* next record slot                              */
    uint32_t count;          /* records held                                  */
    uint32_t written;        /* records written since arming                  */
    uint32_t trigger_rec;    /* the trigger's record (of `written`), or TRACE_NONE */
    uint32_t trigger_step;   /* the step number given with the trigger's step */
    uint32_t trigger_phase;  /* steps of its bin before the trigger's        */
    uint32_t bin;            /* steps in the bin so far                       */
    uint32_t bin_step;       /* the step number of the bin's first step       */
    uint32_t prev;
    uint32_t acc[2u * TRACE_MAX_CHANNELS];
    uint32_t buf[HAAC_TRACE_WORDS];
} trace_t;

/* IDLE, nothing captured. */
void trace_init(trace_t *t);

/*
 * Check s and start a capture (from IDLE or DONE; the previous one is gone).
 *   HAAC_OK
 *   HAAC_EINVAL   channels 0 or > TRACE_MAX_CHANNELS, an unknown type, mode,
 *                 trigger or direction, a trigger channel beyond the channels,
 *                 a level trigger in both directions
 *   HAAC_ERANGE   decimation 0 or > TRACE_DECIMATION_MAX, pre_pct > 100
 *   HAAC_ESTATE   a capture is running (ARMED or TRIGGERED): stop it first
 */
haac_err_t trace_arm(trace_t *t, const trace_setup_t *s);

/* One control step: the channels' raw values v[0 .. channels), the step's
 * number (for the header) and its tag (the SYNC trigger's). */
void trace_step(trace_t *t, const uint32_t *v, uint32_t step, uint32_t tag);

/* A fault (TRACE_TRIG_FAULT) or an emergency frame (TRACE_TRIG_EMCY): the
 * trigger of a capture waiting for it. A fault also ends a capture, whatever
 * its trigger: no step follows it (trace_stop). */
void trace_event(trace_t *t, trace_trig_t ev);

/* The host's stop, or the drive left RUN: a running capture ends with what
 * it took (DONE, ended early, without a trigger if none came; a partly
 * filled bin is its last record), or IDLE if it took nothing. */
void trace_stop(trace_t *t);

trace_state_t trace_state(const trace_t *t);

/* Records held (DONE: the capture's), record i of them oldest first. */
uint32_t trace_records(const trace_t *t);
const uint32_t *trace_record(const trace_t *t, uint32_t i);

/* The trigger's record among trace_records(), or TRACE_NONE. */
uint32_t trace_trigger_index(const trace_t *t);

/* ---- the post-mortem record ---- */

/* Per step: k, then q, qdot, torque (2^-8 N m, the DBC's) and s per joint. */
#define TRACE_PM_CHANNELS (1u + 4u * HAAC_MAX_JOINTS)
#define TRACE_PM_MAGIC 0x4D505254u  /* "TRPM" */
#define TRACE_PM_VERSION 1u

typedef struct {
    uint32_t seq;                      /* writes since the record was started */
    uint32_t v[TRACE_PM_CHANNELS];
    uint32_t check;                    /* CRC-32 of seq and v                 */
} trace_pm_slot_t;

typedef struct {
    uint32_t magic;
    uint32_t layout;                   /* version, channels, slots            */
    uint32_t period_us;
    uint32_t header_check;             /* CRC-32 of the three words above     */
    uint32_t reason;                   /* 0 running; else the fault (drive_fault_t) */
    uint32_t reason_check;             /* ~(reason ^ magic) while frozen      */
    trace_pm_slot_t slot[HAAC_TRACE_PM_SLOTS];
} trace_pm_t;

/* What drive_init finds in the record memory. */
typedef enum {
    TRACE_PM_NONE = 0,      /* nothing valid (power-on, another layout)        */
    TRACE_PM_UNCLAIMED = 1, /* valid slots of a run that did not freeze it     */
    TRACE_PM_PRESENT = 2    /* a frozen record: the reason says why            */
} trace_pm_state_t;

/* The reader's view of a record: the valid slots, oldest first. */
typedef struct {
    uint8_t state;                     /* trace_pm_state_t                    */
    uint32_t reason;
    uint32_t count;                    /* valid slots at the scan (order[])   */
    uint32_t next_seq;                 /* the sequence number the next write takes */
    uint32_t head;                     /* the slot it takes                   */
    uint32_t written;                  /* writes since trace_pm_start         */
    uint8_t order[HAAC_TRACE_PM_SLOTS]; /* slot indices, oldest first          */
} trace_pm_view_t;

/* Validate pm (a valid layout, frozen or not, the slots whose CRC holds)
 * into *view: their order by sequence number, the state. */
void trace_pm_scan(const trace_pm_t *pm, trace_pm_view_t *view);

/* Start an empty record for this firmware's layout (the old one is gone). */
void trace_pm_start(trace_pm_t *pm, trace_pm_view_t *view, uint32_t period_us);

/* One step's channels into the next slot (a running record only). */
void trace_pm_write(trace_pm_t *pm, trace_pm_view_t *view, const uint32_t *v);

/* Freeze the record with reason (non-zero) and scan it into *view (a
 * fault handler may pass NULL on its way down). */
void trace_pm_freeze(trace_pm_t *pm, trace_pm_view_t *view, uint32_t reason);

/* Slot i of the valid ones, oldest first (i < view->count of a scan). */
const trace_pm_slot_t *trace_pm_slot(const trace_pm_t *pm, const trace_pm_view_t *view, uint32_t i);

/* CRC-32 (IEEE 802.3, as zlib.crc32) of n words, little-endian bytes,
 * continuing crc (start with 0). */
uint32_t trace_crc32_words(uint32_t crc, const uint32_t *w, uint32_t n);

#endif /* HAAC_TRACE_H */
