/*
 * model_eval.c - model_eval.h in this numeric backend (compiled once per
 * backend: the functions are model_eval_*_f32 and _q16).
 */
#include <stddef.h>
#include "model.h"
#include "model_eval.h"

#if HAAC_NUM_FIXED
#define model_eval_regressor model_eval_regressor_q16
#define model_eval_dcg model_eval_dcg_q16
#else
#define model_eval_regressor model_eval_regressor_f32
#define model_eval_dcg model_eval_dcg_f32
#endif

static void to_num(const float *x, uint8_t n, num_t *out)
{
    uint8_t i;
    for (i = 0; i < n; i++) {
        out[i] = num_from_float(x[i]);
    }
}

static void to_float(const num_t *x, uint32_t n, float *out)
{
    uint32_t i;
    for (i = 0; i < n; i++) {
        out[i] = num_to_float(x[i]);
    }
}

haac_err_t model_eval_regressor(model_id_t id, const float *q, const float *qdot, const float *v, const float *a,
                                float *phi)
{
    const haac_model_t *mdl = model_by_id(id);
    num_t nq[HAAC_MAX_JOINTS];
    num_t nqd[HAAC_MAX_JOINTS];
    num_t nv[HAAC_MAX_JOINTS];
    num_t na[HAAC_MAX_JOINTS];
    num_t out[HAAC_MAX_JOINTS * HAAC_MAX_PARAMS];

    if (mdl == NULL || q == NULL || qdot == NULL || v == NULL || a == NULL || phi == NULL) {
        return HAAC_EINVAL;
    }
    to_num(q, mdl->n, nq);
    to_num(qdot, mdl->n, nqd);
    to_num(v, mdl->n, nv);
    to_num(a, mdl->n, na);
    mdl->regressor(mdl, nq, nqd, nv, na, out);
    to_float(out, (uint32_t)mdl->n * mdl->m, phi);
    return HAAC_OK;
}

haac_err_t model_eval_dcg(model_id_t id, const float *p, const float *q, const float *qdot, float *d, float *c,
                          float *g)
{
    const haac_model_t *mdl = model_by_id(id);
    num_t np[HAAC_MAX_PARAMS];
    num_t nq[HAAC_MAX_JOINTS];
    num_t nqd[HAAC_MAX_JOINTS];
    num_t nd[HAAC_MAX_JOINTS * HAAC_MAX_JOINTS];
    num_t nc[HAAC_MAX_JOINTS * HAAC_MAX_JOINTS];
    num_t ng[HAAC_MAX_JOINTS];

    if (mdl == NULL || p == NULL || q == NULL || qdot == NULL || d == NULL || c == NULL || g == NULL) {
        return HAAC_EINVAL;
    }
    to_num(p, mdl->m, np);
    to_num(q, mdl->n, nq);
    to_num(qdot, mdl->n, nqd);
    mdl->dcg(mdl, np, nq, nqd, nd, nc, ng);
    to_float(nd, (uint32_t)mdl->n * mdl->n, d);
    to_float(nc, (uint32_t)mdl->n * mdl->n, c);
    to_float(ng, mdl->n, g);
    return HAAC_OK;
}
