/*
 * boot.h - which slot boots: the one module that decides, shared by the
 * MCU's bootloader (firmware/boards/common/boot_main.c) and the Linux drive
 * (--slots DIR). docs/update.md, "Boot".
 *
 * Each slot's status words (slot + IMAGE_STATUS_OFFSET), each programmed
 * once from erased (0xFFFFFFFF); a word cut part-way by a power loss reads
 * as neither erased nor its value:
 *   +0x00  installed: seq | ~seq << 16 (16-bit install sequence; the newer
 *          installed slot is tried first), written last by the receiver
 *   +0x04  downgrade allowed by the command (BOOT_WORD_YES)
 *   +0x10  trial words, BOOT_TRIALS of them: one programmed per trial boot
 *          (anything but erased counts: a cut one too)
 *   +0x30  confirmed: BOOT_WORD_YES (reprogrammed whole if cut)
 *   +0x34  rejected: BOOT_REJECT_TAG | reason (anything but erased rejects)
 *
 * A slot boots when installed, not rejected and its image verifies (header,
 * board, load address, SHA-256, signature). The newest such: confirmed, it
 * boots; pending (not confirmed), it boots on trial while it has trials left
 * and the last trial did not end in a watchdog reset or a CPU fault, and is
 * not older than a confirmed other slot without allow-downgrade; else it is
 * rejected with the reason and the other slot is taken.
 */
#ifndef HAAC_BOOT_H
#define HAAC_BOOT_H

#include <stdint.h>
#include "haac_err.h"
#include "hal_slot.h"
#include "image.h"

#define BOOT_TRIALS 3u
#define BOOT_WORD_YES 0x5945534Bu   /* "KSEY" */
#define BOOT_REJECT_TAG 0x52454A00u /* "\0JER" | reason */
#define BOOT_ST_INSTALLED 0x00u
#define BOOT_ST_DOWNGRADE 0x04u
#define BOOT_ST_TRIAL 0x10u
#define BOOT_ST_CONFIRMED 0x30u
#define BOOT_ST_REJECTED 0x34u
#define BOOT_NONE 0xFFu

/* Why the slot that boots boots, or why the other one does not (BootInfo's
 * UpdateResult, the EMCY's data). */
typedef enum {
    BOOT_REASON_NONE = 0,         /* the confirmed image, nothing else happened  */
    BOOT_REASON_TRIAL = 1,        /* a new image on trial                          */
    BOOT_REASON_UNCONFIRMED = 2,  /* reverted: the new image never confirmed       */
    BOOT_REASON_WATCHDOG = 3,     /* reverted: a watchdog reset on trial           */
    BOOT_REASON_FAULT = 4,        /* reverted: a CPU fault on trial                */
    BOOT_REASON_INVALID = 5,      /* reverted: the new image no longer verifies    */
    BOOT_REASON_DOWNGRADE = 6,    /* refused: older than the confirmed one         */
    BOOT_REASON_NO_IMAGE = 7      /* nothing bootable                               */
} boot_reason_t;

/* What the previous run ended with (the port's reset cause). */
#define BOOT_CAUSE_WATCHDOG 1u
#define BOOT_CAUSE_FAULT 2u

typedef struct {
    uint8_t installed;   /* a valid install word                       */
    uint16_t seq;
    uint8_t downgrade_ok;
    uint8_t trials;      /* trial words used                           */
    uint8_t confirmed;
    uint8_t rejected;
    uint8_t reject_reason;
} boot_status_t;

typedef struct {
    uint8_t slot;            /* BOOT_NONE: nothing to boot                 */
    uint8_t trial;           /* booted on trial (not confirmed yet)        */
    boot_reason_t reason;    /* of this boot (NONE, TRIAL, or a revert's)  */
    uint32_t version;        /* the booted image's                         */
    uint32_t load_address;
    uint8_t tried[HAL_SLOTS];        /* slots whose image was verified       */
    image_result_t verdict[HAL_SLOTS]; /* their image check                  */
} boot_result_t;

/* Read a slot's status words. HAAC_OK or the HAL's error. */
haac_err_t boot_status_read(hal_slots_t *s, uint8_t slot, boot_status_t *st);

/* Decide, and program what the decision needs (a trial word, a reject
 * word); load_address[slot] the vector table each slot's image must name
 * (0: any). cause: BOOT_CAUSE_* of the previous run. */
haac_err_t boot_decide(hal_slots_t *s, uint32_t board_id, const uint32_t *load_address, const uint8_t *key,
                       uint32_t cause, boot_result_t *out);

/* For the running image of slot: its report (TRIAL while not confirmed, a
 * revert's reason if the other, newer slot was rejected, else NONE). */
boot_reason_t boot_report(hal_slots_t *s, uint8_t slot);

/* The running image confirms itself. HAAC_OK or the HAL's error. */
haac_err_t boot_confirm(hal_slots_t *s, uint8_t slot);

/* The receiver marks a verified slot installed, newer than the other one;
 * downgrade: the command allowed an older version. */
haac_err_t boot_install(hal_slots_t *s, uint8_t slot, int downgrade);

/* The install word of seq, and its check. */
uint32_t boot_install_word(uint16_t seq);

#endif /* HAAC_BOOT_H */
