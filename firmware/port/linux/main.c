/*
 * main.c - the drive as a Linux process on SocketCAN.
 *
 * One thread, one poll loop: CAN frames (raw socket), the control tick
 * (timerfd) and SIGINT/SIGTERM (signalfd). AccelIn frames feed the virtual
 * accelerometer; every other frame goes to the application. On a signal the
 * drive disables its output (a zero-torque frame), prints its counters and
 * exits 0.
 */
#include <errno.h>
#include <fcntl.h>
#include <getopt.h>
#include <poll.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <sys/signalfd.h>
#include <unistd.h>
#include "drive.h"
#include "drive_canopen.h"
#include "proto.h"
#include "linux_port.h"
#include "nvm_file.h"
#include "slot_file.h"
#include "update.h"
#include "gen/haac_layout.h"

typedef struct {
    const char *ifname;
    const char *numeric;
    int kind;
    int preset;
    int model;
    int sync;
    uint32_t rate_hz;
    uint32_t comm_timeout;
    uint32_t comm_timeout_wall;
    uint32_t jump_mrad;
    uint32_t frozen_sets;
    uint32_t wdg_ms;
    uint32_t sdo_timeout_ms; /* 0: the CANopen stack's 1 s                 */
    int protocol;        /* DRIVE_PROTOCOL_*: STORED unless --protocol */
    uint32_t node_id;    /* 0: the stored one                          */
    uint32_t serial;
    const char *store;   /* parameter file, or NULL                    */
    const char *slots;   /* firmware slot files' folder, or NULL        */
    uint32_t board_id;   /* the board whose images it accepts          */
    int no_confirm;      /* the image never confirms itself (tests)    */
    const char *pm_file; /* the post-mortem record's file, or NULL     */
    int verbose;
} options_t;

#if HAAC_TRACE
/* The post-mortem record in a shared mapping of path: what the process wrote
 * survives its end, a kill included (the MCU's no-init RAM). */
static trace_pm_t *pm_map(const char *path)
{
    void *p;
    int fd = open(path, O_RDWR | O_CREAT, 0644);

    if (fd < 0 || ftruncate(fd, (off_t)sizeof(trace_pm_t)) != 0) {
        fprintf(stderr, "haac-drive: --post-mortem %s: %s\n", path, strerror(errno));
        if (fd >= 0) {
            close(fd);
        }
        return NULL;
    }
    p = mmap(NULL, sizeof(trace_pm_t), PROT_READ | PROT_WRITE, MAP_SHARED, fd, 0);
    close(fd);
    if (p == MAP_FAILED) {
        fprintf(stderr, "haac-drive: --post-mortem %s: mmap: %s\n", path, strerror(errno));
        return NULL;
    }
    return (trace_pm_t *)p;
}
#endif

static const char *const state_names[] = {"BOOT", "IDLE", "RUN", "FAULT"};
/* the registry's names (firmware/proto/haac_registry.toml), by identifier */
static const char *const kinds[CTRL_KIND_COUNT] = CTRL_KIND_NAMES;
static const char *const presets[CTRL_PRESET_COUNT] = CTRL_PRESET_NAMES;
static const char *const models[MODEL_COUNT] = MODEL_NAMES;

