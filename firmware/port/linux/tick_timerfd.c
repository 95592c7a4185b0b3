/* tick_timerfd.c - hal_tick.h on a periodic timerfd (CLOCK_MONOTONIC). */
#include <errno.h>
#include <stdint.h>
#include <string.h>
#include <sys/timerfd.h>
#include <time.h>
#include <unistd.h>
#include "linux_port.h"

haac_err_t linux_tick_open(hal_tick_t *t)
{
    t->period_us = 0;
    t->overruns = 0;
    t->longest = 0;
    t->fd = timerfd_create(CLOCK_MONOTONIC, TFD_NONBLOCK | TFD_CLOEXEC);
    return t->fd >= 0 ? HAAC_OK : HAAC_EIO;
}

void linux_tick_close(hal_tick_t *t)
{
    if (t->fd >= 0) {
        close(t->fd);
        t->fd = -1;
    }
}

haac_err_t hal_tick_start(hal_tick_t *t, uint32_t period_us)
{
    struct itimerspec its;

    if (period_us < 100u || period_us > 1000000u) {
        return HAAC_EINVAL;
    }
    memset(&its, 0, sizeof its);
    its.it_interval.tv_sec = (time_t)(period_us / 1000000u);
    its.it_interval.tv_nsec = (long)(period_us % 1000000u) * 1000L;
    its.it_value = its.it_interval;
    if (timerfd_settime(t->fd, 0, &its, NULL) < 0) {
        return HAAC_EIO;
    }
    t->period_us = period_us;
    t->overruns = 0;
    t->longest = 0;
    return HAAC_OK;
}

void hal_tick_stop(hal_tick_t *t)
{
    struct itimerspec its;

    memset(&its, 0, sizeof its);
    (void)timerfd_settime(t->fd, 0, &its, NULL);
    t->period_us = 0;
}

uint64_t hal_tick_now_us(hal_tick_t *t)
{
    struct timespec ts;

    (void)t;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (uint64_t)ts.tv_sec * 1000000u + (uint64_t)(ts.tv_nsec / 1000);
}

uint64_t linux_tick_expirations(hal_tick_t *t)
{
    uint64_t n = 0;
    ssize_t r = read(t->fd, &n, sizeof n);

    if (r != (ssize_t)sizeof n) {
        return 0u;
    }
    if (n > 1u) {
        t->overruns += (uint32_t)(n - 1u); /* periods that passed while the loop was busy */
    }
    if (n > t->longest) {
        t->longest = (uint32_t)(n > UINT32_MAX ? UINT32_MAX : n);
    }
    return n;
}

uint32_t hal_tick_overruns(hal_tick_t *t) { return t->overruns; }
