/*
 * store.c - persistent parameters in two copies (see store.h).
 */
#include <stddef.h>
#include <string.h>
#include "store.h"
#include "ctrl_params.h"

#define COPY_EMPTY 0
#define COPY_VALID 1
#define COPY_BAD_CRC 2
#define COPY_BAD_VERSION 3
#define LEN_MASK 0x7Fu
#define LEN_NODE_RELATIVE 0x80u
/* word 1 without its flags: the format version and the parameter table's layout */
#define FORMAT_WORD ((uint32_t)HAAC_OD_STORE_FORMAT | ((uint32_t)CTRL_PARAMS_LAYOUT_ID << 24))
#define VERSION_MASK 0x0000FFFFu

/* CRC-32, reflected polynomial 0xEDB88320, four bits at a time. */
static const uint32_t crc_nibble[16] = {
    0x00000000u, 0x1DB71064u, 0x3B6E20C8u, 0x26D930ACu, 0x76DC4190u, 0x6B6B51F4u, 0x4DB26158u, 0x5005713Cu,
    0xEDB88320u, 0xF00F9344u, 0xD6D6A3E8u, 0xCB61B38Cu, 0x9B64C2B0u, 0x86D3D2D4u, 0xA00AE278u, 0xBDBDF21Cu,
};

uint32_t store_crc32(uint32_t crc, const uint8_t *p, uint32_t len)
{
    uint32_t i;

    crc = ~crc;
    for (i = 0u; i < len; i++) {
        crc = crc_nibble[(crc ^ p[i]) & 0x0Fu] ^ (crc >> 4);
        crc = crc_nibble[(crc ^ ((uint32_t)p[i] >> 4)) & 0x0Fu] ^ (crc >> 4);
    }
    return ~crc;
}

static uint32_t crc_word(uint32_t crc, uint32_t w)
{
    uint8_t b[4];
    co_put_u32(b, w);
    return store_crc32(crc, b, 4u);
}

static int newer(uint32_t a, uint32_t b)
{
    return (int32_t)(a - b) > 0;
}

/* What one copy holds; for a valid record its header into *seq, *flags,
 * *words, and into *sets what of it applies (the communication set only when
 * it was written for another parameter table). */
static int check_copy(hal_nvm_t *nvm, uint8_t copy, uint32_t *seq, uint8_t *flags, uint32_t *words, uint8_t *sets,
                      haac_err_t *err)
{
    uint32_t head[STORE_HEADER_WORDS];
    uint32_t capacity = hal_nvm_words(nvm);
    uint32_t crc = 0u;
    uint32_t stored;
    uint32_t i;

    *err = HAAC_OK;
    for (i = 0u; i < STORE_HEADER_WORDS; i++) {
        *err = hal_nvm_read(nvm, copy, i, &head[i]);
        if (*err != HAAC_OK) {
            return COPY_EMPTY;
        }
    }
    if (head[0] == 0xFFFFFFFFu) {
        return COPY_EMPTY;
    }
    if (head[0] != STORE_MAGIC || capacity < STORE_HEADER_WORDS + 1u ||
        head[3] > capacity - STORE_HEADER_WORDS - 1u) {
        return COPY_BAD_CRC;
    }
    for (i = 0u; i < STORE_HEADER_WORDS + head[3]; i++) {
        uint32_t w;
        if (i < STORE_HEADER_WORDS) {
            w = head[i];
        } else {
            *err = hal_nvm_read(nvm, copy, i, &w);
            if (*err != HAAC_OK) {
                return COPY_EMPTY;
            }
        }
        crc = crc_word(crc, w);
    }
    *err = hal_nvm_read(nvm, copy, STORE_HEADER_WORDS + head[3], &stored);
    if (*err != HAAC_OK) {
        return COPY_EMPTY;
    }
    if (stored != crc) {
        return COPY_BAD_CRC;
    }
    if ((head[1] & VERSION_MASK) != (FORMAT_WORD & VERSION_MASK)) {
        return COPY_BAD_VERSION;
    }
    *sets = (head[1] >> 24) == (FORMAT_WORD >> 24) ? (uint8_t)STORE_SET_ALL : (uint8_t)STORE_SET_COMM;
    *seq = head[2];
    *flags = (uint8_t)(head[1] >> 16);
    *words = head[3];
    return COPY_VALID;
}

