/*
 * update.h - the drive's side of a firmware update on the DBC protocol
 * (UpdateBegin, UpdateData, UpdateEnd; UpdateAck, UpdateHash, FirmwareInfo
 * of firmware/proto/haac.dbc; docs/update.md "On the bus"), and the running
 * image's confirm.
 *
 * Two contexts, as on the MCU: update_on_frame runs where frames are
 * handled (drive_on_frame: the tick interrupt) and only records requests
 * and programs received words; update_poll runs in the main loop and does
 * the long work there, outside the control interrupt: the erase of the
 * slot ahead of the data, the image check, the install, the confirm, the
 * reset into the new image.
 *
 * The stream is the signed image (image.h): header || code || trailer; its
 * byte o goes to slot offset o below 256 (the header), o + 256 after it
 * (past the status words). The target slot is the one not running. A
 * transfer interrupted (the host gone, frames lost) resumes: UpdateBegin
 * with the same size and ImageId answers with the offset reached.
 * Group mode (UpdateBegin Flags bit 0): the drive also takes the one stream
 * of UpdateGroupData that several drives share (docs/update.md "The group
 * transfer"); a frame behind its offset is a duplicate and ignored.
 *
 * CANopen (CiA 302-3, drive_canopen.c): 0x1F51 = 3 erases the slot (the
 * main loop), 0x1F50 takes the stream by SDO, its end starts the check,
 * 0x1F57 says busy and the error, 0x1F51 = 1 resets into the image.
 */
#ifndef HAAC_UPDATE_H
#define HAAC_UPDATE_H

#include <stdint.h>
#include "haac_err.h"
#include "hal_slot.h"
#include "boot.h"
#include "drive.h"

#define UPDATE_WINDOW_FRAMES 32u /* the host's limit beyond the last ack */
#define UPDATE_ACK_EVERY 16u     /* an ack at every stream offset k x 16 x 7 */
#define UPDATE_BYTES_PER_FRAME 7u
#define UPDATE_FLAG_GROUP 0x01u        /* UpdateBegin Flags: also take UpdateGroupData */
#define UPDATE_GROUP_BEHIND_FRAMES 128u /* group mode: a frame up to this far behind is a duplicate */

typedef enum {
    UPDATE_IDLE = 0,
    UPDATE_ERASING = 1,   /* the main loop erases the slot ahead         */
    UPDATE_RECEIVING = 2,
    UPDATE_VERIFYING = 3, /* the main loop checks the image              */
    UPDATE_INSTALLED = 4, /* verified and installed: Activate resets     */
    UPDATE_ACTIVATING = 5,
    UPDATE_CLEARED = 6    /* CiA 302-3: the slot erased, 0x1F50 may come  */
} update_state_t;

/* 0x1F57 bits 1-7 (CiA 302-3) */
typedef enum {
    UPDATE_FLASH_OK = 0,
    UPDATE_FLASH_NO_PROGRAM = 1,
    UPDATE_FLASH_FORMAT_UNKNOWN = 2,
    UPDATE_FLASH_FORMAT_ERROR = 3,
    UPDATE_FLASH_NOT_CLEARED = 4,
    UPDATE_FLASH_WRITE_ERROR = 5,
    UPDATE_FLASH_ADDRESS_ERROR = 6,
    UPDATE_FLASH_SECURED = 7,
    UPDATE_FLASH_UNSPECIFIED = 8
} update_flash_error_t;

typedef struct update {
    hal_slots_t *slots;
    uint32_t board_id;
    const uint32_t *load_address; /* each slot's vector table (the image's load address) */
    const uint8_t *key;
    void (*reset)(void *ctx);     /* the port's reset into the bootloader */
    void *reset_ctx;
    int no_confirm;               /* a test image that never confirms itself */
    /* the running image */
    uint8_t running;              /* BOOT_NONE: none (a Linux drive with empty slots) */
    uint8_t trial;
    uint8_t confirmed_now;        /* confirmed itself in this run */
    boot_reason_t reason;
    uint32_t version;
    uint8_t param_layout;
    /* the transfer (written by the frame context, read by the main loop) */
    volatile update_state_t state;
    uint8_t target;
    uint8_t flags;
    uint8_t seq;
    uint8_t nak_sent;
    uint8_t group;                /* this transfer takes UpdateGroupData too */
    uint8_t canopen;              /* this transfer is CiA 302-3's: no DBC acks */
    uint8_t begin_acked;          /* the port's hold sent the begin ack (update_hold_plan) */
    uint8_t flash_error;          /* update_flash_error_t of the last transfer */
    uint32_t running_ident;       /* the running image's SHA-256 prefix */
    uint32_t total;
    uint32_t image_id;
    uint32_t received;            /* bytes of the stream taken */
    uint32_t erased_to;           /* slot offset erased up to    */
    uint32_t need_to;             /* slot offset the image ends at */
    uint8_t word[4];
    uint8_t word_fill;
    haac_err_t error;             /* a program that failed       */
    image_result_t verdict;
    uint8_t digest[IMAGE_HASH_BYTES];
    uint32_t activate_ticks;      /* ticks left before the reset after Activate */
    drive_update_ops_t ops;
} update_t;

/* Set up for a drive whose running image is slot running (BOOT_NONE:
 * none), with reason the boot's (boot_report or boot_decide). */
void update_init(update_t *u, hal_slots_t *slots, uint32_t board_id, const uint32_t *load_address,
                 const uint8_t *key, uint8_t running, boot_reason_t reason);

/* The hooks for drive_hal_t.update. */
const drive_update_ops_t *update_ops(update_t *u);

/* The main loop's part (erase, verify, install, confirm, activate). */
void update_poll(update_t *u, drive_t *d);

/* A DBC transfer that takes its data while the slot is erased (the MCU's
 * hold, flash_nvm.h; docs/update.md "Data during the erase"): where the
 * stream stands, its identifiers, and the answers in UpdateAck's layout
 * (Op 0, Op 1, Op 1 EProto; Offset 0, the holder fills it in). */
typedef struct {
    uint32_t base;     /* stream bytes taken */
    uint32_t total;    /* stream bytes of the image */
    uint32_t data_id;  /* this node's UpdateData */
    uint32_t group_id; /* UpdateGroupData in group mode, else 0 */
    uint32_t control_id[2]; /* this node's UpdateBegin, UpdateEnd */
    uint8_t seq;
    hal_can_frame_t begin, ack, nak;
} update_hold_plan_t;

/* 1 when a DBC transfer is erasing and has not answered its UpdateBegin yet:
 * *plan filled; the caller sends the begin ack (plan->begin) and takes the
 * data from now on; update_poll's erase then no longer acks. 0: nothing to do. */
int update_hold_plan(update_t *u, drive_t *d, update_hold_plan_t *plan);

/* The next n bytes of the stream, held while the slot was erased, into the
 * slot as UpdateData would (no ack: the holder acked them). HAAC_OK, or the
 * program's error (acknowledged, the transfer dropped). */
haac_err_t update_hold_take(update_t *u, drive_t *d, const uint8_t *b, uint32_t n);

/* Every held byte is taken: UpdateData goes on from Seq seq (nak_sent: the
 * gap it is in was answered). */
void update_hold_done(update_t *u, uint8_t seq, uint8_t nak_sent);

/* FirmwareInfo of the running image (DBC protocol); nothing on CANopen
 * (0x2008, and drive_canopen.c's EMCY after a revert). */
void update_send_info(update_t *u, drive_t *d);

#endif /* HAAC_UPDATE_H */
