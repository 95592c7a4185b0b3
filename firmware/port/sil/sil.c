/*
 * sil.c - in-memory HAL instances and the library face of the drive.
 */
#include <stddef.h>
#include <string.h>
#include "sil.h"
#include "drive.h"
#include "proto.h"

#define SIL_TXQ_LEN 512u

struct hal_can {
    hal_can_frame_t q[SIL_TXQ_LEN];
    uint32_t head;
    uint32_t tail;
};

struct hal_tick {
    uint64_t now_us;
    uint32_t period_us;
};

struct hal_accel {
    hal_accel_sample_t pending;
    uint8_t have;
    uint8_t running;
};

struct hal_power {
    int on;
};

struct sil {
    drive_t drive;
    struct hal_can can;
    struct hal_tick tick;
    struct hal_accel accel;
    struct hal_power power;
};

haac_err_t hal_can_send(hal_can_t *can, const hal_can_frame_t *f)
{
    if (can == NULL || f == NULL || f->id > HAL_CAN_STD_ID_MAX || f->dlc > HAL_CAN_MAX_DLC) {
        return HAAC_EINVAL;
    }
    if (can->head - can->tail >= SIL_TXQ_LEN) {
        return HAAC_EOVERFLOW;
    }
    can->q[can->head % SIL_TXQ_LEN] = *f;
    can->head++;
    return HAAC_OK;
}

/* An in-memory bus has no errors, and a queued frame always goes out:
 * error active, counters 0. */
void hal_can_health(hal_can_t *can, hal_can_health_t *out)
{
    (void)can;
    memset(out, 0, sizeof *out);
    out->state = HAL_CAN_ERROR_ACTIVE;
}

haac_err_t hal_can_recv(hal_can_t *can, hal_can_frame_t *f)
{
    (void)can;
    (void)f;
    return HAAC_EAGAIN; /* frames are pushed with sil_rx() */
}

haac_err_t hal_tick_start(hal_tick_t *t, uint32_t period_us)
{
    if (period_us < 100u || period_us > 1000000u) {
        return HAAC_EINVAL;
    }
    t->period_us = period_us;
    return HAAC_OK;
}

void hal_tick_stop(hal_tick_t *t) { t->period_us = 0; }

uint64_t hal_tick_now_us(hal_tick_t *t) { return t->now_us; }

/* Simulated time never runs late. */
uint32_t hal_tick_overruns(hal_tick_t *t)
{
    (void)t;
    return 0u;
}

/* The simulator's plant applies the torque; the power stage is a flag. */
haac_err_t hal_power_set(hal_power_t *p, int on)
{
    p->on = on != 0;
    return HAAC_OK;
}

haac_err_t hal_accel_start(hal_accel_t *a, uint32_t odr_hz)
{
    if (odr_hz != 800u) {
        return HAAC_EUNSUPPORTED; /* the plant samples at 800 Hz */
    }
    a->running = 1;
    return HAAC_OK;
}

void hal_accel_stop(hal_accel_t *a) { a->running = 0; }

haac_err_t hal_accel_read(hal_accel_t *a, hal_accel_sample_t *s)
{
    if (!a->have) {
        return HAAC_EAGAIN;
    }
    *s = a->pending;
    a->have = 0;
    return HAAC_OK;
}

/* No hardware watchdog in the simulator: the drive is given none (NULL), the
 * contract is still linked. */
haac_err_t hal_wdg_start(hal_wdg_t *w, uint32_t timeout_ms)
{
    (void)w;
    return timeout_ms >= 1u && timeout_ms <= 10000u ? HAAC_OK : HAAC_EINVAL;
}

void hal_wdg_kick(hal_wdg_t *w) { (void)w; }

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
    memset(s, 0, sizeof *s);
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
    hal.nvm = NULL;
    return drive_init(&s->drive, &cfg, &hal);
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
        if (s->accel.running) {
            s->accel.pending = a;
            s->accel.have = 1;
            drive_on_accel_ready(&s->drive);
        }
        return HAAC_OK;
    }
    drive_on_frame(&s->drive, &f);
    return HAAC_OK;
}

void sil_tick(sil_t *s)
{
    s->tick.now_us += s->tick.period_us;
    drive_on_tick(&s->drive);
}

int sil_tx_pop(sil_t *s, uint32_t *id, uint32_t *dlc, uint8_t *data)
{
    const hal_can_frame_t *f;

    if (s->can.tail == s->can.head) {
        return 0;
    }
    f = &s->can.q[s->can.tail % SIL_TXQ_LEN];
    *id = f->id;
    *dlc = f->dlc;
    memcpy(data, f->data, HAL_CAN_MAX_DLC);
    s->can.tail++;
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

int sil_state(const sil_t *s) { return (int)s->drive.state; }

int sil_stat_count(void) { return (int)DRIVE_STAT_COUNT; }

const char *sil_stat_name(int index)
{
    return index >= 0 && index < sil_stat_count() ? drive_stat_names[index] : NULL;
}

uint32_t sil_stat(const sil_t *s, int index)
{
    return index < 0 ? 0u : drive_stat(&s->drive.stats, (uint32_t)index);
}

uint32_t sil_accel_overruns(const sil_t *s) { return s->drive.sampler.overruns; }