haac_err_t store_scan(store_t *s, hal_nvm_t *nvm)
{
    int what[STORE_COPIES];
    uint8_t c;

    if (s == NULL || nvm == NULL) {
        return HAAC_EINVAL;
    }
    memset(s, 0, sizeof *s);
    for (c = 0u; c < STORE_COPIES; c++) {
        uint32_t seq = 0u;
        uint32_t words = 0u;
        uint8_t flags = 0u;
        uint8_t sets = 0u;
        haac_err_t err;
        what[c] = check_copy(nvm, c, &seq, &flags, &words, &sets, &err);
        if (err != HAAC_OK) {
            return err;
        }
        if (what[c] == COPY_VALID && (!s->valid || newer(seq, s->seq))) {
            s->valid = 1u;
            s->copy = c;
            s->seq = seq;
            s->flags = flags;
            s->words = words;
            s->sets = sets;
        }
    }
    if (s->valid && s->sets != STORE_SET_ALL) {
        s->source = STORE_SRC_BAD_VERSION;
    } else if (s->valid) {
        s->source = (s->flags & STORE_FLAG_RESTORED) != 0u ? STORE_SRC_RESTORED
                    : s->copy == 0u                        ? STORE_SRC_COPY_A
                                                           : STORE_SRC_COPY_B;
    } else if (what[0] == COPY_BAD_VERSION || what[1] == COPY_BAD_VERSION) {
        s->source = STORE_SRC_BAD_VERSION;
    } else if (what[0] == COPY_BAD_CRC || what[1] == COPY_BAD_CRC) {
        s->source = STORE_SRC_BAD_CRC;
    } else {
        s->source = STORE_SRC_DEFAULTS;
    }
    return HAAC_OK;
}

/* One entry of the record at *pos: header and value; HAAC_OK, HAAC_EIO, or
 * HAAC_EPROTO when it does not fit the record. */
static haac_err_t read_entry(hal_nvm_t *nvm, uint8_t copy, uint32_t *pos, uint32_t end, uint32_t *hdr,
                             uint8_t *buf)
{
    uint32_t n;
    uint32_t i;
    haac_err_t err = hal_nvm_read(nvm, copy, (*pos)++, hdr);

    if (err != HAAC_OK) {
        return err;
    }
    n = ((*hdr & LEN_MASK) + 3u) / 4u;
    if ((*hdr & LEN_MASK) > CO_OD_MAX_SIZE || *pos + n > end) {
        return HAAC_EPROTO;
    }
    for (i = 0u; i < n; i++) {
        uint32_t w;
        err = hal_nvm_read(nvm, copy, (*pos)++, &w);
        if (err != HAAC_OK) {
            return err;
        }
        co_put_u32(&buf[4u * i], w);
    }
    return HAAC_OK;
}

static uint8_t set_of(const co_od_entry_t *e)
{
    return (uint8_t)(((e->flags & CO_F_STORE_COMM) != 0u ? STORE_SET_COMM : 0u) |
                     ((e->flags & CO_F_STORE_APP) != 0u ? STORE_SET_APP : 0u));
}

haac_err_t store_load(store_t *s, hal_nvm_t *nvm, co_node_t *node)
{
    return store_load_sets(s, nvm, node, STORE_SET_ALL);
}

