/* hil/vm/can_rtt.c - raw AF_CAN send+receive time, from C (no Python cost).
 *
 * Two CAN_RAW sockets on one interface: one writes a frame, the other reads
 * it; each pair is timed with CLOCK_MONOTONIC. Prints the median, 90th
 * percentile and maximum in microseconds as one JSON object, and fails if a
 * frame comes back wrong or not at all (2 s receive timeout).
 *
 * usage: can_rtt IFACE [FRAMES]     (built and run by hil/vm/selftest.sh)
 */
#include <errno.h>
#include <linux/can.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <time.h>
#include <unistd.h>

static int open_bound(const char *iface)
{
    int s = socket(PF_CAN, SOCK_RAW, CAN_RAW);
    if (s < 0) {
        perror("socket(PF_CAN)");
        return -1;
    }
    struct sockaddr_can addr = { .can_family = AF_CAN, .can_ifindex = (int)if_nametoindex(iface) };
    if (addr.can_ifindex == 0) {
        fprintf(stderr, "can_rtt: no interface %s\n", iface);
        close(s);
        return -1;
    }
    if (bind(s, (struct sockaddr *)&addr, sizeof addr) < 0) {
        perror("bind");
        close(s);
        return -1;
    }
    return s;
}

static double now_us(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec * 1e6 + (double)ts.tv_nsec / 1e3;
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

int main(int argc, char **argv)
{
    if (argc < 2) {
        fprintf(stderr, "usage: can_rtt IFACE [FRAMES]\n");
        return 2;
    }
    const char *iface = argv[1];
    long n = argc > 2 ? strtol(argv[2], NULL, 10) : 1000;
    if (n < 1 || n > 10000000) {
        fprintf(stderr, "can_rtt: FRAMES must be 1..10000000\n");
        return 2;
    }
    int tx = open_bound(iface), rx = open_bound(iface);
    if (tx < 0 || rx < 0)
        return 1;
    struct timeval tmo = { .tv_sec = 2 };
    setsockopt(rx, SOL_SOCKET, SO_RCVTIMEO, &tmo, sizeof tmo);

    double *us = malloc((size_t)n * sizeof *us);
    if (us == NULL)
        return 1;
    long bad = 0;
    for (long i = 0; i < n; i++) {
        struct can_frame out = { .can_id = 0x300u + (canid_t)(i & 0xff), .can_dlc = 8 };
        memcpy(out.data, &i, sizeof i < 8 ? sizeof i : 8);
        struct can_frame in;
        double t0 = now_us();
        if (write(tx, &out, sizeof out) != (ssize_t)sizeof out) {
            perror("write");
            return 1;
        }
        ssize_t got = read(rx, &in, sizeof in);
        us[i] = now_us() - t0;
        if (got != (ssize_t)sizeof in) {
            fprintf(stderr, "can_rtt: frame %ld: %s\n", i, got < 0 ? strerror(errno) : "short read");
            return 1;
        }
        if (in.can_id != out.can_id || in.can_dlc != 8 || memcmp(in.data, out.data, 8) != 0)
            bad++;
    }
    qsort(us, (size_t)n, sizeof *us, cmp_double);
    printf("{\"ok\": %s, \"bad_frames\": %ld, \"n\": %ld, \"median_us\": %.1f, \"p90_us\": %.1f, \"max_us\": %.1f}\n",
           bad ? "false" : "true", bad, n, us[n / 2], us[(long)(0.9 * (double)(n - 1))], us[n - 1]);
    free(us);
    close(tx);
    close(rx);
    return bad ? 1 : 0;
}
