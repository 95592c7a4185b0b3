/*
 * nodes.c - the host and the load node (nodes.h).
 */
#include <math.h>
#include <string.h>
#include "nodes.h"
#include "arm2_plant.h"
#include "gen/haac_can.h"

/* ---------------------------------------------------------------- host */

static int host_candidate(can_node_t *n, can_frame_t *f)
{
    host_node_t *h = n->ctx;
    uint32_t i;
    int best = -1;

    for (i = 0; i < h->q_n; i++) {
        if (best < 0 || h->q[i].id < h->q[best].id ||
            (h->q[i].id == h->q[best].id && h->q_order[i] < h->q_order[best])) {
            best = (int)i;
        }
    }
    if (best < 0) {
        return 0;
    }
    *f = h->q[best];
    h->on_air = best;
    return 1;
}

static void host_result(can_node_t *n, int ok)
{
    host_node_t *h = n->ctx;

    if (ok && h->on_air >= 0) {
        h->q[h->on_air] = h->q[h->q_n - 1u];
        h->q_order[h->on_air] = h->q_order[h->q_n - 1u];
        h->q_n--;
    }
    h->on_air = -1;
}

static void host_rx(can_node_t *n, const can_frame_t *f)
{
    host_node_t *h = n->ctx;

    if (h->log_n < h->log_max) {
        h->log[h->log_n].t = bench_now();
        h->log[h->log_n].f = *f;
        h->log_n++;
    }
    if (f->id == HAAC_CAN_TORQUE_FRAME_ID && f->dlc == 8u) {
        struct haac_can_torque_t m;
        if (haac_can_torque_unpack(&m, f->data, 8u) == 0) {
            h->tau_nm[0] = (double)m.tau1 / 256.0;
            h->tau_nm[1] = (double)m.tau2 / 256.0;
            if (m.state == 2u) {
                h->torque_run++;
            }
        }
    }
}

static const can_node_ops_t host_ops = {host_candidate, NULL, host_result, host_rx, NULL, NULL};

void host_send(host_node_t *h, uint32_t id, uint8_t dlc, const uint8_t *data)
{
    if (h->q_n >= sizeof h->q / sizeof h->q[0]) {
        bench_violation("host: transmit queue full");
        return;
    }
    memset(&h->q[h->q_n], 0, sizeof h->q[0]);
    h->q[h->q_n].id = id;
    h->q[h->q_n].dlc = dlc;
    memcpy(h->q[h->q_n].data, data, dlc);
    h->q_order[h->q_n] = h->order++;
    h->q_n++;
    canbus_kick();
}

void host_command(host_node_t *h, uint8_t cmd, uint8_t arg, uint32_t value)
{
    struct haac_can_command_t m;
    uint8_t buf[HAAC_CAN_COMMAND_LENGTH];

    m.cmd = cmd;
    m.arg = arg;
    m.value = value;
    (void)haac_can_command_pack(buf, &m, sizeof buf);
    host_send(h, HAAC_CAN_COMMAND_FRAME_ID, sizeof buf, buf);
}

static int32_t round_raw(double x) { return (int32_t)(x >= 0 ? x + 0.5 : x - 0.5); }

static void send_sensors(host_node_t *h)
{
    uint8_t buf[8];
    unsigned j;

    for (j = 0; j < 2u; j++) {
        struct haac_can_sensor_j1_t m;
        m.q = round_raw(h->q_rad[j] * 65536.0);
        m.qdot = round_raw(h->qd_rad_s[j] * 16384.0);
        m.seq = (uint8_t)h->k;
        (void)haac_can_sensor_j1_pack(buf, &m, sizeof buf);
        host_send(h, j == 0u ? HAAC_CAN_SENSOR_J1_FRAME_ID : HAAC_CAN_SENSOR_J2_FRAME_ID, 8u, buf);
    }
    h->k++;
}

static void host_period(void *ctx)
{
    host_node_t *h = ctx;
    arm2_plant_t p;

    if (!h->streaming) {
        return;
    }
    if (h->k > 0u) {
        p.q[0] = h->q_rad[0];
        p.q[1] = h->q_rad[1];
        p.qd[0] = h->qd_rad_s[0];
        p.qd[1] = h->qd_rad_s[1];
        p.t = h->t_s;
        arm2_plant_step(&p, h->tau_nm, (double)h->period_ns * 1e-9, 2);
        h->q_rad[0] = p.q[0];
        h->q_rad[1] = p.q[1];
        h->qd_rad_s[0] = p.qd[0];
        h->qd_rad_s[1] = p.qd[1];
        h->t_s = p.t;
    }
    send_sensors(h);
    bench_schedule(&h->ev_period, h->ev_period.when + h->period_ns);
}