haac_err_t store_load_sets(store_t *s, hal_nvm_t *nvm, co_node_t *node, uint8_t sets)
{
    uint32_t pos = STORE_HEADER_WORDS;
    uint32_t end;

    if (s == NULL || nvm == NULL || node == NULL) {
        return HAAC_EINVAL;
    }
    s->refused = 0u;
    if (!s->valid) {
        return HAAC_OK;
    }
    sets = (uint8_t)(sets & s->sets);
    end = STORE_HEADER_WORDS + s->words;
    while (pos < end) {
        uint8_t buf[CO_OD_MAX_SIZE];
        uint32_t hdr;
        const co_od_entry_t *e;
        haac_err_t err = read_entry(nvm, s->copy, &pos, end, &hdr, buf);

        if (err == HAAC_EPROTO) {
            s->refused++;
            break;
        }
        if (err != HAAC_OK) {
            return err;
        }
        e = co_od_find(node->od.def, (uint16_t)(hdr >> 16), (uint8_t)(hdr >> 8), NULL);
        if (e == NULL && s->sets != STORE_SET_ALL) {
            continue; /* a parameter of the other table */
        }
        if (e != NULL && (set_of(e) & sets) == 0u) {
            continue; /* not asked for (reset communication loads 0x1000-0x1FFF only) */
        }
        if (e != NULL && (hdr & LEN_NODE_RELATIVE) != 0u && (hdr & LEN_MASK) == 4u) {
            co_put_u32(buf, co_get_u32(buf) + node->node_id);
        }
        if (e == NULL || co_node_restore(node, e, buf, (uint8_t)(hdr & LEN_MASK)) != CO_ABORT_NONE) {
            s->refused++;
        }
    }
    return HAAC_OK;
}

/* The raw entry (index, sub) of the record s describes: 1, *hdr and the
 * value's bytes if found. */
static int find_raw(const store_t *s, hal_nvm_t *nvm, uint16_t index, uint8_t sub, uint8_t *buf, uint32_t *hdr_out)
{
    uint32_t pos = STORE_HEADER_WORDS;
    uint32_t end = STORE_HEADER_WORDS + s->words;

    if (!s->valid) {
        return 0;
    }
    while (pos < end) {
        uint32_t hdr;
        if (read_entry(nvm, s->copy, &pos, end, &hdr, buf) != HAAC_OK) {
            return 0;
        }
        if ((hdr >> 16) == index && (uint8_t)(hdr >> 8) == sub) {
            *hdr_out = hdr;
            return 1;
        }
    }
    return 0;
}

int store_find(const store_t *s, hal_nvm_t *nvm, uint16_t index, uint8_t sub, uint8_t *buf, uint8_t *len)
{
    uint32_t hdr;

    if (s == NULL || nvm == NULL || !find_raw(s, nvm, index, sub, buf, &hdr)) {
        return 0;
    }
    *len = (uint8_t)(hdr & LEN_MASK);
    return 1;
}

typedef struct {
    hal_nvm_t *nvm;
    uint8_t copy;
    int write;       /* pass 2: program; pass 1: count */
    uint32_t pos;
    uint32_t crc;
    haac_err_t err;
} writer_t;

static void put_word(writer_t *w, uint32_t v)
{
    if (w->write && w->err == HAAC_OK) {
        w->err = hal_nvm_program(w->nvm, w->copy, w->pos, v);
    }
    w->crc = crc_word(w->crc, v);
    w->pos++;
}

/* One entry; len may carry LEN_NODE_RELATIVE. */
static void put_entry(writer_t *w, const co_od_entry_t *e, const uint8_t *buf, uint8_t len)
{
    uint8_t i;

    put_word(w, ((uint32_t)e->index << 16) | ((uint32_t)e->sub << 8) | len);
    len = (uint8_t)(len & LEN_MASK);
    for (i = 0u; i < len; i = (uint8_t)(i + 4u)) {
        uint8_t b[4] = {0u, 0u, 0u, 0u};
        memcpy(b, &buf[i], (size_t)((uint32_t)len - i >= 4u ? 4u : (uint32_t)len - i));
        put_word(w, co_get_u32(b));
    }
}

