/*
 * sil.c - the library face of the drive, on the HAL in memory (hal_mem.h).
 */
#include <stddef.h>
#include <string.h>
#include "sil.h"
#include "drive.h"
#include "hal_mem.h"
#include "model_eval.h"
#include "proto.h"
#include "nvm_file.h"

#define SIL_TXQ_LEN 512u

struct sil {
    drive_t drive;
    struct hal_can can;
    struct hal_tick tick;
    struct hal_accel accel;
    struct hal_power power;
    struct hal_nvm nvm;
    int nvm_open;
    char store[256];
    drive_config_t cfg;
    hal_can_frame_t txq[SIL_TXQ_LEN];
    trace_pm_t pm; /* last: sil_init keeps it (the post-mortem record across a reboot) */
};

size_t sil_size(void) { return sizeof(sil_t); }

int sil_init(sil_t *s, const char *numeric, int kind, int preset, int model, int sync,
             uint32_t period_us, uint32_t comm_timeout_periods)
{
    drive_config_t cfg;
    drive_hal_t hal;
    const ctrl_backend_t *be = ctrl_backend_find(numeric);
    haac_err_t err;

    if (s == NULL || be == NULL) {
        return HAAC_EINVAL;
    }
    memset(s, 0, offsetof(sil_t, pm));
    hal_mem_can_init(&s->can, s->txq, SIL_TXQ_LEN);
    drive_config_default(&cfg, be);
    err = ctrl_params_preset(&cfg.params, (ctrl_kind_t)kind, (model_id_t)model, (ctrl_preset_t)preset);
    if (err != HAAC_OK) {
        return err;
    }
    cfg.params.period_us = period_us;
    cfg.sync = sync ? DRIVE_SYNC_SENSOR : DRIVE_SYNC_TICK;
    cfg.comm_timeout_periods = comm_timeout_periods;
    hal.can = &s->can;
    hal.tick = &s->tick;
    hal.accel = &s->accel;
    hal.wdg = NULL;
    hal.power = &s->power;
    hal.pm = &s->pm;
    hal.nvm = NULL;
    hal.update = NULL; /* no firmware update in the SIL library */
    return drive_init(&s->drive, &cfg, &hal);
}

int sil_init_node(sil_t *s, const char *numeric, int protocol, int node_id, const char *store,
                  uint32_t period_us, uint32_t comm_timeout_periods)
{
    const ctrl_backend_t *be = ctrl_backend_find(numeric);

    if (s == NULL || be == NULL || protocol < 0 || protocol > 2 || node_id < 0 || (node_id > 127 && node_id != 255) ||
        (store != NULL && strlen(store) >= sizeof s->store)) {
        return HAAC_EINVAL;
    }
    memset(s, 0, sizeof *s);
    drive_config_default(&s->cfg, be);
    s->cfg.params.period_us = period_us;
    s->cfg.sync = DRIVE_SYNC_SENSOR;
    s->cfg.comm_timeout_periods = comm_timeout_periods;
    s->cfg.protocol = protocol == 0 ? DRIVE_PROTOCOL_DBC
                      : protocol == 1 ? DRIVE_PROTOCOL_CANOPEN
                                      : DRIVE_PROTOCOL_STORED;
    s->cfg.node_id = (uint8_t)node_id;
    s->cfg.hardware = "sil";
    if (store != NULL) {
        memcpy(s->store, store, strlen(store) + 1u);
    }
    return sil_power_cycle(s);
}

int sil_set_serial(sil_t *s, uint32_t serial)
{
    if (s == NULL) {
        return HAAC_EINVAL;
    }
    s->cfg.serial = serial;
    return sil_power_cycle(s);
}

int sil_power_cycle(sil_t *s)
{
    drive_hal_t hal;

    if (s == NULL) {
        return HAAC_EINVAL;
    }
    if (s->nvm_open) {
        linux_nvm_close(&s->nvm);
        s->nvm_open = 0;
    }
    memset(&s->drive, 0, sizeof s->drive);
    hal_mem_can_init(&s->can, s->txq, SIL_TXQ_LEN);
    memset(&s->tick, 0, sizeof s->tick);
    memset(&s->accel, 0, sizeof s->accel);
    memset(&s->power, 0, sizeof s->power);
    if (s->store[0] != '\0') {
        if (linux_nvm_open(&s->nvm, s->store) != HAAC_OK) {
            return HAAC_EIO;
        }
        s->nvm_open = 1;
    }
    hal.can = &s->can;
    hal.tick = &s->tick;
    hal.accel = &s->accel;
    hal.wdg = NULL;
    hal.power = &s->power;
    hal.pm = &s->pm;
    hal.nvm = s->nvm_open ? &s->nvm : NULL;
    hal.update = NULL;
    return drive_init(&s->drive, &s->cfg, &hal);
}

