/*
 * registry_presets.inc - the presets: which ones each law has, and what they set
 * (ctrl_params.c, which defines preset_value_t and PRESET_ANY).
 * Generated from firmware/proto/haac_registry.toml by `make gen` (host/haac/proto/registry.py);
 * do not edit: tests/host/test_registry.py fails when it is stale.
 */

/* The presets each law has, by ctrl_kind_t (bit ctrl_preset_t): a law without the one asked
 * for is refused (HAAC_EINVAL). */
static const uint8_t law_presets[CTRL_KIND_COUNT] = {
    0x03u, /* haac: paper, production */
    0x03u, /* pdac: paper, production */
    0x03u, /* smac: paper, production */
};

/* The values the presets set, applied in this order after the defaults and the model's catalogue
 * values: the models' overrides (every preset), then each law's preset. Rows:
 * {law, model, preset, parameter (| PRESET_NOMINAL: value x the model's p_nominal), value}. */
static const preset_value_t preset_values[] = {
    {PRESET_ANY, MODEL_RIG1, PRESET_ANY, PARAM_Q_LIMIT_RAD, 30000.0f}, /* rig1 */
    {PRESET_ANY, MODEL_RIG1, PRESET_ANY, PARAM_P_HAT0 | PRESET_NOMINAL, 1.0f}, /* rig1 */
    {CTRL_HAAC, PRESET_ANY, CTRL_PRESET_PAPER, PARAM_ADAPT_GAIN, 0.2f}, /* haac paper */
    {CTRL_HAAC, PRESET_ANY, CTRL_PRESET_PRODUCTION, PARAM_ADAPT_GAIN, 0.2f}, /* haac production */
    {CTRL_HAAC, PRESET_ANY, CTRL_PRESET_PRODUCTION, PARAM_P_HAT0 | PRESET_NOMINAL, 1.0f}, /* haac production */
    {CTRL_HAAC, PRESET_ANY, CTRL_PRESET_PRODUCTION, PARAM_FEATURES, 31.0f}, /* haac production */
    {CTRL_PDAC, PRESET_ANY, CTRL_PRESET_PAPER, PARAM_ADAPT_GAIN, 0.2f}, /* pdac paper */
    {CTRL_PDAC, PRESET_ANY, CTRL_PRESET_PRODUCTION, PARAM_ADAPT_GAIN, 0.2f}, /* pdac production */
    {CTRL_PDAC, PRESET_ANY, CTRL_PRESET_PRODUCTION, PARAM_P_HAT0 | PRESET_NOMINAL, 1.0f}, /* pdac production */
    {CTRL_PDAC, PRESET_ANY, CTRL_PRESET_PRODUCTION, PARAM_FEATURES, 5.0f}, /* pdac production */
    {CTRL_SMAC, PRESET_ANY, CTRL_PRESET_PAPER, PARAM_P_HAT0 | PRESET_NOMINAL, 0.95f}, /* smac paper */
    {CTRL_SMAC, PRESET_ANY, CTRL_PRESET_PRODUCTION, PARAM_P_HAT0 | PRESET_NOMINAL, 0.95f}, /* smac production */
    {CTRL_SMAC, PRESET_ANY, CTRL_PRESET_PRODUCTION, PARAM_FEATURES, 5.0f}, /* smac production */
};