/* Every entry the new record holds, in table order. */
static haac_err_t put_entries(writer_t *w, const store_t *s, co_node_t *node, uint8_t sets, int restore)
{
    uint16_t i;

    for (i = 0u; i < node->od.def->count; i++) {
        const co_od_entry_t *e = &node->od.def->entries[i];
        uint8_t set = set_of(e);
        uint8_t buf[CO_OD_MAX_SIZE];
        uint8_t len = 0u;
        uint32_t hdr;
        int keep = e->index == HAAC_OD_NODE_ID || e->index == HAAC_OD_PROTOCOL || e->index == HAAC_OD_BIT_RATE_KBIT;

        if (set == 0u) {
            continue;
        }
        if ((sets & STORE_SET_LSS) != 0u && keep) {
            set = STORE_SET_LSS; /* LSS store configuration: its objects now, the rest as stored */
        }
        if ((set & sets) != 0u && (!restore || keep)) {
            if (co_node_read(node, e->index, e->sub, buf, &len) != CO_ABORT_NONE) {
                return HAAC_EIO;
            }
            if ((e->flags & CO_F_NODEID) != 0u && len == 4u && (co_get_u32(buf) & 0x7Fu) == node->node_id) {
                co_put_u32(buf, co_get_u32(buf) - node->node_id);
                len = (uint8_t)(len | LEN_NODE_RELATIVE);
            }
        } else if ((set & sets) == 0u && (set & s->sets) != 0u && find_raw(s, w->nvm, e->index, e->sub, buf, &hdr)) {
            len = (uint8_t)hdr; /* as stored, flag included */
        } else {
            continue; /* restored to its default, or never stored */
        }
        put_entry(w, e, buf, len);
    }
    return HAAC_OK;
}

/* Every word of copy erased (reads 0xFFFFFFFF). */
static int copy_blank(hal_nvm_t *nvm, uint8_t copy)
{
    uint32_t n = hal_nvm_words(nvm);
    uint32_t i;
    uint32_t w = 0u;

    for (i = 0u; i < n; i++) {
        if (hal_nvm_read(nvm, copy, i, &w) != HAAC_OK || w != 0xFFFFFFFFu) {
            return 0;
        }
    }
    return 1;
}

haac_err_t store_prepare(store_t *s, hal_nvm_t *nvm)
{
    uint8_t target;

    if (s == NULL || nvm == NULL) {
        return HAAC_EINVAL;
    }
    if (!s->valid) {
        return HAAC_OK; /* no record the other copy would keep: the store erases */
    }
    target = s->copy == 0u ? 1u : 0u;
    return copy_blank(nvm, target) ? HAAC_OK : hal_nvm_erase(nvm, target);
}