void host_stream(host_node_t *h, bench_ns_t t, bench_ns_t period_ns)
{
    h->period_ns = period_ns;
    h->streaming = 1;
    bench_schedule(&h->ev_period, t);
}

void host_stop(host_node_t *h)
{
    h->streaming = 0;
    bench_cancel(&h->ev_period);
}

void host_reset_plant(host_node_t *h)
{
    arm2_plant_t p;

    arm2_plant_init(&p);
    h->q_rad[0] = p.q[0];
    h->q_rad[1] = p.q[1];
    h->qd_rad_s[0] = 0.0;
    h->qd_rad_s[1] = 0.0;
    h->t_s = 0.0;
    h->tau_nm[0] = 0.0;
    h->tau_nm[1] = 0.0;
}

void host_init(host_node_t *h, rx_log_t *log, uint32_t log_max)
{
    arm2_plant_t p;

    memset(h, 0, sizeof *h);
    h->node.name = "host";
    h->node.ops = &host_ops;
    h->node.ctx = h;
    h->node.on_bus = 1;
    h->node.tolerance = can_tolerance(11u, 2u, 2u); /* a node timed like the drive */
    h->node.auto_recover = 1;
    h->on_air = -1;
    h->log = log;
    h->log_max = log_max;
    arm2_plant_init(&p);
    h->q_rad[0] = p.q[0];
    h->q_rad[1] = p.q[1];
    bench_event_init(&h->ev_period, host_period, h);
    canbus_attach(&h->node);
}

uint32_t host_count(const host_node_t *h, uint32_t id, bench_ns_t t_from, bench_ns_t t_to)
{
    uint32_t n = 0;
    uint32_t i;

    for (i = 0; i < h->log_n; i++) {
        if (h->log[i].f.id == id && h->log[i].t >= t_from && h->log[i].t < t_to) {
            n++;
        }
    }
    return n;
}

const rx_log_t *host_last(const host_node_t *h, uint32_t id)
{
    uint32_t i = h->log_n;

    while (i-- > 0u) {
        if (h->log[i].f.id == id) {
            return &h->log[i];
        }
    }
    return NULL;
}

/* ---------------------------------------------------------------- load */

static int load_candidate(can_node_t *n, can_frame_t *f)
{
    load_node_t *l = n->ctx;
    if (!l->pending) {
        return 0;
    }
    *f = l->f;
    return 1;
}

static void load_result(can_node_t *n, int ok)
{
    load_node_t *l = n->ctx;
    if (ok) {
        l->pending = 0;
        l->sent++;
    }
}

static void load_tick(void *ctx)
{
    load_node_t *l = ctx;
    uint32_t v = l->seq * 2654435761u;

    l->offered++;
    if (!l->pending) { /* one frame in its controller; a late one is skipped */
        l->f.id = l->ids[l->seq & 1u];
        l->f.dlc = 8u;
        memcpy(l->f.data, &v, 4);
        memcpy(l->f.data + 4, &l->seq, 4);
        l->pending = 1;
        canbus_kick();
    }
    l->seq++;
    bench_schedule(&l->ev, l->ev.when + l->period_ns);
}

static const can_node_ops_t load_ops = {load_candidate, NULL, load_result, NULL, NULL, NULL};

void load_init(load_node_t *l, double share, uint32_t id_a, uint32_t id_b)
{
    can_frame_t f;

    memset(l, 0, sizeof *l);
    memset(&f, 0x55, sizeof f);
    f.id = id_a;
    f.dlc = 8u;
    l->node.name = "load";
    l->node.ops = &load_ops;
    l->node.ctx = l;
    l->node.on_bus = 1;
    l->node.tolerance = can_tolerance(11u, 2u, 2u);
    l->node.auto_recover = 1;
    l->ids[0] = id_a;
    l->ids[1] = id_b;
    /* an average 8-byte frame: 111 bits + about 8 stuff bits */
    l->period_ns = (bench_ns_t)(119.0 * CAN_BIT_NS / share);
    bench_event_init(&l->ev, load_tick, l);
    canbus_attach(&l->node);
    if (share > 0.0) {
        bench_schedule(&l->ev, bench_now() + l->period_ns / 3u);
    }
}
