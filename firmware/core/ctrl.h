/*
 * ctrl.h - the three controllers as pure step functions.
 *
 * Each controller is  err = X_step(cfg, state, in, out):  constant
 * configuration (ctrl_cfg_t, built once from ctrl_params_t: the one-to-one
 * fields generated from haac_params.toml, the derived ones by hand), state owned by
 * the caller (ctrl_state_t), inputs for this sample, outputs for this sample.
 * No heap, no globals, no hidden time: the step is one control period.
 *
 * Error contract of every *_step:
 *   HAAC_OK           out holds the torque, state advanced one period
 *   HAAC_EINVAL       NULL argument or cfg of another controller kind
 *   HAAC_ENONFINITE   NaN/inf in the input, or a non-finite result
 *   HAAC_ERANGE       an input beyond its configured limit
 * On any error out->torque_nm is all zero, out->flags has CTRL_OUT_FAULT and
 * the state is exactly as before the call.
 */
#ifndef HAAC_CTRL_H
#define HAAC_CTRL_H

#include "num.h"
#include "model.h"
#include "ctrl_params.h"
#include "gen/ctrl_cfg_fields.h"

#define N_MAX HAAC_MAX_JOINTS
#define M_MAX HAAC_MAX_PARAMS

typedef struct {
    num_t q[N_MAX];       /* measured position (rad)          */
    num_t qdot[N_MAX];    /* measured velocity (rad/s)        */
    num_t qd[N_MAX];      /* desired position (rad)           */
    num_t qd_dot[N_MAX];  /* desired velocity (rad/s)         */
    num_t qd_ddot[N_MAX]; /* desired acceleration (rad/s^2)   */
} ctrl_in_t;

typedef struct {
    num_t torque_nm[N_MAX]; /* tau, eq. (5)                            */
    num_t s[N_MAX];         /* sliding variable, eq. (4) (rad/s)        */
    num_t kappa2[N_MAX];    /* eq. (29) (HAAC), else 0                  */
    num_t p_hat[M_MAX];     /* estimate used in this step               */
    uint32_t flags;        /* CTRL_OUT_*                               */
} ctrl_out_t;

typedef struct {
    const haac_model_t *model;
    ctrl_kind_t kind;
    uint8_t n;
    uint8_t m;
    /* the parameters converted one to one (haac_params.toml: to, cfg) */
    CTRL_CFG_PARAM_FIELDS
    /* derived by hand in ctrl_cfg_init */
    num_gain_t h;                               /* period (s), as an accumulator gain */
    /* the semi-implicit u_r (7), per joint, with J the nominal inertia st_inertia_kgm2 */
    num_gain_t st_h_over_inertia[N_MAX];        /* h / J                              */
    num_gain_t st_h2_over_inertia[N_MAX];       /* h^2 / J                            */
    num_t st_h_kappa1_over_inertia[N_MAX];      /* h kappa1 / J                       */
    num_t st_h_kappa1_over_inertia_sq[N_MAX];   /* its square                         */
    num_range_key_t q_key;                      /* the three limits as num_in_range keys */
    num_range_key_t qdot_key;
    num_range_key_t qddot_key;
    uint32_t kappa2_block_steps;                /* eq. (29)'s window, steps per block; 0: all time */
    num_t qddot_filter_keep;                    /* the qddot estimate's first-order filter: */
    num_t qddot_filter_gain;                    /*   y = keep y + gain (qdot_k - qdot_{k-1}) */
    num_t smac_zeta[M_MAX];                     /* |p-bar_j| + zeta offset             */
} ctrl_cfg_t;

typedef struct {
    num_acc_t p_hat[M_MAX];            /* adaptive estimate (wide)           */
    num_acc_t z[N_MAX];                /* super-twisting integral (wide), N m */
    num_t qdot_prev[N_MAX];
    num_t qddot_f[N_MAX];          /* filtered qddot estimate             */
    num_t blk_qdd[N_MAX][HAAC_K2_BLOCKS]; /* window maxima, per block     */
    num_t blk_qd[N_MAX][HAAC_K2_BLOCKS];
    num_t win_qdd[N_MAX];          /* max of the completed blocks (all but blk_idx) */
    num_t win_qd[N_MAX];
    uint32_t blk_steps;
    uint32_t blk_idx;
    uint32_t steps;               /* completed steps                    */
} ctrl_state_t;

/*
 * Build cfg from params. HAAC_OK; HAAC_EINVAL (NULL, unknown model/kind, a
 * gain that the backend cannot represent, e.g. period x adapt_gain >= 0.5);
 * HAAC_ERANGE / HAAC_ENONFINITE from ctrl_params_check.
 */
haac_err_t ctrl_cfg_init(ctrl_cfg_t *cfg, const ctrl_params_t *params);

/* Initial state: P-hat = p_hat0, integral 0, estimators empty. */
haac_err_t ctrl_state_init(const ctrl_cfg_t *cfg, ctrl_state_t *st);

/* Dispatch on cfg->kind. */
haac_err_t ctrl_step(const ctrl_cfg_t *cfg, ctrl_state_t *st, const ctrl_in_t *in, ctrl_out_t *out);

/* The laws' steps, X_step of each [[law]] row of firmware/proto/haac_registry.toml
 * (ctrl_X.c). */
#include "gen/registry_laws.h"

/* ---- shared pieces of the three laws (ctrl_common.c) ---- */

/* Tracking errors of one sample: e (2), edot (3), s (4), qdot_r, qddot_r (9). */
typedef struct {
    num_t e[N_MAX];
    num_t edot[N_MAX];
    num_t s[N_MAX];
    num_t qr_dot[N_MAX];
    num_t qr_ddot[N_MAX];
} ctrl_err_t;

/* Validate in against cfg's limits (HAAC_OK, HAAC_ENONFINITE, HAAC_ERANGE). */
haac_err_t ctrl_check_input(const ctrl_cfg_t *cfg, const ctrl_in_t *in);
/* Zero torque, fault flag, err passed through. */
haac_err_t ctrl_safe_output(ctrl_out_t *out, haac_err_t err);
void ctrl_errors(const ctrl_cfg_t *cfg, const ctrl_in_t *in, ctrl_err_t *er);
/* Clamp torques if CTRL_F_TORQUE_SAT; sets CTRL_OUT_SAT flags; returns the
 * per-joint sign of the clamped excess (+1, -1, 0) in sat_dir. */
void ctrl_saturate(const ctrl_cfg_t *cfg, ctrl_out_t *out, int8_t *sat_dir);
/* p_next = p_hat - h*gain .* Phi^T w (eq. 9), projected if enabled.
 * Returns CTRL_OUT_PROJ if the projection was active. */
uint32_t ctrl_adapt(const ctrl_cfg_t *cfg, const num_acc_t *p_hat, const num_t *phi, const num_t *w,
                    num_acc_t *p_next);

#endif /* HAAC_CTRL_H */
