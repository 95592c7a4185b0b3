/*
 * co_node.h - a CANopen CiA 301 slave node, written for this drive:
 * NMT slave with boot-up, heartbeat producer and consumer, SDO server
 * (expedited, segmented and block, with DOMAIN objects streamed through
 * the application), LSS slave (CiA 305), 4 RPDOs and 4 TPDOs with mapping configurable
 * over SDO, SYNC consumer (with the optional counter), EMCY producer with
 * the error register and the pre-defined error field. The object dictionary
 * is the generated one (firmware/proto/gen/haac_od.h). docs/canopen.md
 * describes the choices; CANopenNode was the design reference.
 *
 * Platform-free. The node owns its dictionary's RAM and talks to the world
 * through co_app_t: frames out (send), the application's objects (read,
 * write), SYNC (the control step runs there) and events. The caller drives
 * it with co_node_on_frame (every received frame) and co_node_tick
 * (elapsed time); the two run in one context.
 *
 * Life cycle:
 *   co_node_init(n, id, app)   dictionary to its defaults (COB-IDs of id)
 *   ... the caller may load stored values (co_node_restore) ...
 *   co_node_start(n)           boot-up message, NMT pre-operational
 * NMT reset communication asks the application to reload 0x1000-0x1FFF
 * (CO_EV_RESET_COMM) and restarts; reset node is the application's
 * (CO_EV_RESET_NODE).
 */
#ifndef HAAC_CO_NODE_H
#define HAAC_CO_NODE_H

#include <stdint.h>
#include "haac_err.h"
#include "hal_can.h"
#include "co_od.h"
#include "gen/haac_od.h"

#define CO_RPDO_COUNT HAAC_OD_RPDO_COUNT /* the dictionary's 0x1400.. and 0x1800.. objects */
#define CO_TPDO_COUNT HAAC_OD_TPDO_COUNT
#define CO_HB_CONSUMERS 2u
#define CO_PDO_MAX_MAPPED 8u
#define CO_SDO_TIMEOUT_US 1000000u /* co_node_t.sdo_timeout_us after co_node_init */
#define CO_SDO_BLOCK_SIZE 127u    /* segments per block the server asks for (download) */
#define CO_SDO_BLOCK_BURST 4u     /* block upload: segments sent per tick (the bus stays shared) */
#define CO_DOMAINS_MAX 4u         /* DOMAIN objects with a provider (co_node_domain) */
#define CO_NODE_ID_UNCONFIGURED 0xFFu /* no node-ID: an LSS-only node until LSS gives it one */

/* NMT states as the heartbeat carries them. */
typedef enum {
    CO_NMT_INITIALISING = 0x00,
    CO_NMT_STOPPED = 0x04,
    CO_NMT_OPERATIONAL = 0x05,
    CO_NMT_PRE_OPERATIONAL = 0x7F
} co_nmt_state_t;

/* NMT command specifiers (frame 0x000, byte 0). */
#define CO_NMT_CS_START 0x01u
#define CO_NMT_CS_STOP 0x02u
#define CO_NMT_CS_PRE_OP 0x80u
#define CO_NMT_CS_RESET_NODE 0x81u
#define CO_NMT_CS_RESET_COMM 0x82u

/* Error register bits (0x1001). */
#define CO_ERR_REG_GENERIC 0x01u
#define CO_ERR_REG_COMM 0x10u
#define CO_ERR_REG_PROFILE 0x20u
#define CO_ERR_REG_MANUFACTURER 0x80u

/* EMCY error codes the stack itself raises (CiA 301 table 21). */
#define CO_EMCY_NONE 0x0000u           /* error reset / no error         */
#define CO_EMCY_HEARTBEAT 0x8130u      /* life guard or heartbeat error  */
#define CO_EMCY_PDO_LENGTH 0x8210u     /* PDO not processed: too short    */
#define CO_EMCY_PDO_LONG 0x8220u       /* PDO length exceeded            */
#define CO_EMCY_SYNC_LENGTH 0x8240u    /* unexpected SYNC data length    */

/* Events to the application. */
typedef enum {
    CO_EV_NMT = 1,        /* arg: the new co_nmt_state_t; on leaving operational
                             the callback runs before the change, so that
                             the application's last PDOs still go out    */
    CO_EV_RESET_NODE = 2, /* NMT reset node: the application resets itself and
                             the node (co_node_init, co_node_start); nothing of
                             the node is touched after the callback             */
    CO_EV_RESET_COMM = 3, /* NMT reset communication: reload 0x1000-0x1FFF in the
                             callback (defaults, stored values); the node then
                             restarts communication (boot-up)                    */
    CO_EV_HB_LOST = 4,    /* arg: node-ID whose heartbeat timed out              */
    CO_EV_HB_BACK = 5,    /* arg: node-ID heard again after a timeout            */
    CO_EV_RPDO_BAD = 6    /* arg: RPDO number 1..4 with a wrong length          */
} co_event_t;

