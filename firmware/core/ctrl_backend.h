/*
 * ctrl_backend.h - the backend-neutral face of the control core.
 *
 * The drive application (firmware/app) does not know whether it runs the
 * float or the fixed-point core: it holds a pointer to a ctrl_backend_t and a
 * context block it owns, and exchanges samples in the Q16.16 wire format that
 * the CAN protocol uses (position 2^-16 rad, velocity 2^-16 rad/s, torque
 * 2^-16 N m). Converting Q16.16 to float is exact for |x| < 256, so both
 * backends see the same numbers the bus carried.
 *
 * One step = trajectory at step k + controller step. Error contract as
 * ctrl_step (ctrl.h): on error the torque is zero and the state unchanged.
 */
#ifndef HAAC_CTRL_BACKEND_H
#define HAAC_CTRL_BACKEND_H

#include <stddef.h>
#include <stdint.h>
#include "haac_config.h"
#include "haac_err.h"
#include "ctrl_params.h"
#include "traj_params.h"

typedef struct {
    int32_t q_q16[HAAC_MAX_JOINTS];    /* measured position, 2^-16 rad   */
    int32_t qdot_q16[HAAC_MAX_JOINTS]; /* measured velocity, 2^-16 rad/s */
} ctrl_sample_t;

typedef struct {
    int32_t torque_q16[HAAC_MAX_JOINTS]; /* command, 2^-16 N m           */
    float s[HAAC_MAX_JOINTS];            /* telemetry (SI units)         */
    float kappa2[HAAC_MAX_JOINTS];
    float qd_rad[HAAC_MAX_JOINTS];
    float p_hat[HAAC_MAX_PARAMS];
    uint32_t flags; /* CTRL_OUT_* of ctrl.h */
} ctrl_result_t;

/* Context storage for any backend, owned by the caller: 1 KiB for up to four
 * joints (the default build of two needs about half), more for five or six
 * (HAAC_MAX_JOINTS; checked at compile time in ctrl_backend.c). */
#if HAAC_MAX_JOINTS <= 4
#define CTRL_CTX_BYTES 1024u
#else
#define CTRL_CTX_BYTES 1536u
#endif
typedef union {
    uint64_t align_;
    double align_d_;
    unsigned char bytes[CTRL_CTX_BYTES];
} ctrl_ctx_t;

typedef struct {
    const char *name; /* "f32" or "q16" */
    /* Build the configuration and reset the state. HAAC_OK, or the error of
     * ctrl_cfg_init / traj_init (EINVAL, ERANGE, ENONFINITE). */
    haac_err_t (*configure)(ctrl_ctx_t *ctx, const ctrl_params_t *p, const traj_params_t *t);
    /* Back to the initial state, configuration kept. */
    haac_err_t (*reset)(ctrl_ctx_t *ctx);
    /* Replace the trajectory, controller state kept (HAAC_OK, or the error of
     * traj_init; the old trajectory stays on error). */
    haac_err_t (*set_traj)(ctrl_ctx_t *ctx, const traj_params_t *t);
    /* One control period at step k. */
    haac_err_t (*step)(ctrl_ctx_t *ctx, uint32_t k, const ctrl_sample_t *in, ctrl_result_t *out);
} ctrl_backend_t;

extern const ctrl_backend_t ctrl_backend_f32;
extern const ctrl_backend_t ctrl_backend_q16;

/* The backend of this name ("f32", "float", "q16", "fixed"), or NULL. */
const ctrl_backend_t *ctrl_backend_find(const char *name);

#endif /* HAAC_CTRL_BACKEND_H */
