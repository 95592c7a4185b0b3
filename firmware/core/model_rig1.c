/*
 * model_rig1.c - the section IV joint test rig as a rigid one-joint model,
 * seen from the output (arm) side of the RV reducer (docs/rig.md):
 *
 *     J q'' + b q' + g_r cos q = tau
 *
 * with J the arm, counterweight and reflected motor inertia, b viscous
 * friction, g_r the residual gravity torque of the counterweighted arm
 * (q = 0 horizontal). In the model interface C(q, q') = b (a constant
 * "velocity" term) and G(q) = g_r cos q, so D a + C v + G = Phi P with
 *
 *     P = [J, b, g_r],   Phi(q, q', v, a) = [a, v, cos q].
 *
 * The torsional compliance of the reducer is deliberately not in the model:
 * it is what the vibration test measures (the plant has it).
 */
#include <stddef.h>
#include "model.h"

static void rig1_dcg(const haac_model_t *mdl, const num_t *p, const num_t *q, const num_t *qdot,
                     num_t *d, num_t *c, num_t *g)
{
    num_t s;
    num_t co;

    (void)mdl;
    (void)qdot;
    if (d != NULL) {
        d[0] = p[0];
    }
    if (c != NULL) {
        c[0] = p[1];
    }
    if (g != NULL) {
        num_sincos(q[0], &s, &co);
        g[0] = num_mul(p[2], co);
    }
}

static void rig1_regressor(const haac_model_t *mdl, const num_t *q, const num_t *qdot, const num_t *v,
                           const num_t *a, num_t *phi)
{
    num_t s;
    num_t co;

    (void)mdl;
    (void)qdot;
    num_sincos(q[0], &s, &co);
    phi[0] = a[0];
    phi[1] = v[0];
    phi[2] = co;
}

const haac_model_t model_rig1 = {
    &model_info_table[MODEL_RIG1], 1, 3, rig1_dcg, rig1_regressor,
};