/*
 * A DOMAIN object's data (type CO_DOMAIN: firmware images, records, traces)
 * stream through its provider, in chunks, by SDO (expedited, segmented,
 * block): nothing of it is held in the node. Registered per object with
 * co_node_domain; the entry's access right (CO_F_READ, CO_F_WRITE) decides
 * which direction an SDO client may use. Each returns 0 or an SDO abort code
 * (which the server sends; an abort ends the transfer).
 *   size   upload: the domain's present length in bytes
 *   read   upload: len bytes from offset (offset + len <= size) into buf
 *   begin  download: a transfer begins; size = the indicated length, or
 *          CO_DOMAIN_SIZE_UNKNOWN
 *   write  download: len bytes at offset; the chunks come in order, without gaps
 *   end    download: complete = 1 after the last chunk with the whole length
 *          (CRC checked by the block transfer): the commit, whose abort the
 *          client gets; complete = 0 when the transfer was aborted (by the
 *          client, a timeout, a CRC error, a refused chunk): drop what came
 * Any of them may be NULL: the direction is then refused (read/size: upload;
 * begin/write/end: download).
 */
#define CO_DOMAIN_SIZE_UNKNOWN 0xFFFFFFFFu
typedef struct {
    uint32_t (*size)(void *user, uint32_t *size);
    uint32_t (*read)(void *user, uint32_t offset, uint8_t *buf, uint32_t len);
    uint32_t (*begin)(void *user, uint32_t size);
    uint32_t (*write)(void *user, uint32_t offset, const uint8_t *buf, uint32_t len);
    uint32_t (*end)(void *user, uint32_t size, int complete);
} co_domain_ops_t;

typedef struct {
    uint16_t index;
    uint8_t sub;
    const co_domain_ops_t *ops; /* NULL: free slot */
    void *user;
} co_domain_t;

/*
 * LSS (CiA 305) configuration the application keeps: the bit rates its
 * port supports, the pending values, their store. NULL (co_node_lss not
 * called): bit timing and store are refused.
 *   bit_rate_ok  1 if kbit (1000, 800, 500, 250, 125, 50, 20, 10) can be used
 *   pending      LSS configured node_id (1..127, CO_NODE_ID_UNCONFIGURED)
 *                and kbit (0: none configured): what a store keeps
 *   store        persist node_id and kbit (0: keep the stored rate):
 *                0 done, 1 not supported, 2 storage media access error
 *                (the LSS store configuration's error codes)
 */
typedef struct {
    int (*bit_rate_ok)(void *user, uint16_t kbit);
    void (*pending)(void *user, uint8_t node_id, uint16_t kbit);
    uint8_t (*store)(void *user, uint8_t node_id, uint16_t kbit);
} co_lss_ops_t;

typedef struct {
    void *user;
    /* Transmit a frame (must not block or call back into the node). */
    void (*send)(void *user, const hal_can_frame_t *f);
    /* Read an APP entry into buf (CO_OD_MAX_SIZE bytes): abort code, *len. */
    uint32_t (*read)(void *user, const co_od_entry_t *e, uint8_t *buf, uint8_t *len);
    /* A write of an APP entry, or of a CO_F_HOOK entry outside 0x1000-0x1FFF,
     * after the dictionary's own checks and before it is committed: return
     * an abort code to refuse it. For APP entries the application stores the
     * value; RAM entries are stored by the node when 0 is returned. */
    uint32_t (*write)(void *user, const co_od_entry_t *e, const uint8_t *buf, uint8_t len);
    /* SYNC in operational, after the synchronous RPDOs were applied and
     * before the synchronous TPDOs are sampled. cycles = 1 + SYNCs missed
     * according to the counter (1 without counter); counter = the SYNC's
     * counter or 0. */
    void (*sync)(void *user, uint32_t cycles, uint8_t counter);
    void (*event)(void *user, co_event_t ev, uint32_t arg);
} co_app_t;

typedef struct {
    const co_od_entry_t *map[CO_PDO_MAX_MAPPED];
    uint8_t n_mapped;
    uint8_t bytes;     /* mapped length                                  */
    uint8_t valid;     /* COB-ID valid and mapping consistent            */
    uint8_t buf[8];    /* RPDO: received, not applied (synchronous)      */
    uint8_t pending;   /* RPDO: buf holds data for the next SYNC         */
    uint8_t bad;       /* RPDO: a wrong length was reported (until good) */
    /* TPDO */
    uint8_t last[8];   /* the data last sent                            */
    uint8_t sent;      /* last[] is meaningful                           */
    uint8_t event;     /* a transmission is due (event-driven / type 0)  */
    uint8_t sync_count;
    uint8_t started;   /* SYNC start value reached                       */
    uint32_t since_us; /* time since the last transmission               */
} co_pdo_t;

