/*
 * model.h - the robot model interface used by every controller.
 *
 * A model is a constant object describing n joints whose rigid-body
 * dynamics are linear in m parameters P:
 *
 *     D(q) a + C(q, qdot) v + G(q) = Phi(q, qdot, v, a) P          (eq. 14)
 *
 * The controllers only see this interface, so a new mechanism (the section IV
 * test rig, model_rig1) plugs in without touching the control law.
 * Matrices are row-major: d and c are n*n, phi is n*m, all of hn_t.
 */
#ifndef HAAC_MODEL_H
#define HAAC_MODEL_H

#include "num.h"

/* Model identifiers, shared by the configuration, the CAN protocol and the
 * host tools (see firmware/proto/haac.dbc, value table of Model). */
typedef enum {
    MODEL_ARM2 = 0,         /* paper 2-link arm, gravity row with cos q1  */
    MODEL_ARM2_PRINTED = 1, /* the same with the printed cos q2 (eq. 22)  */
    MODEL_RIG1 = 2,         /* section IV single-joint test rig           */
    MODEL_COUNT = 3
} model_id_t;

/* What is known of a model without choosing a numeric backend. */
typedef struct {
    const char *name;
    uint8_t n; /* joints */
    uint8_t m; /* parameters */
    /* Catalogue values of P (SI units), used by the presets for SM-AC's
     * fixed estimate, production initial estimates and projection bounds. */
    float p_nominal[HAAC_MAX_PARAMS];
    /* Smallest effective inertia 1/(D^-1)_ii over all q at p_nominal (kg m^2):
     * the safe nominal plant gain of the implicit super-twisting option. */
    float inertia_min_kgm2[HAAC_MAX_JOINTS];
    /* Torque the joint drive can deliver (N m): the production preset's
     * saturation limit. */
    float torque_rated_nm[HAAC_MAX_JOINTS];
} model_info_t;

/* Backend-neutral catalogue, indexed by model_id_t (model_info.c). */
extern const model_info_t model_info_table[MODEL_COUNT];

/* Catalogue entry for id, or NULL for an unknown id. */
const model_info_t *model_info(model_id_t id);

typedef struct haac_model haac_model_t;

struct haac_model {
    const model_info_t *info; /* name, n, m, catalogue values */
    uint8_t n;                /* joints (= info->n), <= HAAC_MAX_JOINTS    */
    uint8_t m;                /* parameters (= info->m), <= HAAC_MAX_PARAMS */
    /* D(q), C(q, qdot), G(q) for parameters p. Any of d, c, g may be NULL. */
    void (*dcg)(const haac_model_t *mdl, const hn_t *p, const hn_t *q, const hn_t *qdot,
                hn_t *d, hn_t *c, hn_t *g);
    /* Phi(q, qdot, v, a), n x m. */
    void (*regressor)(const haac_model_t *mdl, const hn_t *q, const hn_t *qdot, const hn_t *v,
                      const hn_t *a, hn_t *phi);
};

extern const haac_model_t model_arm2;
extern const haac_model_t model_arm2_printed;
extern const haac_model_t model_rig1;

/* The model with this id, or NULL for an unknown id. */
const haac_model_t *model_by_id(model_id_t id);

#endif /* HAAC_MODEL_H */
