/*
 * model_arm2.c - the paper's two-link arm, eqs. (20)-(22).
 *
 * P = [p1 p2 p3] = [(m1+m2) l1^2, m2 l2^2, m2 l1 l2] (kg m^2), g1 = g / l1.
 * Point masses at the link tips, angles from the horizontal. The gravity row
 * of eq. (22) is printed as p1 g1 cos q2; the Lagrangian gives cos q1
 * (docs/interpretation.md, item M1). model_arm2 uses cos q1, model_arm2_printed
 * keeps the printed form so that the difference can be shown.
 *
 * Regressor (derived here from (20)-(22); identity tested in test_model.c):
 *   row 1: [ a1 + g1 c1,  a1 + a2,  c2 (2 a1 + a2) - s2 (qd2 v1 + (qd1 + qd2) v2) + g1 c12 ]
 *   row 2: [ 0,           a1 + a2,  c2 a1 + s2 qd1 v1 + g1 c12 ]
 * with c1 = cos q1 (cos q2 for the printed variant), c2 = cos q2, s2 = sin q2,
 * c12 = cos(q1 + q2).
 */
#include <stddef.h>
#include "model.h"

#define ARM2_G_MPS2 9.8
#define ARM2_L1_M 1.3
#define ARM2_G1 (ARM2_G_MPS2 / ARM2_L1_M)

typedef struct {
    num_t c1; /* cosine in the p1 gravity term: cos q1 or (printed) cos q2 */
    num_t c2;
    num_t s2;
    num_t c12;
} arm2_trig_t;

/*
 * Two sine/cosine evaluations instead of three: cos(q1 + q2) from the angle
 * sum, c12 = c1 c2 - s1 s2, the two products summed exactly (Q32.32 in the
 * fixed backend) and rounded once. With e the sin/cos error bound of
 * docs/numerics.md, |c12 error| <= e (|c2| + |s2| + |c1| + |s1|) + rounding
 * <= 2 sqrt(2) e + 1/2 LSB (Q16.16) or a few ulp (float); measured over
 * [-200, 200] rad for both angles: 2.6e-5 (float, dominated by the float
 * angles themselves, as for sin/cos) and 2.7e-5 (Q16.16), against the 2e-3
 * and 3e-2 of tests/unit/test_model.c. It also avoids rounding the sum
 * q1 + q2 itself.
 */
static void arm2_trig(const haac_model_t *mdl, const num_t *q, arm2_trig_t *t)
{
    num_t s1;
    num_t c1;

    num_sincos(q[1], &t->s2, &t->c2);
    num_sincos(q[0], &s1, &c1);
    /* one rounding: the difference of the two exact products (num_dot_t) */
    t->c12 = num_dot_round(num_dot_mac(num_dot_mul(c1, t->c2), num_neg(s1), t->s2));
    t->c1 = mdl->info == &model_info_table[MODEL_ARM2_PRINTED] ? t->c2 : c1;
}

static void arm2_dcg(const haac_model_t *mdl, const num_t *p, const num_t *q, const num_t *qdot,
                     num_t *d, num_t *c, num_t *g)
{
    const num_t g1 = NUM_C(ARM2_G1);
    arm2_trig_t t;
    num_t p3c2;
    num_t p3s2;

    arm2_trig(mdl, q, &t);
    p3c2 = num_mul(p[2], t.c2);
    p3s2 = num_mul(p[2], t.s2);
    if (d != NULL) {
        d[0] = num_add(num_add(p[0], p[1]), num_add(p3c2, p3c2));
        d[1] = num_add(p[1], p3c2);
        d[2] = d[1];
        d[3] = p[1];
    }
    if (c != NULL) {
        c[0] = num_neg(num_mul(p3s2, qdot[1]));
        c[1] = num_neg(num_mul(p3s2, num_add(qdot[0], qdot[1])));
        c[2] = num_mul(p3s2, qdot[0]);
        c[3] = NUM_ZERO;
    }
    if (g != NULL) {
        num_t p3g1c12 = num_mul(num_mul(p[2], g1), t.c12);
        g[0] = num_add(num_mul(num_mul(p[0], g1), t.c1), p3g1c12);
        g[1] = p3g1c12;
    }
}

/* The products with a sine or cosine use num_mul_fits: |sin|, |cos| <= 1
 * (NUM_ONE in Q16.16, num_q16.h), so |x sin| <= |x| <= NUM_MAX; g1 c1 and
 * g1 c12 stay below 7.6 in magnitude (|c12| <= 1 + 3e-5). The velocity
 * products can saturate and keep num_mul. */
static void arm2_regressor(const haac_model_t *mdl, const num_t *q, const num_t *qdot,
                           const num_t *v, const num_t *a, num_t *phi)
{
    const num_t g1 = NUM_C(ARM2_G1);
    arm2_trig_t t;
    num_t a12;
    num_t g1c12;
    num_t cor1;

    arm2_trig(mdl, q, &t);
    a12 = num_add(a[0], a[1]);
    g1c12 = num_mul_fits(g1, t.c12);
    /* s2 (qd2 v1 + (qd1 + qd2) v2) */
    cor1 = num_mul_fits(num_add(num_mul(qdot[1], v[0]), num_mul(num_add(qdot[0], qdot[1]), v[1])), t.s2);

    phi[0] = num_add(a[0], num_mul_fits(g1, t.c1));
    phi[1] = a12;
    phi[2] = num_add(num_sub(num_mul_fits(num_add(a[0], a12), t.c2), cor1), g1c12);
    phi[3] = NUM_ZERO;
    phi[4] = a12;
    phi[5] = num_add(num_add(num_mul_fits(a[0], t.c2), num_mul(num_mul_fits(qdot[0], t.s2), v[0])),
                    g1c12);
}

const haac_model_t model_arm2 = {
    &model_info_table[MODEL_ARM2], 2, 3, arm2_dcg, arm2_regressor,
};

const haac_model_t model_arm2_printed = {
    &model_info_table[MODEL_ARM2_PRINTED], 2, 3, arm2_dcg, arm2_regressor,
};