typedef struct {
    uint8_t state;     /* SDO_* of co_sdo.c                              */
    uint8_t toggle;
    uint16_t index;
    uint8_t sub;
    uint8_t sized;     /* download: the client indicated the size        */
    uint8_t crc_on;    /* block: both sides use the CRC                  */
    uint8_t blksize;   /* block: segments per block                      */
    uint8_t seq;       /* block download: last good segment; upload: sent */
    uint8_t last_len;  /* block download: bytes of the held last segment */
    uint16_t crc;      /* block: CRC-16 of the data so far               */
    const co_od_entry_t *entry;
    const co_domain_t *domain; /* the object streams (NULL: buf holds it)  */
    uint8_t buf[CO_OD_MAX_SIZE];
    uint8_t last[7];   /* block download: the segment with c = 1         */
    uint32_t size;     /* indicated / total size                         */
    uint32_t done;     /* bytes received / sent (upload block: acked)    */
    uint32_t crc_upto; /* block upload: bytes in crc (a repeat is not)   */
    uint32_t idle_us;
} co_sdo_t;

#define CO_EMCY_QUEUE 4u /* EMCYs that wait out the inhibit time in order; a fifth replaces the last */
#define CO_HB_TIMED_OUT 3u /* co_hb_consumer_t.state of a consumer whose node went silent */

typedef struct {
    uint8_t state;     /* 0 waiting, 1 configuration                     */
    uint8_t selected;  /* switch state selective: parts matched (0..3)   */
    uint8_t remote;    /* identify remote slave: parts matched (0..5)    */
    uint8_t fs_pos;    /* fastscan: the LSSSub this node compares next   */
    uint8_t pending;   /* configured node-ID (CO_NODE_ID_UNCONFIGURED: none) */
    uint16_t kbit;     /* configured bit rate, 0: none                   */
    uint32_t remote_low; /* identify remote slave: the low bound received */
    const co_lss_ops_t *ops;
    void *user;
} co_lss_t;

typedef struct {
    uint8_t state;     /* 0 off, 1 waiting for the first, 2 active, 3 timed out */
    uint8_t node;
    uint8_t rearmed;   /* timed out, timing again from co_node_hb_rearm */
    uint32_t time_us;
    uint32_t elapsed_us;
} co_hb_consumer_t;

typedef struct {
    uint32_t rx_frames;
    uint32_t rx_ignored;     /* not for this node / not in this NMT state */
    uint32_t rx_bad;         /* wrong DLC of NMT, SYNC, SDO, PDO          */
    uint32_t sdo_aborts;     /* aborts sent                               */
    uint32_t lss_frames;     /* LSS requests taken                        */
    uint32_t sync_count;
    uint32_t sync_lost;      /* SYNCs missed according to the counter     */
    uint32_t emcy_sent;
    uint32_t emcy_merged;    /* EMCYs that replaced the last one waiting (queue full) */
    uint32_t tx_frames;
} co_stats_t;

typedef struct co_node {
    haac_od_ram_t ram;
    co_od_t od;
    co_app_t app;
    uint8_t node_id;
    co_nmt_state_t nmt;
    co_sdo_t sdo;
    co_lss_t lss;
    co_domain_t domain[CO_DOMAINS_MAX];
    co_pdo_t rpdo[CO_RPDO_COUNT];
    co_pdo_t tpdo[CO_TPDO_COUNT];
    co_hb_consumer_t hb[CO_HB_CONSUMERS];
    uint32_t hb_elapsed_us;
    uint8_t sync_last;       /* counter of the last SYNC, 0 none yet       */
    uint8_t sync_bad;        /* the last SYNC had the wrong length         */
    uint8_t emcy_queued;     /* EMCYs waiting for the inhibit time         */
    uint8_t emcy_buf[CO_EMCY_QUEUE][8]; /* oldest first                    */
    uint32_t emcy_since_us;
    uint8_t err_app;         /* error register bits the application raised  */
    uint8_t started;
    uint32_t sdo_timeout_us; /* SDO server: the longest gap between its frames and the client's */
    co_stats_t stats;
} co_node_t;

/*
 * Set the dictionary to its defaults for node_id and keep app.
 *   HAAC_OK; HAAC_EINVAL for NULL, node_id outside 1..127 and not
 *   CO_NODE_ID_UNCONFIGURED, or an app without send/read/write.
 * A node without a node-ID starts LSS-only: no boot-up, no NMT, SDO, PDO,
 * heartbeat or EMCY, only LSS, until LSS configures a node-ID and the
 * master switches it back to waiting: then it resets communication with
 * that node-ID (boot-up) as CiA 305 says.
 */
haac_err_t co_node_init(co_node_t *n, uint8_t node_id, const co_app_t *app);

