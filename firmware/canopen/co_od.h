/*
 * co_od.h - the CANopen object dictionary (CiA 301 section 7.4): a constant
 * table of sub-index entries, sorted by (index, sub), over a caller-owned
 * RAM block. The table of this drive is generated from
 * firmware/proto/haac_od.toml into firmware/proto/gen/haac_od.{h,c}.
 *
 * Values move as bus bytes (little-endian, the object's size): co_od_get
 * and co_od_put convert between them and the C storage, independent of the
 * host's byte order. INTEGER24/UNSIGNED24 are stored in 32 bits, strings
 * as fixed arrays (their length is the text before the first NUL).
 *
 * Where a value lives (co_od_entry_t.loc):
 *   RAM     the RAM block, at offset
 *   ROM     the definition's constant block, at offset
 *   INLINE  a constant of at most 16 bits held in offset itself (sub 0 of
 *           arrays and records)
 *   APP     nowhere here: the application reads and writes it (co_node.h)
 *
 * Errors are SDO abort codes (CiA 301 table 22), 0 for success: they are
 * what the SDO server answers, and the other writers (PDO, store) use the
 * same checks.
 */
#ifndef HAAC_CO_OD_H
#define HAAC_CO_OD_H

#include <stdint.h>

/* CiA 301 data types used by this drive. */
#define CO_BOOLEAN 0x01u
#define CO_INTEGER8 0x02u
#define CO_INTEGER16 0x03u
#define CO_INTEGER32 0x04u
#define CO_UNSIGNED8 0x05u
#define CO_UNSIGNED16 0x06u
#define CO_UNSIGNED32 0x07u
#define CO_REAL32 0x08u
#define CO_VISIBLE_STRING 0x09u
#define CO_OCTET_STRING 0x0Au
#define CO_DOMAIN 0x0Fu /* data of any length, streamed through the application (co_node.h) */
#define CO_INTEGER24 0x10u
#define CO_UNSIGNED24 0x16u

/* co_od_entry_t.flags */
#define CO_F_READ 0x01u        /* readable by SDO                           */
#define CO_F_WRITE 0x02u       /* writable by SDO                           */
#define CO_F_TPDO 0x04u        /* mappable into a TPDO                      */
#define CO_F_RPDO 0x08u        /* mappable into an RPDO                     */
#define CO_F_STORE_COMM 0x10u  /* stored by 0x1010 sub 1 and 2              */
#define CO_F_STORE_APP 0x20u   /* stored by 0x1010 sub 1 and 3              */
#define CO_F_HOOK 0x40u        /* a write is checked by the owner first     */
#define CO_F_NODEID 0x80u      /* a COB-ID whose default follows the node-ID */

/* co_od_entry_t.loc */
#define CO_LOC_RAM 0u
#define CO_LOC_ROM 1u
#define CO_LOC_INLINE 2u
#define CO_LOC_APP 3u

/* The largest value in bytes (strings included). */
#define CO_OD_MAX_SIZE 32u

/* SDO abort codes (CiA 301 table 22) used by the stack. */
#define CO_ABORT_NONE 0x00000000u
#define CO_ABORT_TOGGLE 0x05030000u        /* toggle bit not alternated           */
#define CO_ABORT_TIMEOUT 0x05040000u       /* SDO protocol timed out              */
#define CO_ABORT_COMMAND 0x05040001u       /* command specifier not valid         */
#define CO_ABORT_BLOCK_SIZE 0x05040002u    /* invalid block size (block mode)     */
#define CO_ABORT_SEQUENCE 0x05040003u      /* invalid sequence number (block mode) */
#define CO_ABORT_CRC 0x05040004u           /* CRC error (block mode)              */
#define CO_ABORT_ACCESS 0x06010000u        /* unsupported access to an object     */
#define CO_ABORT_WRITE_ONLY 0x06010001u    /* attempt to read a write-only object */
#define CO_ABORT_READ_ONLY 0x06010002u     /* attempt to write a read-only object */
#define CO_ABORT_NO_OBJECT 0x06020000u     /* object does not exist               */
#define CO_ABORT_NO_MAP 0x06040041u        /* object cannot be mapped to the PDO  */
#define CO_ABORT_MAP_LEN 0x06040042u       /* mapped objects exceed the PDO length */
#define CO_ABORT_INCOMPATIBLE 0x06040043u  /* general parameter incompatibility   */
#define CO_ABORT_HARDWARE 0x06060000u      /* access failed due to a hardware error */
#define CO_ABORT_TYPE_LEN 0x06070010u      /* data type / length does not match   */
#define CO_ABORT_LEN_HIGH 0x06070012u      /* length too high                     */
#define CO_ABORT_LEN_LOW 0x06070013u       /* length too low                      */
#define CO_ABORT_NO_SUB 0x06090011u        /* sub-index does not exist            */
#define CO_ABORT_VALUE 0x06090030u         /* invalid value                       */
#define CO_ABORT_VALUE_HIGH 0x06090031u    /* value too high                      */
#define CO_ABORT_VALUE_LOW 0x06090032u     /* value too low                       */
#define CO_ABORT_GENERAL 0x08000000u       /* general error                       */
#define CO_ABORT_STORE 0x08000020u         /* data cannot be transferred or stored */
#define CO_ABORT_STATE 0x08000022u         /* ... because of the present device state */
#define CO_ABORT_NO_DATA 0x08000024u       /* no data available                   */

