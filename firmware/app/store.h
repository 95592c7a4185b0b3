/*
 * store.h - persistent parameters: the stored objects of the dictionary
 * (CO_F_STORE_COMM / CO_F_STORE_APP in firmware/proto/haac_od.toml) in two
 * copies of non-volatile memory, each a record with a format version, a
 * sequence number and a CRC. Both protocols use it: CANopen's 0x1010/0x1011
 * and the DBC protocol's Store command. docs/canopen.md, "Persistent
 * parameters".
 *
 * A record (32-bit words):
 *   0        magic 0x52415048 ("HPAR")
 *   1        format version (bits 0-15), flags (bits 16-23), the parameters'
 *            layout (bits 24-31, CTRL_PARAMS_LAYOUT_ID of haac_params.toml)
 *   2        sequence number (the newer record wins, serial arithmetic)
 *   3        L, words of the entries
 *   4..3+L   entries: (index << 16 | sub << 8 | length), then the value's
 *            bytes, little-endian, in ceil(length / 4) words (zero padded);
 *            bit 7 of length: a COB-ID of the predefined connection set,
 *            stored without its node-ID (added back at load: a stored new
 *            node-ID moves them)
 *   4+L      CRC-32 (IEEE 802.3, as zlib.crc32) over the bytes of words
 *            0..3+L, each little-endian
 * A store writes the copy that does not hold the newest valid record:
 * erase, the words in order, the CRC last. A write cut at any word leaves
 * the CRC unwritten (or wrong) in that copy and the other copy untouched,
 * so the previous parameters load (tests/unit/test_canopen_store.c cuts
 * the power at every word). Unknown entries in a record are refused one by
 * one; the caller decides what a refusal means (the drive: defaults).
 *
 * The memory is reached through the NVM contract of hal_nvm.h (the port's
 * flash controller, a file, RAM); erase sets every bit, programming only
 * clears bits, as NOR flash does.
 */
#ifndef HAAC_STORE_H
#define HAAC_STORE_H

#include <stdint.h>
#include "haac_err.h"
#include "co_node.h"
#include "hal_nvm.h"

/* ---- the store ---- */

#define STORE_MAGIC 0x52415048u
#define STORE_COPIES 2u
#define STORE_HEADER_WORDS 4u

/* Which stored objects (the CANopen store/restore sub-indices 1, 2, 3). */
#define STORE_SET_COMM 1u
#define STORE_SET_APP 2u
#define STORE_SET_ALL 3u
/* LSS store configuration: the node-ID, the protocol and the bit rate
 * (0x2000, 0x2001, 0x2005) with their present values, every other object as
 * the newest record has it. */
#define STORE_SET_LSS 4u

/* Record flags (word 1, bits 16-23). */
#define STORE_FLAG_RESTORED 1u /* written by a restore of every set: the defaults */

/* Where the parameters came from (object 0x2002). */
typedef enum {
    STORE_SRC_DEFAULTS = 0,    /* nothing stored (both copies erased)          */
    STORE_SRC_COPY_A = 1,
    STORE_SRC_COPY_B = 2,
    STORE_SRC_BAD_CRC = 3,     /* no valid copy: a record with a bad CRC       */
    STORE_SRC_BAD_VERSION = 4, /* a record of another format: defaults, or of
                                  another parameter table: its communication
                                  set (node-ID, protocol, 0x1000-0x1FFF) only */
    STORE_SRC_RESTORED = 5,    /* the newest record is a restore of defaults    */
    STORE_SRC_REFUSED = 6      /* a stored value was refused: the application's
                                  defaults, the communication set as stored    */
} store_source_t;

typedef struct {
    uint8_t valid;            /* a valid record was found                     */
    uint8_t copy;             /* its copy                                     */
    uint8_t flags;
    uint32_t seq;
    uint32_t words;           /* L of that record                              */
    uint8_t sets;             /* what of it applies (STORE_SET_*)              */
    store_source_t source;    /* the result of the last store_scan             */
    uint32_t refused;         /* entries store_load could not apply            */
} store_t;

/*
 * Find the newest valid record (s->valid, copy, seq) and say what the
 * memory holds (s->source). HAAC_OK, or the HAL's error.
 */
haac_err_t store_scan(store_t *s, hal_nvm_t *nvm);

/*
 * Apply the record store_scan found to the node's dictionary (co_node_restore
 * per entry; s->refused counts the entries it refused). Nothing happens
 * without a valid record. HAAC_OK, HAAC_EIO.
 */
haac_err_t store_load(store_t *s, hal_nvm_t *nvm, co_node_t *node);

