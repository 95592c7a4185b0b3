/*
 * arm2_plant.h - a simple double-precision plant for C closed-loop tests:
 * the 2-link arm of eq. (1) with the true parameters, the disturbance (26),
 * fixed-step RK4 with substeps and zero-order hold on the torque.
 * (The host simulator has its own, independent plant in Python.)
 */
#ifndef HAAC_TEST_ARM2_PLANT_H
#define HAAC_TEST_ARM2_PLANT_H

#include <math.h>

typedef struct {
    double q[2];
    double qd[2];
    double t;
} arm2_plant_t;

static inline void arm2_plant_init(arm2_plant_t *p)
{
    p->q[0] = 1.0; /* eq. (24) */
    p->q[1] = 0.1;
    p->qd[0] = 0.0;
    p->qd[1] = 0.0;
    p->t = 0.0;
}

static inline void arm2_plant_accel(double t, const double *q, const double *qd, const double *tau,
                                    double *qdd)
{
    const double p1 = 11.6052, p2 = 3.9570, p3 = 5.1441, g1 = 9.8 / 1.3;
    double c2 = cos(q[1]), s2 = sin(q[1]), c12 = cos(q[0] + q[1]);
    double d11 = p1 + p2 + 2 * p3 * c2, d12 = p2 + p3 * c2, d22 = p2;
    double h1 = -p3 * s2 * (2 * qd[0] * qd[1] + qd[1] * qd[1]) + p1 * g1 * cos(q[0]) + p3 * g1 * c12 +
                3.0 * qd[0] * sin(t);
    double h2 = p3 * s2 * qd[0] * qd[0] + p3 * g1 * c12 + 3.0 * qd[1] * cos(t);
    double r1 = tau[0] - h1, r2 = tau[1] - h2;
    double det = d11 * d22 - d12 * d12;
    qdd[0] = (d22 * r1 - d12 * r2) / det;
    qdd[1] = (d11 * r2 - d12 * r1) / det;
}

/* Advance by h with constant tau, in n RK4 substeps. */
static inline void arm2_plant_step(arm2_plant_t *p, const double *tau, double h, int n)
{
    double dt = h / n;
    int s, i;
    for (s = 0; s < n; s++) {
        double k1q[2], k1v[2], k2q[2], k2v[2], k3q[2], k3v[2], k4q[2], k4v[2], q[2], v[2];
        double t = p->t;
        for (i = 0; i < 2; i++) k1q[i] = p->qd[i];
        arm2_plant_accel(t, p->q, p->qd, tau, k1v);
        for (i = 0; i < 2; i++) { q[i] = p->q[i] + 0.5 * dt * k1q[i]; v[i] = p->qd[i] + 0.5 * dt * k1v[i]; }
        for (i = 0; i < 2; i++) k2q[i] = v[i];
        arm2_plant_accel(t + 0.5 * dt, q, v, tau, k2v);
        for (i = 0; i < 2; i++) { q[i] = p->q[i] + 0.5 * dt * k2q[i]; v[i] = p->qd[i] + 0.5 * dt * k2v[i]; }
        for (i = 0; i < 2; i++) k3q[i] = v[i];
        arm2_plant_accel(t + 0.5 * dt, q, v, tau, k3v);
        for (i = 0; i < 2; i++) { q[i] = p->q[i] + dt * k3q[i]; v[i] = p->qd[i] + dt * k3v[i]; }
        for (i = 0; i < 2; i++) k4q[i] = v[i];
        arm2_plant_accel(t + dt, q, v, tau, k4v);
        for (i = 0; i < 2; i++) {
            p->q[i] += dt / 6.0 * (k1q[i] + 2 * k2q[i] + 2 * k3q[i] + k4q[i]);
            p->qd[i] += dt / 6.0 * (k1v[i] + 2 * k2v[i] + 2 * k3v[i] + k4v[i]);
        }
        p->t += dt;
    }
}

static inline int32_t arm2_to_q16(double x)
{
    double v = x * 65536.0;
    if (v > 2147483647.0) return INT32_MAX;
    if (v < -2147483647.0) return -INT32_MAX;
    return (int32_t)(v >= 0 ? v + 0.5 : v - 0.5);
}

#endif /* HAAC_TEST_ARM2_PLANT_H */
