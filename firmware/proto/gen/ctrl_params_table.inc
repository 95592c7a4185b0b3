/*
 * ctrl_params_table.inc - rows of param_table in ctrl_params.c:
 * {id, dimension, stored as uint32_t, offset, min, max, default}.
 * Generated from firmware/proto/haac_params.toml by `make gen` (host/haac/proto/params.py);
 * do not edit: tests/host/test_params.py fails when it is stale.
 */
{PARAM_PERIOD_US, DIM_SCALAR, 1u, (uint16_t)offsetof(ctrl_params_t, period_us), 100.0f, 1250.0f, 1250.0f},
{PARAM_FEATURES, DIM_SCALAR, 1u, (uint16_t)offsetof(ctrl_params_t, features), 0.0f, 31.0f, 0.0f},
{PARAM_LAMBDA, DIM_JOINTS, 0u, (uint16_t)offsetof(ctrl_params_t, lambda), 0.0f, 1000.0f, 5.0f},
{PARAM_ADAPT_GAIN, DIM_PARAMS, 0u, (uint16_t)offsetof(ctrl_params_t, adapt_gain), 0.0f, 100.0f, 0.0f},
{PARAM_P_HAT0, DIM_PARAMS, 0u, (uint16_t)offsetof(ctrl_params_t, p_hat0), -10000.0f, 10000.0f, 0.0f},
{PARAM_P_MIN, DIM_PARAMS, 0u, (uint16_t)offsetof(ctrl_params_t, p_min), -10000.0f, 10000.0f, 0.0f},
{PARAM_P_MAX, DIM_PARAMS, 0u, (uint16_t)offsetof(ctrl_params_t, p_max), -10000.0f, 10000.0f, 0.0f},
{PARAM_TORQUE_MAX_NM, DIM_JOINTS, 0u, (uint16_t)offsetof(ctrl_params_t, torque_max_nm), 0.0f, 30000.0f, 0.0f},
{PARAM_Q_LIMIT_RAD, DIM_SCALAR, 0u, (uint16_t)offsetof(ctrl_params_t, q_limit_rad), 0.0f, 30000.0f, 1000.0f},
{PARAM_QDOT_LIMIT_RAD_S, DIM_SCALAR, 0u, (uint16_t)offsetof(ctrl_params_t, qdot_limit_rad_s), 0.0f, 30000.0f, 1000.0f},
{PARAM_QDDOT_LIMIT_RAD_S2, DIM_SCALAR, 0u, (uint16_t)offsetof(ctrl_params_t, qddot_limit_rad_s2), 0.0f, 30000.0f, 20000.0f},
{PARAM_KF, DIM_JOINTS, 0u, (uint16_t)offsetof(ctrl_params_t, kf), 0.0f, 10000.0f, 200.0f},
{PARAM_KAPPA1, DIM_SCALAR, 0u, (uint16_t)offsetof(ctrl_params_t, kappa1), 0.0f, 10000.0f, 5.0f},
{PARAM_KAPPA2_SCALE, DIM_SCALAR, 0u, (uint16_t)offsetof(ctrl_params_t, kappa2_scale), 0.0f, 100.0f, 3.0f},
{PARAM_KAPPA2_DELTA, DIM_SCALAR, 0u, (uint16_t)offsetof(ctrl_params_t, kappa2_delta), 0.0f, 10000.0f, 0.1f},
{PARAM_KAPPA2_WINDOW_S, DIM_SCALAR, 0u, (uint16_t)offsetof(ctrl_params_t, kappa2_window_s), 0.0f, 100.0f, 1.0f},
{PARAM_KAPPA2_MAX, DIM_SCALAR, 0u, (uint16_t)offsetof(ctrl_params_t, kappa2_max), 0.0f, 30000.0f, 500.0f},
{PARAM_KAPPA2_SOURCE, DIM_SCALAR, 1u, (uint16_t)offsetof(ctrl_params_t, kappa2_source), 0.0f, 1.0f, 0.0f},
{PARAM_QDDOT_FILTER_HZ, DIM_SCALAR, 0u, (uint16_t)offsetof(ctrl_params_t, qddot_filter_hz), 0.1f, 5000.0f, 20.0f},
{PARAM_Z_MAX_NM, DIM_JOINTS, 0u, (uint16_t)offsetof(ctrl_params_t, z_max_nm), 0.0f, 30000.0f, 0.0f},
{PARAM_ST_INERTIA_KGM2, DIM_JOINTS, 0u, (uint16_t)offsetof(ctrl_params_t, st_inertia_kgm2), 0.001f, 10000.0f, 1.0f},
{PARAM_KP, DIM_JOINTS, 0u, (uint16_t)offsetof(ctrl_params_t, kp), 0.0f, 10000.0f, 150.0f},
{PARAM_KD, DIM_JOINTS, 0u, (uint16_t)offsetof(ctrl_params_t, kd), 0.0f, 10000.0f, 550.0f},
{PARAM_SMAC_PBAR, DIM_PARAMS, 0u, (uint16_t)offsetof(ctrl_params_t, smac_pbar), 0.0f, 10000.0f, 0.0f},
{PARAM_SMAC_PHI_OFFSET, DIM_SCALAR, 0u, (uint16_t)offsetof(ctrl_params_t, smac_phi_offset), 0.0f, 1000.0f, 0.1f},
{PARAM_SMAC_ZETA_OFFSET, DIM_SCALAR, 0u, (uint16_t)offsetof(ctrl_params_t, smac_zeta_offset), 0.0f, 1000.0f, 0.5f},