/* The same for the stored objects of sets only (STORE_SET_*). */
haac_err_t store_load_sets(store_t *s, hal_nvm_t *nvm, co_node_t *node, uint8_t sets);

/*
 * Write a new record to the other copy (erased first unless it is blank:
 * store_prepare): the present values of the objects
 * of sets, and for the other stored objects what the newest record had.
 * restore != 0 instead leaves the objects of sets out (their defaults
 * apply at the next boot), except the node-ID, the protocol and the bit
 * rate (0x2000, 0x2001, 0x2005), which keep their present values. HAAC_OK (s describes the new
 * record), HAAC_EIO (a HAL error or the record did not read back),
 * HAAC_EOVERFLOW (the record does not fit a copy), HAAC_EINVAL.
 */
haac_err_t store_save(store_t *s, hal_nvm_t *nvm, co_node_t *node, uint8_t sets, int restore);

/*
 * Erase the copy the next store_save writes (the one without the newest
 * valid record) unless it is blank, so that the store programs only and
 * skips its erase: for a port whose erase stops the bus (the F405's single
 * flash bank: about 1 s with interrupts masked), called where that costs
 * nothing (at boot, before any frame is received). Nothing without a valid
 * record (the other copy would keep none). The older record stops being a
 * fallback; the newest, just checked by its CRC, stays. HAAC_OK, HAAC_EINVAL,
 * or the HAL's error.
 */
haac_err_t store_prepare(store_t *s, hal_nvm_t *nvm);

/* The stored value of (index, sub) in the record s found: 1, buf and *len
 * (buf: CO_OD_MAX_SIZE bytes), or 0. For the node-ID before the node is
 * initialised. */
int store_find(const store_t *s, hal_nvm_t *nvm, uint16_t index, uint8_t sub, uint8_t *buf, uint8_t *len);

/* ---- the record as a whole: a backup out, a record in (object 0x2006) ---- */

/* Bytes of the newest valid record (its words, little-endian: magic to
 * CRC), 0 without one. */
uint32_t store_record_size(const store_t *s);

/* len bytes of it from offset. HAAC_OK, HAAC_EINVAL (beyond it), the HAL's error. */
haac_err_t store_record_read(const store_t *s, hal_nvm_t *nvm, uint32_t offset, uint8_t *buf, uint32_t len);

/* A record written in from outside (another drive's backup), in chunks:
 * each word is programmed into the copy the next store writes as it
 * comes, with this drive's next sequence number instead of the record's;
 * the record's own CRC is checked at the end and only then is the copy
 * committed (its CRC programmed last, as a store does). A record cut
 * short, refused or with a bad CRC leaves the copy uncommitted: the
 * newest record stays in force. */
typedef struct {
    uint8_t active;   /* between begin and end                           */
    uint8_t copy;     /* the copy it is programmed into                  */
    uint8_t fill;     /* bytes of word held                              */
    uint32_t word;    /* the word being assembled                        */
    uint32_t words;   /* words taken                                     */
    uint32_t length;  /* L of the record (0 before word 3)               */
    uint32_t size;    /* the bytes announced, 0xFFFFFFFF: not            */
    uint32_t seq;     /* the sequence number it gets                     */
    uint32_t crc_in;  /* CRC-32 of the words as received                 */
    uint32_t crc_out; /* ... as programmed                               */
    uint32_t crc_rx;  /* the record's own CRC                            */
} store_import_t;

/* size: the record's bytes, or 0xFFFFFFFF when not announced.
 * HAAC_OK; HAAC_EOVERFLOW (larger than a copy); HAAC_EINVAL (not a multiple
 * of 4, shorter than an empty record); the HAL's error (the erase). */
haac_err_t store_import_begin(store_import_t *im, const store_t *s, hal_nvm_t *nvm, uint32_t size);
/* The next len bytes (at offset, which must follow the last chunk).
 * HAAC_OK; HAAC_EINVAL (not a record of this drive's format: magic, format
 * version, length); HAAC_EOVERFLOW (beyond the record); the HAL's error. */
haac_err_t store_import_write(store_import_t *im, hal_nvm_t *nvm, uint32_t offset, const uint8_t *p, uint32_t len);
/* complete: commit (HAAC_OK: s describes the new record; HAAC_EPROTO: the
 * CRC or the length is wrong; HAAC_EIO); 0: drop it. */
haac_err_t store_import_end(store_import_t *im, store_t *s, hal_nvm_t *nvm, int complete);

/* CRC-32 of len bytes, continuing crc (start with 0). */
uint32_t store_crc32(uint32_t crc, const uint8_t *p, uint32_t len);

#endif /* HAAC_STORE_H */
