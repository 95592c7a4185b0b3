/* wdg_alarm.c - hal_wdg.h for a process: a one-shot ITIMER_REAL re-armed by
 * every kick; if it fires, the process ends at once with status 3 (its CAN
 * socket closes, no further torque is sent). */
#include <signal.h>
#include <string.h>
#include <sys/time.h>
#include <unistd.h>
#include "linux_port.h"

static void wdg_expired(int sig)
{
    static const char msg[] = "haac-drive: watchdog expired\n";
    (void)sig;
    (void)!write(2, msg, sizeof msg - 1u);
    _exit(3);
}

static void arm(uint32_t timeout_ms)
{
    struct itimerval it;

    memset(&it, 0, sizeof it);
    it.it_value.tv_sec = (time_t)(timeout_ms / 1000u);
    it.it_value.tv_usec = (suseconds_t)(timeout_ms % 1000u) * 1000;
    (void)setitimer(ITIMER_REAL, &it, NULL);
}

haac_err_t hal_wdg_start(hal_wdg_t *w, uint32_t timeout_ms)
{
    struct sigaction sa;

    if (timeout_ms < 1u || timeout_ms > 10000u) {
        return HAAC_EINVAL;
    }
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = wdg_expired;
    sigemptyset(&sa.sa_mask);
    if (sigaction(SIGALRM, &sa, NULL) < 0) {
        return HAAC_EIO;
    }
    w->timeout_ms = timeout_ms;
    w->started = 1;
    arm(timeout_ms);
    return HAAC_OK;
}

void hal_wdg_kick(hal_wdg_t *w)
{
    if (w->started) {
        arm(w->timeout_ms);
    }
}
