/*
 * boot.c - the boot decision (boot.h).
 */
#include <string.h>
#include "boot.h"

#define ERASED 0xFFFFFFFFu

static haac_err_t word(hal_slots_t *s, uint8_t slot, uint32_t off, uint32_t *w)
{
    return hal_slot_read(s, slot, IMAGE_STATUS_OFFSET + off, w, 4u);
}

uint32_t boot_install_word(uint16_t seq) { return (uint32_t)seq | ((uint32_t)(uint16_t)~seq << 16); }

haac_err_t boot_status_read(hal_slots_t *s, uint8_t slot, boot_status_t *st)
{
    uint32_t w;
    uint32_t i;
    haac_err_t err;

    memset(st, 0, sizeof *st);
    if ((err = word(s, slot, BOOT_ST_INSTALLED, &w)) != HAAC_OK) {
        return err;
    }
    if (w != ERASED && boot_install_word((uint16_t)w) == w) {
        st->installed = 1u;
        st->seq = (uint16_t)w;
    }
    if ((err = word(s, slot, BOOT_ST_DOWNGRADE, &w)) != HAAC_OK) {
        return err;
    }
    st->downgrade_ok = w == BOOT_WORD_YES;
    for (i = 0u; i < BOOT_TRIALS; i++) {
        if ((err = word(s, slot, BOOT_ST_TRIAL + 4u * i, &w)) != HAAC_OK) {
            return err;
        }
        st->trials = (uint8_t)(st->trials + (w != ERASED));
    }
    if ((err = word(s, slot, BOOT_ST_CONFIRMED, &w)) != HAAC_OK) {
        return err;
    }
    st->confirmed = w == BOOT_WORD_YES;
    if ((err = word(s, slot, BOOT_ST_REJECTED, &w)) != HAAC_OK) {
        return err;
    }
    st->rejected = w != ERASED;
    st->reject_reason = (uint8_t)((w & 0xFFFFFF00u) == BOOT_REJECT_TAG ? (w & 0xFFu) : BOOT_REASON_INVALID);
    return HAAC_OK;
}

static int newer(uint16_t a, uint16_t b) { return (int16_t)(uint16_t)(a - b) > 0; }

static haac_err_t reject(hal_slots_t *s, uint8_t slot, boot_reason_t why)
{
    return hal_slot_program(s, slot, IMAGE_STATUS_OFFSET + BOOT_ST_REJECTED, BOOT_REJECT_TAG | (uint32_t)why);
}

haac_err_t boot_decide(hal_slots_t *s, uint32_t board_id, const uint32_t *load_address, const uint8_t *key,
                       uint32_t cause, boot_result_t *out)
{
    boot_status_t st[HAL_SLOTS];
    image_header_t h[HAL_SLOTS];
    uint8_t order[HAL_SLOTS] = {0u, 1u};
    boot_reason_t revert = BOOT_REASON_NONE;
    uint8_t i;
    haac_err_t err;

    memset(out, 0, sizeof *out);
    out->slot = BOOT_NONE;
    out->reason = BOOT_REASON_NO_IMAGE;
    for (i = 0u; i < HAL_SLOTS; i++) {
        if ((err = boot_status_read(s, i, &st[i])) != HAAC_OK) {
            return err;
        }
        if (st[i].installed && !st[i].rejected) {
            out->tried[i] = 1u;
            out->verdict[i] = image_verify_slot(s, i, board_id, load_address[i], key, &h[i], NULL);
        }
    }
    /* the newer installed slot first */
    if (st[1].installed && (!st[0].installed || newer(st[1].seq, st[0].seq))) {
        order[0] = 1u;
        order[1] = 0u;
    }
    for (i = 0u; i < HAL_SLOTS; i++) {
        uint8_t c = order[i];
        uint8_t o = (uint8_t)(1u - c);
        boot_reason_t why = BOOT_REASON_NONE;

        if (!st[c].installed) {
            continue;
        }
        if (st[c].rejected) {
            if (i == 0u) {
                revert = (boot_reason_t)st[c].reject_reason; /* rejected at an earlier boot */
            }
            continue;
        }
        if (out->verdict[c] != IMAGE_OK) {
            why = BOOT_REASON_INVALID;
        } else if (!st[c].confirmed) {
            if (st[c].trials > 0u && (cause & BOOT_CAUSE_WATCHDOG) != 0u) {
                why = BOOT_REASON_WATCHDOG;
            } else if (st[c].trials > 0u && (cause & BOOT_CAUSE_FAULT) != 0u) {
                why = BOOT_REASON_FAULT;
            } else if (st[c].trials >= BOOT_TRIALS) {
                why = BOOT_REASON_UNCONFIRMED;
            } else if (st[o].installed && st[o].confirmed && !st[o].rejected && out->verdict[o] == IMAGE_OK &&
                       h[c].version < h[o].version && (h[c].flags & IMAGE_FLAG_ALLOW_DOWNGRADE) == 0u &&
                       !st[c].downgrade_ok) {
                why = BOOT_REASON_DOWNGRADE;
            }
        }
        if (why != BOOT_REASON_NONE) {
            if ((err = reject(s, c, why)) != HAAC_OK) {
                return err;
            }
            if (i == 0u) {
                revert = why;
            }
            continue;
        }
        out->slot = c;
        out->version = h[c].version;
        out->load_address = h[c].load_address;
        if (!st[c].confirmed) {
            out->trial = 1u;
            out->reason = BOOT_REASON_TRIAL;
            return hal_slot_program(s, c, IMAGE_STATUS_OFFSET + BOOT_ST_TRIAL + 4u * st[c].trials, 0u);
        }
        out->reason = revert;
        return HAAC_OK;
    }
    return HAAC_OK;
}

boot_reason_t boot_report(hal_slots_t *s, uint8_t slot)
{
    boot_status_t me;
    boot_status_t other;

    if (slot >= HAL_SLOTS || boot_status_read(s, slot, &me) != HAAC_OK ||
        boot_status_read(s, (uint8_t)(1u - slot), &other) != HAAC_OK) {
        return BOOT_REASON_NONE;
    }
    if (!me.confirmed) {
        return BOOT_REASON_TRIAL;
    }
    if (other.installed && other.rejected && (!me.installed || newer(other.seq, me.seq))) {
        return (boot_reason_t)other.reject_reason;
    }
    return BOOT_REASON_NONE;
}

haac_err_t boot_confirm(hal_slots_t *s, uint8_t slot)
{
    boot_status_t st;
    haac_err_t err = boot_status_read(s, slot, &st);

    if (err != HAAC_OK || st.confirmed) {
        return err;
    }
    return hal_slot_program(s, slot, IMAGE_STATUS_OFFSET + BOOT_ST_CONFIRMED, BOOT_WORD_YES);
}

haac_err_t boot_install(hal_slots_t *s, uint8_t slot, int downgrade)
{
    boot_status_t other;
    uint16_t seq = 1u;
    haac_err_t err;

    if (slot >= HAL_SLOTS) {
        return HAAC_EINVAL;
    }
    if ((err = boot_status_read(s, (uint8_t)(1u - slot), &other)) != HAAC_OK) {
        return err;
    }
    if (other.installed) {
        seq = (uint16_t)(other.seq + 1u);
    }
    if (downgrade &&
        (err = hal_slot_program(s, slot, IMAGE_STATUS_OFFSET + BOOT_ST_DOWNGRADE, BOOT_WORD_YES)) != HAAC_OK) {
        return err;
    }
    return hal_slot_program(s, slot, IMAGE_STATUS_OFFSET + BOOT_ST_INSTALLED, boot_install_word(seq));
}