static void usage(FILE *f)
{
    fprintf(f,
            "usage: haac-drive --can IFACE [options]\n"
            "\n"
            "The HAAC joint drive on a SocketCAN interface: the protocol of\n"
            "firmware/proto/haac.dbc, or CANopen (CiA 301 + CiA 402, docs/canopen.md).\n"
            "It boots into IDLE and waits for commands on the bus; nothing moves before an\n"
            "explicit Enable command (CANopen: the controlword to OPERATION ENABLED).\n"
            "\n"
            "  --can IFACE          CAN interface (e.g. vcan0)                    [required]\n"
            "  --rate HZ            control rate, 800..10000                     [800]\n");
    fprintf(f, "  --controller NAME    %-44s [%s]\n", CTRL_KIND_NAMES_HELP, kinds[0]);
    fprintf(f, "  --preset NAME        %-44s [%s]\n", CTRL_PRESET_NAMES_HELP, presets[0]);
    fprintf(f, "  --numeric NAME       float | fixed                                [float]\n");
    fprintf(f, "  --model NAME         %-44s [%s]\n", MODEL_NAMES_HELP, models[0]);
    fprintf(f,
            "  --sync NAME          tick (realtime) | sensor (lockstep)          [tick]\n"
            "  --comm-timeout N     periods without sensor data before a fault   [10]\n"
            "  --comm-timeout-wall N  sensor sync: timer ticks allowed without data, if\n"
            "                       larger (a lockstep host slower than real time) [= N]\n"
            "  --sensor-jump-mrad M position off its velocity's prediction -> fault, 0 off [100]\n"
            "  --sensor-frozen N    identical moving sets in a row -> fault, 0 off [20]\n"
            "  --watchdog-ms MS     process watchdog                             [1000]\n"
            "  --sdo-timeout-ms MS  CANopen: the SDO server's limit between frames, for\n"
            "                       clients slower than a real bus's (1..60000)   [1000]\n"
            "  --protocol NAME      dbc | canopen                     [the stored one, else dbc]\n"
            "  --node-id N          node-ID: 1..127 (CANopen), 1..5 (DBC); lss: none, the CANopen\n"
            "                       node waits for LSS (CiA 305) to give it one [the stored one, else 1]\n"
            "  --store FILE         stored parameters (created if missing)       [none]\n"
            "  --post-mortem FILE   the post-mortem record, mapped (docs/trace.md) [none]\n"
            "  --serial N           serial number, object 0x1018 sub 4           [0]\n"
            "  --slots DIR          firmware slots in DIR/slot-a.bin, slot-b.bin (created\n"
            "                       erased): updates over the bus (docs/update.md); the\n"
            "                       drive verifies and reports the MCU image, it does not run it\n"
            "  --board-id N         the board whose images it accepts   [0x04050001, the F405]\n"
            "  --no-confirm         a new image never confirms itself (tests the revert)\n"
            "  -v, --verbose        log state changes;  -q, --quiet  no banner\n"
            "  -h, --help           this text\n");
}

static int lookup(const char *s, const char *const *names, int n)
{
    int i;
    for (i = 0; i < n; i++) {
        if (strcmp(s, names[i]) == 0) {
            return i;
        }
    }
    return -1;
}

static int parse_u32(const char *s, uint32_t lo, uint32_t hi, uint32_t *out)
{
    char *end = NULL;
    unsigned long v;

    errno = 0;
    v = strtoul(s, &end, 10);
    if (errno != 0 || end == s || *end != '\0' || v < lo || v > hi) {
        return -1;
    }
    *out = (uint32_t)v;
    return 0;
}

