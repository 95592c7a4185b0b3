/*
 * registry_model_info.inc - the rows of model_info_table (model_info.c), by model_id_t:
 * {name, n, m, p_nominal, inertia_min_kgm2, torque_rated_nm}.
 * Generated from firmware/proto/haac_registry.toml by `make gen` (host/haac/proto/registry.py);
 * do not edit: tests/host/test_registry.py fails when it is stale.
 */
{"arm2", 2, 3, {11.6052f, 3.957f, 5.1441f}, {4.918f, 0.754f}, {1500.0f, 600.0f}},
{"arm2-printed", 2, 3, {11.6052f, 3.957f, 5.1441f}, {4.918f, 0.754f}, {1500.0f, 600.0f}},
{"rig1", 1, 3, {58.85f, 20.0f, 18.5f}, {58.85f}, {412.0f}},
