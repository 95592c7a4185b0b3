/*
 * haac_config.h - compile-time configuration of the firmware, in one place.
 *
 * Every option has a default here and may be overridden with -D on the
 * compiler command line. Invalid combinations stop the build with #error.
 *
 *   HAAC_NUM_FIXED    0: single-precision float backend (Cortex-M4F, host)
 *                     1: Q16.16 fixed-point backend (Cortex-M3, no FPU)
 *   HAAC_MAX_JOINTS   upper bound on joints of any model (array sizes)
 *   HAAC_MAX_PARAMS   upper bound on regressor parameters of any model
 *   HAAC_CANOPEN      1: the drive carries the CANopen stack and the store
 *                     (both protocols), 0: the DBC protocol only
 *   HAAC_K2_BLOCKS    sub-blocks of the sliding window used for the max in
 *                     eq. (29); the window is exact to one block length
 *   HAAC_TRACE        1: the trace in the drive (firmware/app/drive_trace.c), 0: not
 *   HAAC_TRACE_WORDS  the trace buffer, 32-bit words (firmware/app/trace.h):
 *                     8 channels x 1024 samples on the host; each MCU target
 *                     sets what its RAM budget leaves (mk/targets/, TRACE_WORDS)
 *   HAAC_TRACE_PM_SLOTS  periods kept by the post-mortem record (no-init RAM)
 */
#ifndef HAAC_CONFIG_H
#define HAAC_CONFIG_H

#ifndef HAAC_NUM_FIXED
#define HAAC_NUM_FIXED 0
#endif

#ifndef HAAC_MAX_JOINTS
#define HAAC_MAX_JOINTS 2
#endif

#ifndef HAAC_MAX_PARAMS
#define HAAC_MAX_PARAMS 4
#endif

#ifndef HAAC_CANOPEN
#define HAAC_CANOPEN 1
#endif

#ifndef HAAC_K2_BLOCKS
#define HAAC_K2_BLOCKS 4
#endif

#ifndef HAAC_TRACE
#define HAAC_TRACE 1
#endif

#ifndef HAAC_TRACE_WORDS
#define HAAC_TRACE_WORDS 8192
#endif

#ifndef HAAC_TRACE_PM_SLOTS
#define HAAC_TRACE_PM_SLOTS 256
#endif

#if (HAAC_NUM_FIXED != 0) && (HAAC_NUM_FIXED != 1)
#error "HAAC_NUM_FIXED must be 0 (float) or 1 (Q16.16)"
#endif
#if (HAAC_CANOPEN != 0) && (HAAC_CANOPEN != 1)
#error "HAAC_CANOPEN must be 0 or 1"
#endif
#if (HAAC_MAX_JOINTS < 1) || (HAAC_MAX_JOINTS > 6)
#error "HAAC_MAX_JOINTS must be in 1..6"
#endif
#if (HAAC_MAX_PARAMS < 1) || (HAAC_MAX_PARAMS > 8)
#error "HAAC_MAX_PARAMS must be in 1..8"
#endif
#if (HAAC_K2_BLOCKS < 1) || (HAAC_K2_BLOCKS > 16)
#error "HAAC_K2_BLOCKS must be in 1..16"
#endif
#if (HAAC_TRACE != 0) && (HAAC_TRACE != 1)
#error "HAAC_TRACE must be 0 or 1"
#endif
#if (HAAC_TRACE_WORDS < 64) || (HAAC_TRACE_WORDS > 65536)
#error "HAAC_TRACE_WORDS must be in 64..65536"
#endif
#if (HAAC_TRACE_PM_SLOTS < 4) || (HAAC_TRACE_PM_SLOTS > 256)
#error "HAAC_TRACE_PM_SLOTS must be in 4..256"
#endif

/* Compile-time assertion usable in C99 (a negative array size fails). */
#define HAAC_STATIC_ASSERT(cond, name) typedef char haac_static_assert_##name[(cond) ? 1 : -1]

#endif /* HAAC_CONFIG_H */
