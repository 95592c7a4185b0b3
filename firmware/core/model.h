/*
 * model.h - the robot model interface used by every controller.
 *
 * A model is a constant object describing n joints whose rigid-body
 * dynamics are linear in m parameters P:
 *
 *     D(q) a + C(q, qdot) v + G(q) = Phi(q, qdot, v, a) P          (eq. 14)
 *
 * The controllers only see this interface, so a new mechanism (the section IV
 * test rig, model_rig1) plugs in without touching the control law: a new
 * model is its file (model_<x>.c, defining model_<name> over
 * &model_info_table[MODEL_<NAME>]) and its row of
 * firmware/proto/haac_registry.toml, then `make gen` (docs/design.md).
 * Matrices are row-major: d and c are n*n, phi is n*m, all of num_t.
 */
#ifndef HAAC_MODEL_H
#define HAAC_MODEL_H

#include "num.h"
#include "model_info.h"

typedef struct haac_model haac_model_t;

struct haac_model {
    const model_info_t *info; /* name, n, m, catalogue values */
    uint8_t n;                /* joints (= info->n), <= HAAC_MAX_JOINTS    */
    uint8_t m;                /* parameters (= info->m), <= HAAC_MAX_PARAMS */
    /* D(q), C(q, qdot), G(q) for parameters p. Any of d, c, g may be NULL. */
    void (*dcg)(const haac_model_t *mdl, const num_t *p, const num_t *q, const num_t *qdot,
                num_t *d, num_t *c, num_t *g);
    /* Phi(q, qdot, v, a), n x m. */
    void (*regressor)(const haac_model_t *mdl, const num_t *q, const num_t *qdot, const num_t *v,
                      const num_t *a, num_t *phi);
};

/* The model objects: model_<name> of each [[model]] row of
 * firmware/proto/haac_registry.toml, defined in its source file. */
#include "gen/registry_models.h"

/* The model with this id, or NULL for an unknown id. */
const haac_model_t *model_by_id(model_id_t id);

#endif /* HAAC_MODEL_H */