haac_err_t store_save(store_t *s, hal_nvm_t *nvm, co_node_t *node, uint8_t sets, int restore)
{
    writer_t w;
    uint32_t words;
    uint32_t seq;
    uint8_t flags = (restore && sets == STORE_SET_ALL) ? (uint8_t)STORE_FLAG_RESTORED : 0u;
    uint8_t target;
    haac_err_t err;
    store_t check;

    if (s == NULL || nvm == NULL || node == NULL || sets == 0u || (sets & ~(STORE_SET_ALL | STORE_SET_LSS)) != 0u) {
        return HAAC_EINVAL;
    }
    memset(&w, 0, sizeof w);
    w.nvm = nvm;
    err = put_entries(&w, s, node, sets, restore); /* pass 1: the size */
    if (err != HAAC_OK) {
        return err;
    }
    words = w.pos;
    if (STORE_HEADER_WORDS + words + 1u > hal_nvm_words(nvm)) {
        return HAAC_EOVERFLOW;
    }
    target = (s->valid && s->copy == 0u) ? 1u : 0u;
    seq = s->valid ? s->seq + 1u : 1u;
    err = copy_blank(nvm, target) ? HAAC_OK : hal_nvm_erase(nvm, target); /* store_prepare erased it */
    if (err != HAAC_OK) {
        return err;
    }
    memset(&w, 0, sizeof w);
    w.nvm = nvm;
    w.copy = target;
    w.write = 1;
    put_word(&w, STORE_MAGIC);
    put_word(&w, FORMAT_WORD | ((uint32_t)flags << 16));
    put_word(&w, seq);
    put_word(&w, words);
    err = put_entries(&w, s, node, sets, restore);
    if (err == HAAC_OK && w.err == HAAC_OK && w.pos != STORE_HEADER_WORDS + words) {
        err = HAAC_EIO; /* the values changed between the passes */
    }
    if (err == HAAC_OK && w.err == HAAC_OK) {
        err = hal_nvm_flush(nvm, target); /* the record before its commit */
    }
    if (err == HAAC_OK && w.err == HAAC_OK) {
        err = hal_nvm_program(nvm, target, w.pos, w.crc); /* the commit */
    }
    if (err == HAAC_OK && w.err == HAAC_OK) {
        err = hal_nvm_flush(nvm, target);
    }
    if (err == HAAC_OK) {
        err = w.err;
    }
    if (err != HAAC_OK) {
        return err;
    }
    {
        uint32_t cseq = 0u;
        uint32_t cwords = 0u;
        uint8_t cflags = 0u;
        uint8_t csets = 0u;
        if (check_copy(nvm, target, &cseq, &cflags, &cwords, &csets, &err) != COPY_VALID || cseq != seq ||
            csets != STORE_SET_ALL) {
            return HAAC_EIO;
        }
    }
    check = *s;
    check.valid = 1u;
    check.copy = target;
    check.seq = seq;
    check.flags = flags;
    check.words = words;
    check.sets = STORE_SET_ALL;
    *s = check;
    return HAAC_OK;
}

/* ---- the record as a whole ---- */

uint32_t store_record_size(const store_t *s)
{
    return s != NULL && s->valid ? 4u * (STORE_HEADER_WORDS + s->words + 1u) : 0u;
}

haac_err_t store_record_read(const store_t *s, hal_nvm_t *nvm, uint32_t offset, uint8_t *buf, uint32_t len)
{
    uint32_t i;

    if (s == NULL || nvm == NULL || buf == NULL || offset > store_record_size(s) ||
        len > store_record_size(s) - offset) {
        return HAAC_EINVAL;
    }
    for (i = 0u; i < len;) {
        uint32_t w = 0u;
        uint8_t b[4];
        uint32_t at = offset + i;
        haac_err_t err = hal_nvm_read(nvm, s->copy, at / 4u, &w);
        if (err != HAAC_OK) {
            return err;
        }
        co_put_u32(b, w);
        for (; i < len && (offset + i) / 4u == at / 4u; i++) {
            buf[i] = b[(offset + i) % 4u];
        }
    }
    return HAAC_OK;
}

haac_err_t store_import_begin(store_import_t *im, const store_t *s, hal_nvm_t *nvm, uint32_t size)
{
    uint32_t capacity = hal_nvm_words(nvm);

    if (im == NULL || s == NULL || nvm == NULL) {
        return HAAC_EINVAL;
    }
    memset(im, 0, sizeof *im);
    if (size != 0xFFFFFFFFu && (size % 4u != 0u || size < 4u * (STORE_HEADER_WORDS + 1u))) {
        return HAAC_EINVAL;
    }
    if (size != 0xFFFFFFFFu && size / 4u > capacity) {
        return HAAC_EOVERFLOW;
    }
    im->size = size;
    im->copy = (s->valid && s->copy == 0u) ? 1u : 0u;
    im->seq = s->valid ? s->seq + 1u : 1u;
    if (!copy_blank(nvm, im->copy)) {
        haac_err_t err = hal_nvm_erase(nvm, im->copy);
        if (err != HAAC_OK) {
            return err;
        }
    }
    im->active = 1u;
    return HAAC_OK;
}

