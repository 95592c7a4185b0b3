/*
 * models.c - the model objects by identifier (the registry's [[model]] rows,
 * firmware/proto/haac_registry.toml: gen/registry_model_cases.inc).
 */
#include <stddef.h>
#include "model.h"

const haac_model_t *model_by_id(model_id_t id)
{
    switch (id) {
#include "gen/registry_model_cases.inc"
    case MODEL_COUNT: break;
    }
    return NULL;
}
