/*
 * model_info.h - what is known of each model without choosing a numeric
 * backend: identifiers, sizes, catalogue values (model_info.c).
 */
#ifndef HAAC_MODEL_INFO_H
#define HAAC_MODEL_INFO_H

#include <stdint.h>
#include "haac_config.h"
/* model_id_t (and ctrl_kind_t, ctrl_preset_t), from the registry */
#include "gen/registry.h"

/* What is known of a model without choosing a numeric backend. */
typedef struct {
    const char *name;
    uint8_t n; /* joints */
    uint8_t m; /* parameters */
    /* Catalogue values of P (SI units), used by the presets for SM-AC's
     * fixed estimate, production initial estimates and projection bounds. */
    float p_nominal[HAAC_MAX_PARAMS];
    /* Smallest effective inertia 1/(D^-1)_ii over all q at p_nominal (kg m^2):
     * the safe nominal plant gain of the semi-implicit super-twisting option. */
    float inertia_min_kgm2[HAAC_MAX_JOINTS];
    /* Torque the joint drive can deliver (N m): the production preset's
     * saturation limit. */
    float torque_rated_nm[HAAC_MAX_JOINTS];
} model_info_t;

/* Backend-neutral catalogue, indexed by model_id_t (model_info.c; the values
 * are the [[model]] rows of firmware/proto/haac_registry.toml). */
extern const model_info_t model_info_table[MODEL_COUNT];

/* Catalogue entry for id, or NULL for an unknown id. */
const model_info_t *model_info(model_id_t id);

#endif /* HAAC_MODEL_INFO_H */
