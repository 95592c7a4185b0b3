/*
 * ctrl_backend.c - one numeric backend behind ctrl_backend_t. Compiled per
 * backend (the exported object is ctrl_backend_f32 or ctrl_backend_q16).
 */
#include <stddef.h>
#include <string.h>
#include "ctrl.h"
#include "traj.h"
#include "excite.h"
#include "ctrl_backend.h"

typedef struct {
    ctrl_cfg_t cfg;
    ctrl_state_t st;
    traj_cfg_t traj;
    excite_cfg_t exc;
    uint8_t configured;
} backend_ctx_t;

HAAC_STATIC_ASSERT(sizeof(backend_ctx_t) <= CTRL_CTX_BYTES, ctx_fits);

static backend_ctx_t *ctx_of(ctrl_ctx_t *ctx) { return (backend_ctx_t *)(void *)ctx->bytes; }

static haac_err_t backend_configure(ctrl_ctx_t *ctx, const ctrl_params_t *p, const traj_params_t *t)
{
    backend_ctx_t *c;
    haac_err_t err;

    if (ctx == NULL || p == NULL || t == NULL) {
        return HAAC_EINVAL;
    }
    c = ctx_of(ctx);
    memset(c, 0, sizeof *c);
    err = ctrl_cfg_init(&c->cfg, p);
    if (err == HAAC_OK) {
        err = traj_init(&c->traj, t, c->cfg.n, c->cfg.period_us);
    }
    if (err == HAAC_OK) {
        excite_init(&c->exc, t, c->cfg.n, c->cfg.torque_max);
        err = ctrl_state_init(&c->cfg, &c->st);
    }
    c->configured = err == HAAC_OK ? 1u : 0u;
    return err;
}

static haac_err_t backend_reset(ctrl_ctx_t *ctx)
{
    backend_ctx_t *c;

    if (ctx == NULL) {
        return HAAC_EINVAL;
    }
    c = ctx_of(ctx);
    if (!c->configured) {
        return HAAC_ESTATE;
    }
    return ctrl_state_init(&c->cfg, &c->st);
}

static haac_err_t backend_set_traj(ctrl_ctx_t *ctx, const traj_params_t *t)
{
    backend_ctx_t *c;
    haac_err_t err;

    if (ctx == NULL || t == NULL) {
        return HAAC_EINVAL;
    }
    c = ctx_of(ctx);
    if (!c->configured) {
        return HAAC_ESTATE;
    }
    /* in place, no copy on the stack: traj_init checks t before it writes anything */
    err = traj_init(&c->traj, t, c->cfg.n, c->cfg.period_us);
    if (err == HAAC_OK) {
        excite_init(&c->exc, t, c->cfg.n, c->cfg.torque_max);
    }
    return err;
}

/* Every field of out is written (no memset per step): joints >= n and
 * parameters >= m as zero, like the controllers' own outputs. ci is filled
 * for joints 0..n-1 only, which is all that ctrl_step reads. */
static haac_err_t backend_step(ctrl_ctx_t *ctx, uint32_t k, const ctrl_sample_t *in, ctrl_result_t *out)
{
    backend_ctx_t *c;
    ctrl_in_t ci;
    ctrl_out_t co;
    haac_err_t err;
    uint32_t n;
    uint32_t m;
    uint32_t i;

    if (out == NULL) {
        return HAAC_EINVAL;
    }
    if (ctx == NULL || in == NULL) {
        memset(out, 0, sizeof *out);
        out->flags = CTRL_OUT_FAULT;
        return HAAC_EINVAL;
    }
    c = ctx_of(ctx);
    if (!c->configured) {
        memset(out, 0, sizeof *out);
        out->flags = CTRL_OUT_FAULT;
        return HAAC_ESTATE;
    }
    n = c->cfg.n;
    m = c->cfg.m;
    for (i = 0; i < n; i++) {
        ci.q[i] = num_from_q16(in->q_q16[i]);
        ci.qdot[i] = num_from_q16(in->qdot_q16[i]);
    }
    traj_eval(&c->traj, k, &ci);
    err = ctrl_step(&c->cfg, &c->st, &ci, &co);
    if (c->exc.on && err == HAAC_OK && (co.flags & CTRL_OUT_FAULT) == 0u) {
        /* the excitation after the law, within the torque limit; none on a fault */
        int8_t sat_dir[N_MAX];
        excite_add(&c->exc, c->cfg.n, k, co.torque_nm);
        ctrl_saturate(&c->cfg, &co, sat_dir);
    }
    for (i = 0; i < N_MAX; i++) {
        /* co holds zeros for joints >= n (and everywhere on error) */
        out->torque_q16[i] = num_to_q16(co.torque_nm[i]);
        out->s[i] = num_to_float(co.s[i]);
        out->kappa2[i] = num_to_float(co.kappa2[i]);
        out->qd_rad[i] = i < n ? num_to_float(ci.qd[i]) : 0.0f;
    }
    for (i = 0; i < M_MAX; i++) {
        out->p_hat[i] = i < m ? num_to_float(co.p_hat[i]) : 0.0f;
    }
    out->flags = co.flags;
    return err;
}

const ctrl_backend_t ctrl_backend = {
    NUM_BACKEND_NAME,
    backend_configure,
    backend_reset,
    backend_set_traj,
    backend_step,
};
