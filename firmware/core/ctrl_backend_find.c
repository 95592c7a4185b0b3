#include <string.h>
#include "ctrl_backend.h"

const ctrl_backend_t *ctrl_backend_find(const char *name)
{
    if (name == 0) {
        return 0;
    }
    if (strcmp(name, "f32") == 0 || strcmp(name, "float") == 0) {
        return &ctrl_backend_f32;
    }
    if (strcmp(name, "q16") == 0 || strcmp(name, "fixed") == 0) {
        return &ctrl_backend_q16;
    }
    return 0;
}
