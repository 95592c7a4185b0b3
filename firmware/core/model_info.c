/*
 * model_info.c - the backend-neutral model catalogue: the [[model]] rows of
 * firmware/proto/haac_registry.toml (their comments say where each value
 * comes from), generated into gen/registry_model_info.inc by `make gen`.
 */
#include <stddef.h>
#include "model_info.h"

const model_info_t model_info_table[MODEL_COUNT] = {
#include "gen/registry_model_info.inc"
};

const model_info_t *model_info(model_id_t id)
{
    if ((unsigned)id >= (unsigned)MODEL_COUNT) {
        return NULL;
    }
    return &model_info_table[id];
}
