/*
 * model_eval.h - a model's regressor and D, C, G on float inputs, in one
 * numeric backend: the firmware's own model for host tools (the SIL library
 * exports it; haac.ident checks its Python regressor against it). Not used by
 * the drive; an image's linker drops it.
 */
#ifndef HAAC_MODEL_EVAL_H
#define HAAC_MODEL_EVAL_H

#include "haac_err.h"
#include "model_info.h"

/*
 * Phi(q, qdot, v, a) of model id (n x m, row-major) in phi; q, qdot, v, a hold
 * n values. HAAC_OK, HAAC_EINVAL (NULL, unknown model). Inputs are converted
 * with num_from_float (Q16.16: rounded, saturated), the result with num_to_float.
 */
haac_err_t model_eval_regressor_f32(model_id_t id, const float *q, const float *qdot, const float *v,
                                    const float *a, float *phi);
haac_err_t model_eval_regressor_q16(model_id_t id, const float *q, const float *qdot, const float *v,
                                    const float *a, float *phi);

/* D (n x n), C (n x n), G (n) of model id for parameters p (m values) at q,
 * qdot; the same errors. */
haac_err_t model_eval_dcg_f32(model_id_t id, const float *p, const float *q, const float *qdot, float *d,
                              float *c, float *g);
haac_err_t model_eval_dcg_q16(model_id_t id, const float *p, const float *q, const float *qdot, float *d,
                              float *c, float *g);

#endif /* HAAC_MODEL_EVAL_H */