void sil_close(sil_t *s)
{
    if (s != NULL && s->nvm_open) {
        linux_nvm_close(&s->nvm);
        s->nvm_open = 0;
    }
}

int sil_rx(sil_t *s, uint32_t id, uint32_t dlc, const uint8_t *data)
{
    hal_can_frame_t f;

    if (s == NULL || (data == NULL && dlc != 0u) || dlc > 15u) {
        return HAAC_EINVAL;
    }
    memset(&f, 0, sizeof f);
    f.id = id;
    f.dlc = (uint8_t)dlc;
    memcpy(f.data, data, dlc > HAL_CAN_MAX_DLC ? HAL_CAN_MAX_DLC : dlc);
    if (id == HAAC_CAN_ACCEL_IN_FRAME_ID) {
        hal_accel_sample_t a;
        haac_err_t err = proto_accel_in_decode(&f, &a);
        if (err != HAAC_OK) {
            return err;
        }
        if (hal_mem_accel_push(&s->accel, &a)) {
            drive_on_accel_ready(&s->drive);
        }
        return HAAC_OK;
    }
    drive_on_frame(&s->drive, &f);
    return HAAC_OK;
}

void sil_tick(sil_t *s)
{
    hal_mem_tick(&s->tick);
    drive_on_tick(&s->drive);
}

int sil_tx_pop(sil_t *s, uint32_t *id, uint32_t *dlc, uint8_t *data)
{
    hal_can_frame_t f;

    if (!hal_mem_can_pop(&s->can, &f)) {
        return 0;
    }
    *id = f.id;
    *dlc = f.dlc;
    memcpy(data, f.data, HAL_CAN_MAX_DLC);
    return 1;
}

static uint32_t get_u32le(const uint8_t *p)
{
    return (uint32_t)p[0] | ((uint32_t)p[1] << 8) | ((uint32_t)p[2] << 16) | ((uint32_t)p[3] << 24);
}

static void put_u32le(uint8_t *p, uint32_t v)
{
    p[0] = (uint8_t)v;
    p[1] = (uint8_t)(v >> 8);
    p[2] = (uint8_t)(v >> 16);
    p[3] = (uint8_t)(v >> 24);
}

int sil_exchange(sil_t *s, int tick, const uint8_t *in, int n_in, uint8_t *out, int max_out)
{
    int i;
    int n = 0;
    uint32_t id;
    uint32_t dlc;

    if (tick) {
        sil_tick(s);
    }
    for (i = 0; i < n_in; i++) {
        const uint8_t *r = in + 16 * i;
        (void)sil_rx(s, get_u32le(r), get_u32le(r + 4), r + 8);
    }
    while (n < max_out && sil_tx_pop(s, &id, &dlc, out + 16 * n + 8)) {
        put_u32le(out + 16 * n, id);
        put_u32le(out + 16 * n + 4, dlc);
        n++;
    }
    return n;
}

int sil_state(const sil_t *s) { return (int)drive_state(&s->drive); }

int sil_stat_count(void) { return (int)DRIVE_STAT_COUNT; }

const char *sil_stat_name(int index)
{
    return index >= 0 && index < sil_stat_count() ? drive_stat_names[index] : NULL;
}

static uint32_t sil_drive_stat(const sil_t *s, uint32_t index)
{
    drive_status_t st;

    drive_status(&s->drive, &st);
    return drive_stat(&st.stats, index);
}

uint32_t sil_stat(const sil_t *s, int index)
{
    return index < 0 ? 0u : sil_drive_stat(s, (uint32_t)index);
}

uint32_t sil_accel_overruns(const sil_t *s) { return drive_accel_overruns(&s->drive); }

/* 1 for "q16", 0 for "f32", -1 otherwise. */
static int is_fixed(const char *numeric)
{
    if (numeric != NULL && strcmp(numeric, "q16") == 0) {
        return 1;
    }
    return numeric != NULL && strcmp(numeric, "f32") == 0 ? 0 : -1;
}

int sil_model_regressor(const char *numeric, int model, const float *q, const float *qdot, const float *v,
                        const float *a, float *phi)
{
    int fixed = is_fixed(numeric);
    if (fixed < 0 || model < 0) {
        return HAAC_EINVAL;
    }
    return fixed ? model_eval_regressor_q16((model_id_t)model, q, qdot, v, a, phi)
                 : model_eval_regressor_f32((model_id_t)model, q, qdot, v, a, phi);
}

int sil_model_dcg(const char *numeric, int model, const float *p, const float *q, const float *qdot, float *d,
                  float *c, float *g)
{
    int fixed = is_fixed(numeric);
    if (fixed < 0 || model < 0) {
        return HAAC_EINVAL;
    }
    return fixed ? model_eval_dcg_q16((model_id_t)model, p, q, qdot, d, c, g)
                 : model_eval_dcg_f32((model_id_t)model, p, q, qdot, d, c, g);
}