/* One whole word of the record: checked, programmed (the CRC kept). */
static haac_err_t import_word(store_import_t *im, hal_nvm_t *nvm, uint32_t w)
{
    uint32_t i = im->words;
    uint32_t out = w;
    haac_err_t err;

    if ((i == 0u && w != STORE_MAGIC) || (i == 1u && (w & VERSION_MASK) != (FORMAT_WORD & VERSION_MASK))) {
        return HAAC_EINVAL;
    }
    if (i == 3u) {
        if (w > hal_nvm_words(nvm) - STORE_HEADER_WORDS - 1u ||
            (im->size != 0xFFFFFFFFu && 4u * (STORE_HEADER_WORDS + w + 1u) != im->size)) {
            return HAAC_EINVAL;
        }
        im->length = w;
    }
    if (i > 3u && i > STORE_HEADER_WORDS + im->length) {
        return HAAC_EOVERFLOW;
    }
    im->words++;
    if (i >= STORE_HEADER_WORDS && i == STORE_HEADER_WORDS + im->length) {
        im->crc_rx = w; /* the record's CRC: programmed at the commit, recomputed */
        return HAAC_OK;
    }
    if (i == 2u) {
        out = im->seq; /* this drive's next record */
    }
    im->crc_in = crc_word(im->crc_in, w);
    im->crc_out = crc_word(im->crc_out, out);
    err = hal_nvm_program(nvm, im->copy, i, out);
    return err;
}

haac_err_t store_import_write(store_import_t *im, hal_nvm_t *nvm, uint32_t offset, const uint8_t *p, uint32_t len)
{
    uint32_t i;

    if (im == NULL || nvm == NULL || !im->active || offset != 4u * im->words + im->fill) {
        return HAAC_EINVAL;
    }
    for (i = 0u; i < len; i++) {
        im->word |= (uint32_t)p[i] << (8u * im->fill);
        if (++im->fill == 4u) {
            haac_err_t err = import_word(im, nvm, im->word);
            im->fill = 0u;
            im->word = 0u;
            if (err != HAAC_OK) {
                im->active = 0u;
                return err;
            }
        }
    }
    return HAAC_OK;
}

haac_err_t store_import_end(store_import_t *im, store_t *s, hal_nvm_t *nvm, int complete)
{
    uint32_t seq = 0u;
    uint32_t words = 0u;
    uint8_t flags = 0u;
    uint8_t sets = 0u;
    haac_err_t err;
    int active;

    if (im == NULL || s == NULL || nvm == NULL) {
        return HAAC_EINVAL;
    }
    active = im->active;
    im->active = 0u;
    if (!complete || !active) {
        return HAAC_OK; /* dropped: the copy stays uncommitted */
    }
    if (im->fill != 0u || im->words < STORE_HEADER_WORDS + 1u || im->words != STORE_HEADER_WORDS + im->length + 1u ||
        im->crc_rx != im->crc_in) {
        return HAAC_EPROTO;
    }
    err = hal_nvm_flush(nvm, im->copy);
    if (err == HAAC_OK) {
        err = hal_nvm_program(nvm, im->copy, STORE_HEADER_WORDS + im->length, im->crc_out); /* the commit */
    }
    if (err == HAAC_OK) {
        err = hal_nvm_flush(nvm, im->copy);
    }
    if (err != HAAC_OK) {
        return err;
    }
    if (check_copy(nvm, im->copy, &seq, &flags, &words, &sets, &err) != COPY_VALID || seq != im->seq) {
        return HAAC_EIO;
    }
    s->valid = 1u;
    s->copy = im->copy;
    s->seq = seq;
    s->flags = flags;
    s->words = words;
    s->sets = sets;
    return HAAC_OK;
}
