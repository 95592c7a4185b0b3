/*
 * ctrl_params.c - presets and the by-identifier parameter table.
 * Backend-neutral: compiled once, float arithmetic at configuration time only.
 */
#include <stddef.h>
#include <string.h>
#include "ctrl_params.h"

typedef enum { DIM_SCALAR, DIM_JOINTS, DIM_PARAMS } param_dim_t;

typedef struct {
    uint8_t id;
    uint8_t dim;      /* param_dim_t */
    uint8_t is_u32;   /* stored as uint32_t, set from an integral float */
    uint16_t offset;  /* offsetof(ctrl_params_t, field) */
    float lo;
    float hi;
    float dflt;       /* where every preset starts */
} param_desc_t;

/* Rows generated from firmware/proto/haac_params.toml (`make gen`). */
static const param_desc_t param_table[] = {
#include "gen/ctrl_params_table.inc"
};

#define PARAM_TABLE_LEN (sizeof(param_table) / sizeof(param_table[0]))
HAAC_STATIC_ASSERT(PARAM_TABLE_LEN == PARAM_ID_MAX, param_table_complete);

/* A value a preset sets: every element of parameter id (or, with
 * PRESET_NOMINAL, value x the model's p_nominal[element]), for the law, model
 * and preset given (PRESET_ANY: every one). */
typedef struct {
    uint8_t law;    /* ctrl_kind_t or PRESET_ANY */
    uint8_t model;  /* model_id_t or PRESET_ANY */
    uint8_t preset; /* ctrl_preset_t or PRESET_ANY */
    uint8_t id;     /* ctrl_param_id_t, | PRESET_NOMINAL */
    float value;
} preset_value_t;

#define PRESET_ANY 0xFFu
#define PRESET_NOMINAL 0x80u
HAAC_STATIC_ASSERT(PARAM_ID_MAX < PRESET_NOMINAL, preset_id_fits);

/* law_presets and preset_values, from firmware/proto/haac_registry.toml (`make gen`) */
#include "gen/registry_presets.inc"
#define PRESET_VALUES_LEN (sizeof(preset_values) / sizeof(preset_values[0]))

static const param_desc_t *param_find(uint32_t id)
{
    size_t i;
    for (i = 0; i < PARAM_TABLE_LEN; i++) {
        if (param_table[i].id == id) {
            return &param_table[i];
        }
    }
    return NULL;
}

static uint32_t param_count(const param_desc_t *d)
{
    switch ((param_dim_t)d->dim) {
    case DIM_JOINTS: return HAAC_MAX_JOINTS;
    case DIM_PARAMS: return HAAC_MAX_PARAMS;
    case DIM_SCALAR: break;
    }
    return 1;
}

static void *param_ptr(const ctrl_params_t *p, const param_desc_t *d, uint32_t index)
{
    const unsigned char *base = (const unsigned char *)p + d->offset;
    return (void *)(uintptr_t)(base + (size_t)index * 4u);
}

static void param_write(ctrl_params_t *p, const param_desc_t *d, uint32_t index, float value)
{
    if (d->is_u32) {
        uint32_t u = (uint32_t)value;
        memcpy(param_ptr(p, d, index), &u, sizeof u);
    } else {
        memcpy(param_ptr(p, d, index), &value, sizeof value);
    }
}

static haac_err_t param_check_value(const param_desc_t *d, float value)
{
    if (!(value == value) || value > 3.0e38f || value < -3.0e38f) {
        return HAAC_ENONFINITE;
    }
    if (value < d->lo || value > d->hi) {
        return HAAC_ERANGE;
    }
    if (d->is_u32 && (float)(uint32_t)value != value) {
        return HAAC_ERANGE;
    }
    return HAAC_OK;
}

haac_err_t ctrl_params_set(ctrl_params_t *p, uint32_t id, uint32_t index, float value)
{
    const param_desc_t *d = param_find(id);
    haac_err_t err;

    if (p == NULL || d == NULL || index >= param_count(d)) {
        return HAAC_EINVAL;
    }
    err = param_check_value(d, value);
    if (err != HAAC_OK) {
        return err;
    }
    param_write(p, d, index, value);
    return HAAC_OK;
}

haac_err_t ctrl_params_get(const ctrl_params_t *p, uint32_t id, uint32_t index, float *value)
{
    const param_desc_t *d = param_find(id);

    if (p == NULL || value == NULL || d == NULL || index >= param_count(d)) {
        return HAAC_EINVAL;
    }
    if (d->is_u32) {
        uint32_t u;
        memcpy(&u, param_ptr(p, d, index), sizeof u);
        *value = (float)u;
    } else {
        memcpy(value, param_ptr(p, d, index), sizeof *value);
    }
    return HAAC_OK;
}

