/*
 * hal_mem.c - the HAL in memory (hal_mem.h).
 */
#include <stddef.h>
#include <string.h>
#include "hal_mem.h"

void hal_mem_can_init(hal_can_t *can, hal_can_frame_t *q, uint32_t len)
{
    can->q = q;
    can->len = len;
    can->head = 0u;
    can->tail = 0u;
}

haac_err_t hal_can_send(hal_can_t *can, const hal_can_frame_t *f)
{
    if (can == NULL || f == NULL || f->id > HAL_CAN_STD_ID_MAX || f->dlc > HAL_CAN_MAX_DLC) {
        return HAAC_EINVAL;
    }
    if (can->head - can->tail >= can->len) {
        return HAAC_EOVERFLOW;
    }
    can->q[can->head % can->len] = *f;
    can->head++;
    return HAAC_OK;
}

int hal_mem_can_pop(hal_can_t *can, hal_can_frame_t *f)
{
    if (can->tail == can->head) {
        return 0;
    }
    *f = can->q[can->tail % can->len];
    can->tail++;
    return 1;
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
    return HAAC_EAGAIN; /* the program hands frames to drive_on_frame() */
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

void hal_mem_tick(hal_tick_t *t) { t->now_us += t->period_us; }

/* The program's plant applies the torque; the power stage is a flag. */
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

int hal_mem_accel_push(hal_accel_t *a, const hal_accel_sample_t *s)
{
    if (!a->running) {
        return 0;
    }
    a->pending = *s;
    a->have = 1;
    return 1;
}

haac_err_t hal_accel_read(hal_accel_t *a, hal_accel_sample_t *s)
{
    if (!a->have) {
        return HAAC_EAGAIN;
    }
    *s = a->pending;
    a->have = 0;
    return HAAC_OK;
}

/* No hardware watchdog in memory: the drive is given none (NULL), the
 * contract is still linked. */
haac_err_t hal_wdg_start(hal_wdg_t *w, uint32_t timeout_ms)
{
    (void)w;
    return timeout_ms >= 1u && timeout_ms <= 10000u ? HAAC_OK : HAAC_EINVAL;
}

void hal_wdg_kick(hal_wdg_t *w) { (void)w; }