/* Boot-up message and NMT pre-operational; PDO and SYNC set up from the
 * dictionary (an inconsistent PDO configuration leaves that PDO off).
 * Without a node-ID: the LSS-only state. */
void co_node_start(co_node_t *n);

/* The provider of a DOMAIN object (index, sub), after co_node_init (which
 * forgets every provider). HAAC_OK; HAAC_EINVAL: no such entry, not a
 * DOMAIN, or ops NULL; HAAC_EOVERFLOW: CO_DOMAINS_MAX providers already. */
haac_err_t co_node_domain(co_node_t *n, uint16_t index, uint8_t sub, const co_domain_ops_t *ops, void *user);

/* The LSS configuration of the application (after co_node_init). */
void co_node_lss(co_node_t *n, const co_lss_ops_t *ops, void *user);

/* One received frame (any id: what is not CANopen's is ignored).
 * Returns 1 if the frame was for this node's CANopen services. */
int co_node_on_frame(co_node_t *n, const hal_can_frame_t *f);

/* elapsed_us of time passed (heartbeat, timeouts, inhibit and event timers). */
void co_node_tick(co_node_t *n, uint32_t elapsed_us);

/*
 * Read and write an object as the SDO server does (access rights, checks,
 * hooks): the application's own access path (DBC protocol, tools).
 * co_node_read: *len gets the length, buf has CO_OD_MAX_SIZE bytes.
 */
uint32_t co_node_read(co_node_t *n, uint16_t index, uint8_t sub, uint8_t *buf, uint8_t *len);
uint32_t co_node_write(co_node_t *n, uint16_t index, uint8_t sub, const uint8_t *buf, uint8_t len);

/*
 * A stored value, before co_node_start: the entry must be stored
 * (CO_F_STORE_*); the dictionary's checks apply, the state rules of the
 * stack's hooks (0x1000-0x1FFF) do not (PDO parameters are checked as a
 * whole at start). APP entries, and RAM entries with a hook outside
 * 0x1000-0x1FFF, go to the application's write, as a write over SDO does:
 * the value is in force, not only in the dictionary.
 */
uint32_t co_node_restore(co_node_t *n, const co_od_entry_t *e, const uint8_t *buf, uint8_t len);

/*
 * Raise an emergency: error code, error register bits to set (the generic
 * bit is set with any), 5 bytes of manufacturer data (NULL: zeros). The
 * code goes into 0x1003; the frame goes out in pre-operational and
 * operational, after the inhibit time (0x1015). The register 0x1001 is the
 * bits the application raised and not cleared, with the communication bit
 * also while an error of the stack's own is active.
 */
void co_node_emcy(co_node_t *n, uint16_t code, uint8_t reg_bits, const uint8_t *mfr);

/* Clear error register bits the application raised; when no error is left
 * (the stack's own communication errors included: a lost heartbeat, an RPDO
 * or a SYNC of the wrong length) an EMCY "no error" is sent. */
void co_node_emcy_clear(co_node_t *n, uint8_t reg_bits);

/* The 11-bit identifiers the node takes in with the dictionary in force
 * (LSS 0x7E5, NMT, SYNC 0x1005, SDO request, the valid RPDOs 0x1400-0x1403,
 * the heartbeats of 0x1016; LSS alone without a node-ID), at most max of them into id: the port's receive
 * filters follow them. Returns their count (CO_RX_IDS_MAX at most). */
#define CO_RX_IDS_MAX (4u + CO_RPDO_COUNT + CO_HB_CONSUMERS)
uint32_t co_node_rx_ids(const co_node_t *n, uint16_t *id, uint32_t max);

/* The RPDOs whose last frame had the wrong length (bit i: RPDO i + 1). */
uint8_t co_node_rpdo_errors(const co_node_t *n);
/* The CRC of the SDO block transfer (CiA 301: x^16 + x^12 + x^5 + 1,
 * initial value 0), continued over len more bytes. */
uint16_t co_crc16(uint16_t crc, const uint8_t *p, uint32_t len);

/* Ask for the event-driven TPDOs that map (index, sub) to be checked now
 * (they are also checked after every frame and tick). */
void co_node_tpdo_check(co_node_t *n);

/* Send now, whatever their transmission type and inhibit time, the TPDOs
 * that map an object of index: an output that must not wait for the next
 * SYNC (the zero torque of an exit). Operational only; the SYNC schedule
 * goes on as before. */
void co_node_tpdo_send(co_node_t *n, uint16_t index);

/* The application's watchdog in force again (at an enable): a consumer whose
 * node is still silent times again from now, and another consumer time of
 * silence is a new EMCY 0x8130 and CO_EV_HB_LOST. */
void co_node_hb_rearm(co_node_t *n);

#endif /* HAAC_CO_NODE_H */