haac_err_t ctrl_params_check(const ctrl_params_t *p)
{
    size_t i;
    uint32_t k;
    const model_info_t *info;

    if (p == NULL || (unsigned)p->kind >= (unsigned)CTRL_KIND_COUNT) {
        return HAAC_EINVAL;
    }
    info = model_info(p->model);
    if (info == NULL || info->n > HAAC_MAX_JOINTS || info->m > HAAC_MAX_PARAMS) {
        return HAAC_EINVAL;
    }
    for (i = 0; i < PARAM_TABLE_LEN; i++) {
        const param_desc_t *d = &param_table[i];
        for (k = 0; k < param_count(d); k++) {
            float v;
            haac_err_t err;
            (void)ctrl_params_get(p, d->id, k, &v);
            err = param_check_value(d, v);
            if (err != HAAC_OK) {
                return err;
            }
        }
    }
    for (k = 0; k < info->m; k++) {
        if (p->p_min[k] > p->p_max[k]) {
            return HAAC_ERANGE;
        }
    }
    /* the q-ddot filter must sit below the Nyquist frequency */
    if (p->qddot_filter_hz * 2.0f * (float)p->period_us * 1.0e-6f >= 1.0f) {
        return HAAC_ERANGE;
    }
    return HAAC_OK;
}

haac_err_t ctrl_params_preset(ctrl_params_t *p, ctrl_kind_t kind, model_id_t model,
                              ctrl_preset_t preset)
{
    const model_info_t *info = model_info(model);
    uint32_t i;

    if (p == NULL) {
        return HAAC_EINVAL;
    }
    memset(p, 0, sizeof *p);
    if (info == NULL || (unsigned)kind >= (unsigned)CTRL_KIND_COUNT ||
        (unsigned)preset >= (unsigned)CTRL_PRESET_COUNT || (law_presets[kind] & (1u << preset)) == 0u) {
        return HAAC_EINVAL; /* a law without this preset in the registry is refused */
    }
    p->kind = kind;
    p->model = model;
    /* the table's defaults (period 1250 us = 800 Hz, gains, limits), then
     * what depends on the controller and the model */
    for (i = 0; i < PARAM_TABLE_LEN; i++) {
        uint32_t k;
        for (k = 0; k < param_count(&param_table[i]); k++) {
            param_write(p, &param_table[i], k, param_table[i].dflt);
        }
    }

    for (i = 0; i < HAAC_MAX_JOINTS; i++) {
        p->torque_max_nm[i] = info->torque_rated_nm[i] > 0.0f ? info->torque_rated_nm[i] : 100.0f;
        p->z_max_nm[i] = 0.5f * p->torque_max_nm[i];
        p->st_inertia_kgm2[i] = info->inertia_min_kgm2[i] > 0.0f ? info->inertia_min_kgm2[i] : 1.0f;
    }
    /* section III: Lambda = diag(5,5) (the table), Gamma = diag(5,5,5) read
     * literally as P-hat' = -Gamma^-1 Phi^T s, gain 1/5 (docs/interpretation.md C1) */
    for (i = 0; i < HAAC_MAX_PARAMS; i++) {
        float pn = info->p_nominal[i];
        p->p_min[i] = pn >= 0.0f ? 0.5f * pn : 2.0f * pn;
        p->p_max[i] = pn >= 0.0f ? 2.0f * pn : 0.5f * pn;
        /* p-bar_j read as the bound of the parameter error |p_j - p-hat_j| */
        p->smac_pbar[i] = 0.05f * (pn >= 0.0f ? pn : -pn);
    }
    /* the registry's values: the model's overrides, then the law's preset */
    for (i = 0; i < PRESET_VALUES_LEN; i++) {
        const preset_value_t *v = &preset_values[i];
        const param_desc_t *d = param_find(v->id & ~PRESET_NOMINAL);
        uint32_t k;
        if (d == NULL || (v->law != PRESET_ANY && v->law != (unsigned)kind) ||
            (v->model != PRESET_ANY && v->model != (unsigned)model) ||
            (v->preset != PRESET_ANY && v->preset != (unsigned)preset)) {
            continue;
        }
        for (k = 0; k < param_count(d); k++) {
            int nominal = (v->id & PRESET_NOMINAL) != 0u && d->dim == (uint8_t)DIM_PARAMS;
            param_write(p, d, k, nominal ? v->value * info->p_nominal[k] : v->value);
        }
    }
    return HAAC_OK;
}
