/*
 * ctrl_params.h - controller parameters, backend-neutral (SI units, float).
 *
 * This is the one place where every tunable of the three controllers is
 * named, with its unit and default. The presets reproduce the paper
 * (section III, cases 1-3) or add the production protections. Each numeric
 * backend converts a ctrl_params_t into its own ctrl_cfg_t (ctrl.h) at
 * configuration time; the control path never sees floats in the fixed build.
 *
 * Parameters can also be set one at a time by identifier (ctrl_params_set),
 * which is what the CAN "set parameter" command and the host tools use. The
 * identifiers are part of the protocol: firmware/proto/haac.dbc lists them
 * in the value table of ParamId, and a test checks the two agree.
 */
#ifndef HAAC_CTRL_PARAMS_H
#define HAAC_CTRL_PARAMS_H

#include <stdint.h>
#include "haac_config.h"
#include "haac_err.h"
#include "model_info.h"

typedef enum {
    CTRL_HAAC = 0, /* eqs. (4)-(9), (29): super-twisting + adaptive + feedback */
    CTRL_PDAC = 1, /* case 1: PD + adaptive model compensation              */
    CTRL_SMAC = 2, /* case 2: sliding mode + fixed model compensation       */
    CTRL_KIND_COUNT = 3
} ctrl_kind_t;

typedef enum {
    CTRL_PRESET_PAPER = 0,      /* the paper's cases, nothing added          */
    CTRL_PRESET_PRODUCTION = 1, /* + saturation, anti-windup, projection,
                                   semi-implicit super-twisting, kappa2 cap  */
    CTRL_PRESET_COUNT = 2
} ctrl_preset_t;

/* Feature flags: protections beyond the paper (all 0 in the paper preset). */
#define CTRL_F_TORQUE_SAT (1u << 0)  /* clamp |tau_i| <= torque_max_nm[i]          */
#define CTRL_F_ANTIWINDUP (1u << 1)  /* clamp and freeze the super-twisting integral */
#define CTRL_F_PROJECTION (1u << 2)  /* keep P-hat inside [p_min, p_max]           */
#define CTRL_F_ST_SEMI_IMPLICIT (1u << 3) /* semi-implicit discretisation of u_r (7) */
#define CTRL_F_KAPPA2_CAP (1u << 4)  /* kappa2 <= kappa2_max                       */
#define CTRL_F_ALL 0x1Fu

/* Flags of a step's output (ctrl_out_t.flags, ctrl_result_t.flags). */
#define CTRL_OUT_SAT(i) (1u << (i))   /* torque of joint i was clamped     */
#define CTRL_OUT_K2CAP (1u << 8)      /* a kappa2 was capped               */
#define CTRL_OUT_AW (1u << 9)         /* anti-windup held the integral     */
#define CTRL_OUT_PROJ (1u << 10)      /* projection held a parameter       */
#define CTRL_OUT_FAULT (1u << 15)     /* step failed, torque is zero       */

/* Where the maxima of eq. (29) come from. */
typedef enum {
    KAPPA2_SRC_MEASURED = 0, /* measured qdot, filtered difference for qddot */
    KAPPA2_SRC_DESIRED = 1   /* desired trajectory qd_dot, qd_ddot            */
} kappa2_src_t;

