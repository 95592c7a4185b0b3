/*
 * registry.h - the control laws, the presets and the plant models: identifiers, names.
 * Generated from firmware/proto/haac_registry.toml by `make gen` (host/haac/proto/registry.py);
 * do not edit: tests/host/test_registry.py fails when it is stale.
 */
#ifndef HAAC_REGISTRY_H
#define HAAC_REGISTRY_H

/* The control laws (the protocol's Controller values, SelectController's Arg). */
typedef enum {
    CTRL_HAAC = 0, /* eqs. (4)-(9), (29): super-twisting + adaptive + feedback */
    CTRL_PDAC = 1, /* case 1: PD + adaptive model compensation */
    CTRL_SMAC = 2, /* case 2: sliding mode + fixed model compensation */
    CTRL_KIND_COUNT = 3
} ctrl_kind_t;

/* The parameter presets (SelectController's Value); a law has the ones its row lists. */
typedef enum {
    CTRL_PRESET_PAPER = 0, /* the paper's cases, nothing added */
    CTRL_PRESET_PRODUCTION = 1, /* + saturation, anti-windup, projection, semi-implicit super-twisting, kappa2 cap */
    CTRL_PRESET_COUNT = 2
} ctrl_preset_t;

/* The plant models (0x2010 sub 2). */
typedef enum {
    MODEL_ARM2 = 0, /* paper 2-link arm, gravity row with cos q1 */
    MODEL_ARM2_PRINTED = 1, /* the same with the printed cos q2 (eq. 22) */
    MODEL_RIG1 = 2, /* section IV single-joint test rig */
    MODEL_COUNT = 3
} model_id_t;

/* The names, by identifier (initialisers of const char *const arrays), and as --help lists them. */
#define CTRL_KIND_NAMES {"haac", "pdac", "smac"}
#define CTRL_KIND_NAMES_HELP "haac | pdac | smac"
#define CTRL_KIND_NAMES_TEXT "haac, pdac or smac"
#define CTRL_PRESET_NAMES {"paper", "production"}
#define CTRL_PRESET_NAMES_HELP "paper | production"
#define CTRL_PRESET_NAMES_TEXT "paper or production"
#define MODEL_NAMES {"arm2", "arm2-printed", "rig1"}
#define MODEL_NAMES_HELP "arm2 | arm2-printed | rig1"
#define MODEL_NAMES_TEXT "arm2, arm2-printed or rig1"

#endif /* HAAC_REGISTRY_H */
