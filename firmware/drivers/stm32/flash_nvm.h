/*
 * flash_nvm.h - hal_nvm.h on the STM32F4's embedded flash (flash_nvm.c):
 * copy 0 in sector 2 (0x08008000), copy 1 in sector 3 (0x0800C000), as
 * flash_layout.h places them; the sector erase and word program the slots
 * share (flash_slot.c).
 */
#ifndef HAAC_FLASH_NVM_H
#define HAAC_FLASH_NVM_H

#include <stdint.h>
#include "hal_nvm.h"

/* Words of each copy: the Linux file's (port/linux/nvm_file.c), the whole
 * 16 KiB sector; a full record takes 366 (docs/canopen.md). */
#define FLASH_NVM_WORDS 4096u

struct hal_nvm {
    uint32_t base[2];   /* first byte of each copy     */
    uint8_t sector[2];  /* its sector number (SNB)     */
    uint32_t errors;    /* operations that ended with an error flag or timed out */
};

extern hal_nvm_t port_nvm;

/* What an update's erase takes from the bus meanwhile (docs/update.md "Data
 * during the erase"): the DBC's UpdateData frames in sequence (byte 0 Seq,
 * then 7 bytes of the stream), their bytes kept in buf, acknowledged at
 * whole multiples of 16 frames with UpdateAck (Offset in TDHR) while the
 * host's window (32 frames past an ack) still fits in buf; a frame out of
 * sequence answered once with the NAK variant. A frame of stop_stid (the
 * node's UpdateBegin, UpdateEnd) ends the taking and stays in FIFO 0 for
 * the driver; other frames are dropped, as the FIFO would drop them. Filled by the erase's RAM loop and by
 * port_flash_service, with interrupts masked. */
#define FLASH_HOLD_FRAME_BYTES 7u
#define FLASH_HOLD_ACK_EVERY 16u
#define FLASH_HOLD_WINDOW_FRAMES 32u
#define FLASH_HOLD_BEHIND_FRAMES 128u
typedef struct {
    uint32_t data_stid, group_stid; /* identifiers taken (group_stid 0: none)    */
    uint32_t stop_stid[2];          /* identifiers that end the taking: left in FIFO 0 for the driver */
    uint8_t *buf;
    uint32_t cap;                   /* bytes of buf                               */
    uint32_t len;                   /* bytes held                                 */
    uint32_t base;                  /* stream offset of buf[0]                    */
    uint32_t total;                 /* stream bytes of the image                  */
    uint32_t ack_tir, ack_tdtr;     /* UpdateAck, TXRQ clear                      */
    uint32_t begin_tdlr, ack_tdlr, nak_tdlr; /* its bytes 0-3: Op 0, Op 1, Op 1 EProto */
    uint32_t ack_to, acked_to;      /* stream offsets to acknowledge, acknowledged */
    uint8_t seq;                    /* the next frame's Seq                       */
    uint8_t begin_due, nak_due, nak_sent;
    uint8_t closed;                 /* answers only: FIFO 0 is left to the driver */
    uint32_t frames_taken, frames_dropped, fifo_overruns;
} port_flash_hold_t;

/* A frame the erase keeps sending while it masks interrupts (the drive's
 * heartbeat, docs/update.md "The heartbeat during an update"): the bxCAN
 * mailbox words of the frame, sent every period_us of the time base (TIM5)
 * into an empty mailbox, unless one already holds its identifier. */
typedef struct {
    uint32_t tir;              /* CAN_TIxR with TXRQ clear                      */
    uint32_t tdtr, tdlr, tdhr;
    uint32_t period_us;        /* 0: no frame                                   */
    uint32_t last_us;          /* TIM5 count of the last one (the caller's send) */
    uint32_t uptime_base_ms;   /* tdhr_uptime: TDHR = this + ms since base_us   */
    uint32_t base_us;
    uint8_t tdhr_uptime;       /* TDHR carries an uptime in ms (the DBC's)      */
    uint32_t sent;             /* frames sent by erases                         */
    port_flash_hold_t *hold;   /* NULL: the bus is not read meanwhile           */
} port_flash_keep_t;

/* The frame the next erases keep sending (NULL: none); it lives in RAM. */
void port_flash_keep(port_flash_keep_t *keep);

/* One turn of what the erase's loop does besides waiting (the watchdog, the
 * keep frame, the hold), for a caller that masks interrupts after an erase. */
void port_flash_service(void);

/* Erase flash sector 0..11 (interrupts masked meanwhile, the watchdog
 * reloaded, the data cache reset after it); *errors counts failures.
 * HAAC_OK, HAAC_EIO, HAAC_EINVAL. */
haac_err_t port_flash_erase(uint32_t sector, uint32_t *errors);

/* Program the word at addr (4-aligned). HAAC_OK, HAAC_EIO, HAAC_EINVAL. */
haac_err_t port_flash_program(uint32_t addr, uint32_t value, uint32_t *errors);

#endif /* HAAC_FLASH_NVM_H */