static int parse_args(int argc, char **argv, options_t *o)
{
    static const char *const syncs[] = {"tick", "sensor"};
    static const struct option longopts[] = {
        {"can", required_argument, 0, 'c'},        {"rate", required_argument, 0, 'r'},
        {"controller", required_argument, 0, 'k'}, {"preset", required_argument, 0, 'p'},
        {"numeric", required_argument, 0, 'n'},    {"model", required_argument, 0, 'm'},
        {"sync", required_argument, 0, 's'},       {"comm-timeout", required_argument, 0, 't'},
        {"watchdog-ms", required_argument, 0, 'w'}, {"verbose", no_argument, 0, 'v'},
        {"comm-timeout-wall", required_argument, 0, 'W'}, {"sensor-jump-mrad", required_argument, 0, 'J'},
        {"sensor-frozen", required_argument, 0, 'F'},
        {"protocol", required_argument, 0, 'P'},   {"node-id", required_argument, 0, 'N'},
        {"store", required_argument, 0, 'S'},      {"serial", required_argument, 0, 'X'},
        {"post-mortem", required_argument, 0, 'M'}, {"sdo-timeout-ms", required_argument, 0, 'T'},
        {"quiet", no_argument, 0, 'q'},            {"help", no_argument, 0, 'h'},
        {"slots", required_argument, 0, 'D'},      {"board-id", required_argument, 0, 'B'},
        {"no-confirm", no_argument, 0, 'C'},
        {0, 0, 0, 0},
    };
    int c;

    memset(o, 0, sizeof *o);
    o->numeric = "f32";
    o->rate_hz = 800u;
    o->comm_timeout = 10u;
    o->jump_mrad = 100u;
    o->frozen_sets = 20u;
    o->wdg_ms = 1000u;
    o->verbose = 1;
    o->protocol = DRIVE_PROTOCOL_STORED;
    o->board_id = 0x04050001u;
    while ((c = getopt_long(argc, argv, "vqh", longopts, NULL)) != -1) {
        switch (c) {
        case 'c': o->ifname = optarg; break;
        case 'r':
            if (parse_u32(optarg, 800u, 10000u, &o->rate_hz) != 0) {
                fprintf(stderr, "haac-drive: --rate: expected 800..10000, got '%s'\n", optarg);
                return -1;
            }
            break;
        case 'k':
            if ((o->kind = lookup(optarg, kinds, CTRL_KIND_COUNT)) < 0) {
                fprintf(stderr, "haac-drive: --controller: expected " CTRL_KIND_NAMES_TEXT ", got '%s'\n", optarg);
                return -1;
            }
            break;
        case 'p':
            if ((o->preset = lookup(optarg, presets, CTRL_PRESET_COUNT)) < 0) {
                fprintf(stderr, "haac-drive: --preset: expected " CTRL_PRESET_NAMES_TEXT ", got '%s'\n", optarg);
                return -1;
            }
            break;
        case 'n':
            if (strcmp(optarg, "float") == 0 || strcmp(optarg, "f32") == 0) {
                o->numeric = "f32";
            } else if (strcmp(optarg, "fixed") == 0 || strcmp(optarg, "q16") == 0) {
                o->numeric = "q16";
            } else {
                fprintf(stderr, "haac-drive: --numeric: expected float or fixed, got '%s'\n", optarg);
                return -1;
            }
            break;
        case 'm':
            if ((o->model = lookup(optarg, models, MODEL_COUNT)) < 0) {
                fprintf(stderr, "haac-drive: --model: expected " MODEL_NAMES_TEXT ", got '%s'\n", optarg);
                return -1;
            }
            break;
        case 's':
            if ((o->sync = lookup(optarg, syncs, 2)) < 0) {
                fprintf(stderr, "haac-drive: --sync: expected tick or sensor, got '%s'\n", optarg);
                return -1;
            }
            break;
        case 't':
            if (parse_u32(optarg, 1u, 1000000u, &o->comm_timeout) != 0) {
                fprintf(stderr, "haac-drive: --comm-timeout: expected 1..1000000 periods, got '%s'\n", optarg);
                return -1;
            }
            break;
        case 'W':
            if (parse_u32(optarg, 1u, 1000000u, &o->comm_timeout_wall) != 0) {
                fprintf(stderr, "haac-drive: --comm-timeout-wall: expected 1..1000000 periods, got '%s'\n", optarg);
                return -1;
            }
            break;
        case 'J':
            if (parse_u32(optarg, 0u, 30000000u, &o->jump_mrad) != 0) {
                fprintf(stderr, "haac-drive: --sensor-jump-mrad: expected 0..30000000, got '%s'\n", optarg);
                return -1;
            }
            break;
        case 'F':
            if (parse_u32(optarg, 0u, 1000000u, &o->frozen_sets) != 0) {
                fprintf(stderr, "haac-drive: --sensor-frozen: expected 0..1000000, got '%s'\n", optarg);
                return -1;
            }
            break;
        case 'T':
            if (parse_u32(optarg, 1u, 60000u, &o->sdo_timeout_ms) != 0) {
                fprintf(stderr, "haac-drive: --sdo-timeout-ms: expected 1..60000, got '%s'\n", optarg);
                return -1;
            }
            break;
        case 'w':
            if (parse_u32(optarg, 1u, 10000u, &o->wdg_ms) != 0) {
                fprintf(stderr, "haac-drive: --watchdog-ms: expected 1..10000, got '%s'\n", optarg);
                return -1;
            }
            break;
        case 'P':
            if (strcmp(optarg, "dbc") == 0) {
                o->protocol = DRIVE_PROTOCOL_DBC;
            } else if (strcmp(optarg, "canopen") == 0) {
                o->protocol = DRIVE_PROTOCOL_CANOPEN;
            } else {
                fprintf(stderr, "haac-drive: --protocol: expected dbc or canopen, got '%s'\n", optarg);
                return -1;
            }
            break;
        case 'N':
            if (strcmp(optarg, "lss") == 0) {
                o->node_id = CO_NODE_ID_UNCONFIGURED;
            } else if (parse_u32(optarg, 1u, 127u, &o->node_id) != 0) {
                fprintf(stderr, "haac-drive: --node-id: expected 1..127 or lss, got '%s'\n", optarg);
                return -1;
            }
            break;
        case 'S': o->store = optarg; break;
        case 'D': o->slots = optarg; break;
        case 'C': o->no_confirm = 1; break;
        case 'B': {
            char *end = NULL;
            unsigned long v;
            errno = 0;
            v = strtoul(optarg, &end, 0);
            if (errno != 0 || end == optarg || *end != '\0' || v > 0xFFFFFFFFul) {
                fprintf(stderr, "haac-drive: --board-id: expected a 32-bit number, got '%s'\n", optarg);
                return -1;
            }
            o->board_id = (uint32_t)v;
            break;
        }
        case 'M': o->pm_file = optarg; break;
        case 'X':
            if (parse_u32(optarg, 0u, 0xFFFFFFFFu, &o->serial) != 0) {
                fprintf(stderr, "haac-drive: --serial: expected 0..4294967295, got '%s'\n", optarg);
                return -1;
            }
            break;
        case 'v': o->verbose = 2; break;
        case 'q': o->verbose = 0; break;
        case 'h': usage(stdout); exit(0);
        default: usage(stderr); return -1;
        }
    }
    if (optind < argc) {
        fprintf(stderr, "haac-drive: unexpected argument '%s'\n", argv[optind]);
        return -1;
    }
    if (o->ifname == NULL) {
        fprintf(stderr, "haac-drive: --can IFACE is required (try --help)\n");
        return -1;
    }
    return 0;
}