typedef struct {
    uint16_t index;
    uint8_t sub;
    uint8_t type;   /* CO_BOOLEAN ... CO_UNSIGNED24                     */
    uint8_t flags;  /* CO_F_*                                            */
    uint8_t loc;    /* CO_LOC_*                                          */
    uint8_t size;   /* bytes on the bus; strings: capacity               */
    uint8_t limit;  /* 1-based index into co_od_def_t.limits, 0: none    */
    uint16_t offset; /* RAM/ROM: byte offset; INLINE: the value          */
} co_od_entry_t;

/* Inclusive limits of an integer entry. */
typedef struct {
    int64_t min;
    int64_t max;
} co_od_limit_t;

/* A dictionary's constant part. */
typedef struct {
    const co_od_entry_t *entries; /* sorted by (index, sub) */
    uint16_t count;
    const co_od_limit_t *limits;
    const void *rom;
    uint32_t ram_size;             /* bytes of the RAM block it expects */
} co_od_def_t;

/* A dictionary: definition and the RAM block of one node. */
typedef struct {
    const co_od_def_t *def;
    void *ram;
} co_od_t;

/*
 * The entry of (index, sub), or NULL. *abort (may be NULL) gets
 * CO_ABORT_NO_OBJECT (no such index) or CO_ABORT_NO_SUB (index without sub).
 */
const co_od_entry_t *co_od_find(const co_od_def_t *def, uint16_t index, uint8_t sub, uint32_t *abort);

/* 1 for the string types. */
int co_od_is_string(const co_od_entry_t *e);

/* Bytes of the entry's C storage (INTEGER24 -> 4; strings: capacity). */
uint8_t co_od_storage_size(const co_od_entry_t *e);

/*
 * The value of a RAM, ROM or INLINE entry as bus bytes into buf (at least
 * e->size bytes); returns the length (strings: up to the first NUL). APP
 * entries give 0 bytes: the application holds them.
 */
uint8_t co_od_get(const co_od_t *od, const co_od_entry_t *e, uint8_t *buf);

/*
 * Store len bus bytes into a RAM entry (numeric: len must be e->size;
 * strings: the rest is cleared). No access or limit check: see
 * co_od_check. Entries elsewhere are left alone.
 */
void co_od_put(const co_od_t *od, const co_od_entry_t *e, const uint8_t *buf, uint8_t len);

/*
 * The checks of a write of len bus bytes, without the access right:
 * CO_ABORT_TYPE_LEN / LEN_HIGH / LEN_LOW for a wrong length, VALUE_HIGH /
 * VALUE_LOW outside the entry's limits, VALUE for a BOOLEAN other than 0/1.
 */
uint32_t co_od_check(const co_od_def_t *def, const co_od_entry_t *e, const uint8_t *buf, uint8_t len);

/* Little-endian helpers for bus bytes. */
uint32_t co_get_u32(const uint8_t *p);
uint16_t co_get_u16(const uint8_t *p);
void co_put_u32(uint8_t *p, uint32_t v);
void co_put_u16(uint8_t *p, uint16_t v);

/* A RAM entry's numeric value, sign-extended for signed types (integers
 * only; REAL32 gives its bit pattern). */
int64_t co_od_int(const co_od_t *od, const co_od_entry_t *e);

#endif /* HAAC_CO_OD_H */
