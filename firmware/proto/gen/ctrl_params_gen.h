/*
 * ctrl_params_gen.h - the controller parameters: their identifiers and ctrl_params_t.
 * Generated from firmware/proto/haac_params.toml by `make gen` (host/haac/proto/params.py);
 * do not edit: tests/host/test_params.py fails when it is stale.
 * Included by ctrl_params.h, which defines ctrl_kind_t and includes model_info.h.
 */
#ifndef HAAC_CTRL_PARAMS_GEN_H
#define HAAC_CTRL_PARAMS_GEN_H

/* Parameter identifiers for ctrl_params_set/get (protocol values: ParamSet.ParamId). */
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

/* The layout of the parameters (sizes; id, name, dimension and type of each) as one byte,
 * 1..255: the store keeps it in its record and loads no record of another layout. */
#define CTRL_PARAMS_LAYOUT_ID 0xD7u

/* A controller's whole configuration, in SI units (the unit ends each name). */
typedef struct {
    ctrl_kind_t kind;
    model_id_t model;
    uint32_t period_us;                     /* control period (10 kHz..800 Hz) [us] */
    uint32_t features;                      /* CTRL_F_* protections beyond the paper; preset: 0 (paper), the production set */
    float lambda[HAAC_MAX_JOINTS];          /* Lambda of the sliding surface, eq. (4) [1/s] */
    float adapt_gain[HAAC_MAX_PARAMS];      /* P-hat' = -adapt_gain .* Phi^T s; preset: 1/5 (eq. 9 read literally), SM-AC 0 */
    float p_hat0[HAAC_MAX_PARAMS];          /* initial (SM-AC: fixed) estimate; preset: 0, SM-AC 0.95 x nominal, production and rig1 the nominal */
    float p_min[HAAC_MAX_PARAMS];           /* projection box, lower bound; preset: half the nominal parameter (twice if negative) */
    float p_max[HAAC_MAX_PARAMS];           /* projection box, upper bound; preset: twice the nominal parameter (half if negative) */
    float torque_max_nm[HAAC_MAX_JOINTS];   /* torque limit (CTRL_F_TORQUE_SAT); preset: the model's rated torque [N m] */
    float q_limit_rad;                      /* |q|, |q_d| beyond this: input rejected (rig1 presets: 30000) [rad] */
    float qdot_limit_rad_s;                 /* |qdot|, |qd_dot| beyond this: input rejected [rad/s] */
    float qddot_limit_rad_s2;               /* |qd_ddot| beyond this: input rejected [rad/s^2] */
    float kf[HAAC_MAX_JOINTS];              /* K_f, feedback gain (HAAC) [N m s/rad] */
    float kappa1;                           /* super-twisting proportional gain (HAAC) */
    float kappa2_scale;                     /* the 3 of eq. (29) */
    float kappa2_delta;                     /* delta of eq. (29) */
    float kappa2_window_s;                  /* eq. (29) takes the maxima over the last window; 0 = all time [s] */
    float kappa2_max;                       /* cap of kappa2 (CTRL_F_KAPPA2_CAP) */
    uint32_t kappa2_source;                 /* kappa2_src_t: 0 measured qdot and filtered qddot, 1 the desired trajectory */
    float qddot_filter_hz;                  /* cut-off of the qddot estimate (below the Nyquist frequency) [Hz] */
    float z_max_nm[HAAC_MAX_JOINTS];        /* anti-windup bound of the super-twisting integral; preset: half the torque limit [N m] */
    float st_inertia_kgm2[HAAC_MAX_JOINTS]; /* nominal inertia of the semi-implicit u_r; preset: the model's smallest [kg m^2] */
    float kp[HAAC_MAX_JOINTS];              /* proportional gain (PD-AC) [N m/rad] */
    float kd[HAAC_MAX_JOINTS];              /* derivative gain (PD-AC) [N m s/rad] */
    float smac_pbar[HAAC_MAX_PARAMS];       /* p-bar of zeta_j = |p-bar_j| + 0.5 (SM-AC); preset: 5 % of the nominal parameter */
    float smac_phi_offset;                  /* the 0.1 of phi-bar = |phi| + 0.1 (SM-AC) */
    float smac_zeta_offset;                 /* the 0.5 of zeta (SM-AC) */
} ctrl_params_t;

#endif /* HAAC_CTRL_PARAMS_GEN_H */