/* The DBC protocol's frames of every other node are dropped by the kernel, so
 * that a shared bus cannot fill this drive's receive queue with them (an MCU's
 * acceptance filters; several drives on one vcan). */
static void drop_other_nodes(hal_can_t *can, uint32_t node)
{
    static const uint32_t ids[] = HAAC_CAN_MESSAGE_IDS;
    uint32_t drop[LINUX_CAN_DROP_MAX];
    uint32_t n = 0u;
    uint32_t k;
    uint32_t i;

    for (k = 1u; k <= HAAC_CAN_NODE_MAX; k++) {
        for (i = 0u; k != node && i < HAAC_CAN_MESSAGE_COUNT && n < LINUX_CAN_DROP_MAX; i++) {
            drop[n++] = ids[i] + HAAC_CAN_NODE_OFFSET(k);
        }
    }
    if (linux_can_drop_ids(can, drop, n) != HAAC_OK) {
        fprintf(stderr, "haac-drive: the kernel refused the CAN filters; other nodes' frames reach the drive\n");
    }
}

/* The identifiers a CANopen drive's kernel filters pass now. */
typedef struct {
    uint32_t id[LINUX_CAN_ACCEPT_MAX];
    uint32_t n;
    int loaded;
} accept_list_t;

/* A CANopen drive takes only what its node receives now (co_node_rx_ids:
 * NMT, SYNC, its SDO, its valid RPDOs, the consumed heartbeats, LSS) and the
 * plant's AccelIn, as the MCU's acceptance filters do (boards/common/main.c);
 * they follow the node's COB-IDs and node-ID as they change. */
static void follow_node(hal_can_t *can, const drive_t *d, accept_list_t *loaded)
{
    uint16_t rx[CO_RX_IDS_MAX];
    accept_list_t want;
    uint32_t i;

    want.loaded = 1;
    want.n = drive_canopen_rx_ids(d, rx, CO_RX_IDS_MAX);
    for (i = 0u; i < want.n; i++) {
        want.id[i] = rx[i];
    }
    want.id[want.n++] = drive_can_id(d, HAAC_CAN_ACCEL_IN_FRAME_ID);
    if (loaded->loaded && want.n == loaded->n && memcmp(want.id, loaded->id, want.n * sizeof want.id[0]) == 0) {
        return;
    }
    if (linux_can_accept_ids(can, want.id, want.n) != HAAC_OK) {
        if (loaded->loaded != -1) {
            fprintf(stderr, "haac-drive: the kernel refused the CAN filters; other nodes' frames reach the drive\n");
        }
        loaded->loaded = -1;
        return;
    }
    *loaded = want;
}