typedef struct {
    ctrl_kind_t kind;
    model_id_t model;
    uint32_t period_us; /* control period, 100..1250 us (10 kHz..800 Hz) */
    uint32_t features;  /* CTRL_F_* */

    /* common */
    float lambda[HAAC_MAX_JOINTS];       /* Lambda, sliding surface (1/s)     */
    float adapt_gain[HAAC_MAX_PARAMS];   /* P-hat' = -adapt_gain .* Phi^T s;
                                            paper (literal eq. 9): 1/5       */
    float p_hat0[HAAC_MAX_PARAMS];       /* initial (SM-AC: fixed) estimate   */
    float p_min[HAAC_MAX_PARAMS];        /* projection box                    */
    float p_max[HAAC_MAX_PARAMS];
    float torque_max_nm[HAAC_MAX_JOINTS];
    float q_limit_rad;          /* |q|, |q_d| beyond this: input rejected   */
    float qdot_limit_rad_s;     /* |qdot|, |qd_dot|                         */
    float qddot_limit_rad_s2;   /* |qd_ddot|                                */

    /* HAAC */
    float kf[HAAC_MAX_JOINTS];  /* K_f, feedback gain (N m s/rad)           */
    float kappa1;               /* super-twisting proportional gain          */
    float kappa2_scale;         /* the 3 of eq. (29)                         */
    float kappa2_delta;         /* delta of eq. (29)                         */
    float kappa2_window_s;      /* max over the last window; 0 = all time    */
    float kappa2_max;           /* cap (CTRL_F_KAPPA2_CAP)                   */
    uint32_t kappa2_source;     /* kappa2_src_t                              */
    float qddot_filter_hz;      /* cut-off of the qddot estimate             */
    float z_max_nm[HAAC_MAX_JOINTS];        /* anti-windup bound of the integral */
    float st_inertia_kgm2[HAAC_MAX_JOINTS]; /* nominal inertia, semi-implicit u_r */

    /* PD-AC */
    float kp[HAAC_MAX_JOINTS]; /* N m/rad   */
    float kd[HAAC_MAX_JOINTS]; /* N m s/rad */

    /* SM-AC */
    float smac_pbar[HAAC_MAX_PARAMS]; /* p-bar of zeta_j = |p-bar_j| + 0.5 */
    float smac_phi_offset;            /* the 0.1 of phi-bar = |phi| + 0.1   */
    float smac_zeta_offset;           /* the 0.5 of zeta                    */
} ctrl_params_t;

/* Parameter identifiers for ctrl_params_set/get (protocol values). */
typedef enum {
    PARAM_PERIOD_US = 1,
    PARAM_FEATURES = 2,
    PARAM_LAMBDA = 3,
    PARAM_ADAPT_GAIN = 4,
    PARAM_P_HAT0 = 5,
    PARAM_P_MIN = 6,
    PARAM_P_MAX = 7,
    PARAM_TORQUE_MAX_NM = 8,
    PARAM_Q_LIMIT_RAD = 9,
    PARAM_QDOT_LIMIT_RAD_S = 10,
    PARAM_QDDOT_LIMIT_RAD_S2 = 11,
    PARAM_KF = 12,
    PARAM_KAPPA1 = 13,
    PARAM_KAPPA2_SCALE = 14,
    PARAM_KAPPA2_DELTA = 15,
    PARAM_KAPPA2_WINDOW_S = 16,
    PARAM_KAPPA2_MAX = 17,
    PARAM_KAPPA2_SOURCE = 18,
    PARAM_QDDOT_FILTER_HZ = 19,
    PARAM_Z_MAX_NM = 20,
    PARAM_ST_INERTIA_KGM2 = 21,
    PARAM_KP = 22,
    PARAM_KD = 23,
    PARAM_SMAC_PBAR = 24,
    PARAM_SMAC_PHI_OFFSET = 25,
    PARAM_SMAC_ZETA_OFFSET = 26,
    PARAM_ID_MAX = 26
} ctrl_param_id_t;

/*
 * Fill p with a preset for (kind, model).
 * Returns HAAC_OK, or HAAC_EINVAL for an unknown kind, model or preset
 * (p is then left zeroed).
 */
haac_err_t ctrl_params_preset(ctrl_params_t *p, ctrl_kind_t kind, model_id_t model,
                              ctrl_preset_t preset);

/*
 * Set one parameter (index selects the joint or parameter element; scalars
 * take index 0). Returns HAAC_OK; HAAC_EINVAL for an unknown id or an index
 * out of range; HAAC_ENONFINITE for NaN/inf; HAAC_ERANGE for a value outside
 * the parameter's range. p is unchanged on error.
 */
haac_err_t ctrl_params_set(ctrl_params_t *p, uint32_t id, uint32_t index, float value);

/* Read one parameter; HAAC_EINVAL for an unknown id or index. */
haac_err_t ctrl_params_get(const ctrl_params_t *p, uint32_t id, uint32_t index, float *value);

/*
 * Check a whole parameter set (the same ranges as ctrl_params_set, plus
 * cross-checks such as p_min <= p_max). Returns HAAC_OK or the first error.
 */
haac_err_t ctrl_params_check(const ctrl_params_t *p);

#endif /* HAAC_CTRL_PARAMS_H */
