#include <stddef.h>
#include "model.h"

const haac_model_t *model_by_id(model_id_t id)
{
    switch (id) {
    case MODEL_ARM2: return &model_arm2;
    case MODEL_ARM2_PRINTED: return &model_arm2_printed;
    case MODEL_RIG1: return &model_rig1;
    case MODEL_COUNT: break;
    }
    return NULL;
}