static void handle_frame(drive_t *d, struct hal_accel *accel, const hal_can_frame_t *f)
{
    if (f->id == drive_can_id(d, HAAC_CAN_ACCEL_IN_FRAME_ID)) {
        hal_accel_sample_t s;
        if (proto_accel_in_decode(f, &s) != HAAC_OK) {
            drive_count_rx_bad_range(d);
            return;
        }
        if (accel->running) {
            accel->pending = s;
            accel->have = 1;
            drive_on_accel_ready(d);
        }
        return;
    }
    drive_on_frame(d, f);
}

static char **saved_argv;

/* Activate: the process starts again (the MCU's reset into its bootloader). */
static void reexec(void *ctx)
{
    (void)ctx;
    fflush(NULL);
    execv("/proc/self/exe", saved_argv);
    fprintf(stderr, "haac-drive: restart after the update: %s\n", strerror(errno));
    exit(1);
}

static const char *const boot_reason_names[] = {"confirmed",
                                                "on trial",
                                                "reverted: the new image did not confirm",
                                                "reverted: watchdog reset on trial",
                                                "reverted: CPU fault on trial",
                                                "reverted: the new image does not verify",
                                                "refused: older than the confirmed image",
                                                "no image"};

int main(int argc, char **argv)
{
    options_t o;
    static struct hal_slots slots;
    static update_t update;
    static drive_t drive; /* large; static storage instead of the stack */
    drive_config_t cfg;
    drive_hal_t hal;
    struct hal_can can;
    struct hal_tick tick;
    struct hal_accel accel;
    struct hal_wdg wdg;
    struct hal_power power;
    struct hal_nvm nvm;
    sigset_t mask;
    struct pollfd pfd[3];
    int sfd;
    haac_err_t err;
    drive_state_t last_state;
    uint32_t ticks_run = 1000u;       /* periods run, for the drop report's rate */
    uint32_t overflows_said = 0u;     /* the drop count last reported */
    uint32_t overflows_said_tick = 0u;
    accept_list_t accepted = {{0u}, 0u, 0};
    drive_status_t status;
    drive_store_info_t store;
    uint32_t i;

    if (parse_args(argc, argv, &o) != 0) {
        return 2;
    }
    /* the configuration first: a law without the preset is refused before anything is opened */
    drive_config_default(&cfg, ctrl_backend_find(o.numeric));
    if (ctrl_params_preset(&cfg.params, (ctrl_kind_t)o.kind, (model_id_t)o.model, (ctrl_preset_t)o.preset) !=
        HAAC_OK) {
        fprintf(stderr, "haac-drive: law %s has no preset '%s': give its [[law]] row in firmware/proto/haac_registry.toml "
                        "presets.%s, then make gen\n", kinds[o.kind], presets[o.preset], presets[o.preset]);
        return 2;
    }
    if (linux_can_open(&can, o.ifname) != HAAC_OK) {
        return 1;
    }
    if (o.store != NULL && linux_nvm_open(&nvm, o.store) != HAAC_OK) {
        return 1;
    }
    saved_argv = argv;
    if (o.slots != NULL) {
        boot_result_t br;
        if (linux_slots_open(&slots, o.slots) != HAAC_OK) {
            return 1;
        }
        /* what the MCU's bootloader would start: the Linux drive verifies and reports it */
        if (boot_decide(&slots, o.board_id, linux_slot_vectors, image_public_key, 0u, &br) != HAAC_OK) {
            fprintf(stderr, "haac-drive: --slots %s: read error\n", o.slots);
            return 1;
        }
        update_init(&update, &slots, o.board_id, linux_slot_vectors, image_public_key, br.slot, br.reason);
        update.reset = reexec;
        update.no_confirm = o.no_confirm;
        if (o.verbose) {
            fprintf(stderr, "haac-drive: firmware: slot %s, version %u.%u.%u, %s\n",
                    update.running == 0u ? "A" : update.running == 1u ? "B" : "none",
                    (unsigned)(update.version >> 24), (unsigned)((update.version >> 16) & 0xFFu),
                    (unsigned)(update.version & 0xFFFFu), boot_reason_names[update.reason]);
        }
    }
    if (linux_tick_open(&tick) != HAAC_OK) {
        fprintf(stderr, "haac-drive: timerfd: %s\n", strerror(errno));
        return 1;
    }
    sigemptyset(&mask);
    sigaddset(&mask, SIGINT);
    sigaddset(&mask, SIGTERM);
    sigprocmask(SIG_BLOCK, &mask, NULL);
    sfd = signalfd(-1, &mask, SFD_CLOEXEC);
    memset(&accel, 0, sizeof accel);
    memset(&wdg, 0, sizeof wdg);
    memset(&power, 0, sizeof power);
    power.verbose = o.verbose > 1;

    if (o.model == MODEL_RIG1) {
        cfg.traj.amp_rad[0] = 0.0f; /* the rig runs constant-speed ramps (TrajSet) */
#if HAAC_MAX_JOINTS > 1
        cfg.traj.amp_rad[1] = 0.0f;
#endif
    }
    cfg.params.period_us = 1000000u / o.rate_hz;
    cfg.sync = o.sync ? DRIVE_SYNC_SENSOR : DRIVE_SYNC_TICK;
    cfg.comm_timeout_periods = o.comm_timeout;
    cfg.comm_timeout_wall_periods = o.comm_timeout_wall;
    cfg.sensor_jump_rad_q16 = (uint32_t)(((uint64_t)o.jump_mrad * 65536u + 500u) / 1000u);
    cfg.sensor_frozen_sets = o.frozen_sets;
    cfg.wdg_timeout_ms = o.wdg_ms;
    cfg.sdo_timeout_ms = o.sdo_timeout_ms;
    cfg.protocol = (drive_protocol_t)o.protocol;
    cfg.node_id = (uint8_t)o.node_id;
    cfg.hardware = "linux-socketcan";
    cfg.serial = o.serial;
    hal.nvm = o.store != NULL ? &nvm : NULL;
    hal.pm = NULL;
#if HAAC_TRACE
    if (o.pm_file != NULL && (hal.pm = pm_map(o.pm_file)) == NULL) {
        return 1;
    }
#endif
    hal.can = &can;
    hal.tick = &tick;
    hal.accel = &accel;
    hal.wdg = &wdg;
    hal.power = &power;
    hal.update = o.slots != NULL ? update_ops(&update) : NULL;
    err = drive_init(&drive, &cfg, &hal);
    if (o.slots != NULL && drive_protocol(&drive) == DRIVE_PROTOCOL_DBC) {
        update_send_info(&update, &drive); /* FirmwareInfo after BootInfo */
    }
    if (drive_protocol(&drive) == DRIVE_PROTOCOL_DBC) {
        drop_other_nodes(&can, drive_node_id(&drive));
    } else {
        follow_node(&can, &drive, &accepted);
    }
    if (o.verbose) {
        drive_store_info(&drive, &store);
        fprintf(stderr, "haac-drive: %s, %s %s, %s, %u Hz, sync %s, state %s%s%s\n", o.ifname,
                kinds[o.kind], presets[o.preset],
                o.numeric, (unsigned)o.rate_hz, o.sync ? "sensor" : "tick", state_names[drive_state(&drive)],
                err != HAAC_OK ? ": configuration rejected, " : "", err != HAAC_OK ? haac_err_name(err) : "");
        fprintf(stderr, "haac-drive: protocol %s, node-ID %u%s, bit rate %u kbit/s (stored; vcan has none), parameters: %s\n",
                drive_protocol(&drive) == DRIVE_PROTOCOL_CANOPEN ? "canopen" : "dbc", (unsigned)drive_node_id(&drive),
                drive_node_id(&drive) == CO_NODE_ID_UNCONFIGURED ? " (none: LSS only)" : "",
                (unsigned)drive_bit_rate_kbit(&drive),
                (const char *[]){"defaults (nothing stored)", "copy A", "copy B", "defaults (bad CRC)",
                                 "defaults (unknown format version)", "defaults (restored)",
                                 "defaults (a stored value was refused; communication set loaded)"}[store.source]);
    }
    if (o.verbose && drive_trace_pm_reason(&drive, &i) != 0u) {
        fprintf(stderr, "haac-drive: post-mortem record of fault %u, %u periods\n",
                (unsigned)drive_trace_pm_reason(&drive, NULL), (unsigned)i);
    }
    if (err == HAAC_EINVAL) {
        return 1;
    }
    last_state = drive_state(&drive);

    pfd[0].fd = can.fd;
    pfd[0].events = POLLIN;
    pfd[1].fd = tick.fd;
    pfd[1].events = POLLIN;
    pfd[2].fd = sfd;
    pfd[2].events = POLLIN;
    for (;;) {
        int n = poll(pfd, 3, 1000);
        if (n < 0) {
            if (errno == EINTR) {
                continue;
            }
            fprintf(stderr, "haac-drive: poll: %s\n", strerror(errno));
            break;
        }
        if (pfd[2].revents & POLLIN) {
            break;
        }
        if (pfd[0].revents & (POLLERR | POLLHUP)) {
            fprintf(stderr, "haac-drive: CAN interface %s went away\n", o.ifname);
            drive_fault(&drive, DRIVE_FAULT_CAN_TX, HAAC_EIO);
            break;
        }
        if (pfd[0].revents & POLLIN) {
            hal_can_frame_t f;
            while (hal_can_recv(&can, &f) == HAAC_OK) {
                handle_frame(&drive, &accel, &f);
            }
            if (o.verbose && can.rx_overflows != overflows_said && ticks_run - overflows_said_tick >= 1000u) {
                fprintf(stderr, "haac-drive: %u frames dropped from the full receive queue so far\n", (unsigned)can.rx_overflows);
                overflows_said = can.rx_overflows;
                overflows_said_tick = ticks_run;
            }
        }
        if (pfd[1].revents & POLLIN) {
            uint64_t k = linux_tick_expirations(&tick);
            /* a late loop runs the missed ticks now: the watchdog counts time */
            while (k-- > 0u) {
                drive_on_tick(&drive);
                ticks_run++;
            }
        }
        if (o.slots != NULL) {
            update_poll(&update, &drive);
        }
        if (drive_protocol(&drive) == DRIVE_PROTOCOL_CANOPEN) {
            follow_node(&can, &drive, &accepted);
        }
        if (o.verbose > 1 && drive_state(&drive) != last_state) {
            drive_status(&drive, &status);
            fprintf(stderr, "haac-drive: state %s -> %s (fault %d)\n", state_names[last_state],
                    state_names[status.state], (int)status.fault);
        }
        last_state = drive_state(&drive);
    }
    if (drive_state(&drive) == DRIVE_RUN && drive_protocol(&drive) == DRIVE_PROTOCOL_CANOPEN) {
        drive_shutdown(&drive);
    } else if (drive_state(&drive) == DRIVE_RUN) {
        hal_can_frame_t f;
        memset(&f, 0, sizeof f);
        f.id = drive_can_id(&drive, HAAC_CAN_COMMAND_FRAME_ID);
        f.dlc = HAAC_CAN_COMMAND_LENGTH;
        f.data[0] = PROTO_CMD_DISABLE;
        drive_on_frame(&drive, &f); /* zero torque on the bus before leaving */
    }
    if (o.verbose) {
        drive_status(&drive, &status);
        fprintf(stderr, "haac-drive: exit, state %s, fault %d, missed ticks %u, longest stall %u ticks, "
                "frames dropped from the full receive queue %u\n",
                state_names[status.state], (int)status.fault, (unsigned)hal_tick_overruns(&tick), (unsigned)tick.longest,
                (unsigned)can.rx_overflows);
        for (i = 0; i < DRIVE_STAT_COUNT; i++) {
            fprintf(stderr, "  %-14s %u\n", drive_stat_names[i], (unsigned)drive_stat(&status.stats, i));
        }
    }
    linux_tick_close(&tick);
    linux_can_close(&can);
    if (o.store != NULL) {
        linux_nvm_close(&nvm);
    }
    if (o.slots != NULL) {
        linux_slots_close(&slots);
    }
    return 0;
}
