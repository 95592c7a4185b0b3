/*
 * co_od.c - object dictionary lookup and typed access (see co_od.h).
 */
#include <stddef.h>
#include <string.h>
#include "co_od.h"

static uint32_t key_of(uint16_t index, uint8_t sub) { return ((uint32_t)index << 8) | sub; }

const co_od_entry_t *co_od_find(const co_od_def_t *def, uint16_t index, uint8_t sub, uint32_t *abort)
{
    uint32_t key = key_of(index, sub);
    uint32_t lo = 0;
    uint32_t hi;

    if (abort != NULL) {
        *abort = CO_ABORT_NO_OBJECT;
    }
    if (def == NULL) {
        return NULL;
    }
    hi = def->count;
    while (lo < hi) { /* the first entry with a key >= key */
        uint32_t mid = lo + (hi - lo) / 2u;
        if (key_of(def->entries[mid].index, def->entries[mid].sub) < key) {
            lo = mid + 1u;
        } else {
            hi = mid;
        }
    }
    if (lo < def->count && def->entries[lo].index == index) {
        if (def->entries[lo].sub == sub) {
            return &def->entries[lo];
        }
        if (abort != NULL) {
            *abort = CO_ABORT_NO_SUB;
        }
    } else if (lo > 0u && def->entries[lo - 1u].index == index && abort != NULL) {
        *abort = CO_ABORT_NO_SUB;
    }
    return NULL;
}

int co_od_is_string(const co_od_entry_t *e)
{
    return e->type == CO_VISIBLE_STRING || e->type == CO_OCTET_STRING;
}

uint8_t co_od_storage_size(const co_od_entry_t *e)
{
    if (e->type == CO_INTEGER24 || e->type == CO_UNSIGNED24) {
        return 4u;
    }
    return e->size;
}

static const uint8_t *where_const(const co_od_t *od, const co_od_entry_t *e)
{
    if (e->loc == CO_LOC_RAM) {
        return (const uint8_t *)od->ram + e->offset;
    }
    return (const uint8_t *)od->def->rom + e->offset;
}

/* The storage as an unsigned value of its C width (1, 2 or 4 bytes). */
static uint32_t load_storage(const uint8_t *p, uint8_t width)
{
    if (width == 1u) {
        return *p;
    }
    if (width == 2u) {
        uint16_t v;
        memcpy(&v, p, sizeof v);
        return v;
    }
    {
        uint32_t v;
        memcpy(&v, p, sizeof v);
        return v;
    }
}

static void store_storage(uint8_t *p, uint8_t width, uint32_t v)
{
    if (width == 1u) {
        *p = (uint8_t)v;
    } else if (width == 2u) {
        uint16_t w = (uint16_t)v;
        memcpy(p, &w, sizeof w);
    } else {
        memcpy(p, &v, sizeof v);
    }
}

uint8_t co_od_get(const co_od_t *od, const co_od_entry_t *e, uint8_t *buf)
{
    uint32_t v;
    uint8_t i;

    if (e->loc == CO_LOC_APP) {
        return 0u;
    }
    if (e->loc == CO_LOC_INLINE) {
        v = e->offset;
    } else if (co_od_is_string(e)) {
        const uint8_t *p = where_const(od, e);
        uint8_t n = 0u;
        while (n < e->size && (e->type == CO_OCTET_STRING || p[n] != 0u)) {
            n++;
        }
        memcpy(buf, p, n);
        return n;
    } else {
        v = load_storage(where_const(od, e), co_od_storage_size(e));
    }
    for (i = 0u; i < e->size && i < 4u; i++) {
        buf[i] = (uint8_t)(v >> (8u * i));
    }
    return e->size;
}

void co_od_put(const co_od_t *od, const co_od_entry_t *e, const uint8_t *buf, uint8_t len)
{
    uint8_t *p;
    uint32_t v = 0u;
    uint8_t i;

    if (e->loc != CO_LOC_RAM) {
        return;
    }
    p = (uint8_t *)od->ram + e->offset;
    if (co_od_is_string(e)) {
        uint8_t n = len < e->size ? len : e->size;
        memset(p, 0, e->size);
        memcpy(p, buf, n);
        return;
    }
    if (len != e->size) {
        return;
    }
    for (i = 0u; i < len && i < 4u; i++) {
        v |= (uint32_t)buf[i] << (8u * i);
    }
    if (e->type == CO_INTEGER24 && (v & 0x00800000u) != 0u) {
        v |= 0xFF000000u; /* sign-extend into the 32-bit storage */
    }
    store_storage(p, co_od_storage_size(e), v);
}

/* The bus bytes as a signed 64-bit number of the entry's type. */
static int64_t value_of(const co_od_entry_t *e, const uint8_t *buf)
{
    uint32_t v = 0u;
    uint8_t i;

    for (i = 0u; i < e->size && i < 4u; i++) {
        v |= (uint32_t)buf[i] << (8u * i);
    }
    switch (e->type) {
    case CO_INTEGER8: return (int64_t)(int8_t)(uint8_t)v;
    case CO_INTEGER16: return (int64_t)(int16_t)(uint16_t)v;
    case CO_INTEGER24: return (int64_t)(int32_t)((v & 0x00800000u) != 0u ? (v | 0xFF000000u) : v);
    case CO_INTEGER32: return (int64_t)(int32_t)v;
    default: return (int64_t)v;
    }
}

uint32_t co_od_check(const co_od_def_t *def, const co_od_entry_t *e, const uint8_t *buf, uint8_t len)
{
    int64_t v;

    if (co_od_is_string(e)) {
        return len > e->size ? CO_ABORT_LEN_HIGH : CO_ABORT_NONE;
    }
    if (len != e->size) {
        return len > e->size ? CO_ABORT_LEN_HIGH : CO_ABORT_LEN_LOW;
    }
    if (e->type == CO_REAL32) {
        return CO_ABORT_NONE; /* the owner checks finiteness and range */
    }
    v = value_of(e, buf);
    if (e->type == CO_BOOLEAN && v > 1) {
        return CO_ABORT_VALUE;
    }
    if (e->limit != 0u) {
        const co_od_limit_t *l = &def->limits[e->limit];
        if (v > l->max) {
            return CO_ABORT_VALUE_HIGH;
        }
        if (v < l->min) {
            return CO_ABORT_VALUE_LOW;
        }
    }
    return CO_ABORT_NONE;
}

int64_t co_od_int(const co_od_t *od, const co_od_entry_t *e)
{
    uint8_t buf[4] = {0u, 0u, 0u, 0u};

    if (co_od_is_string(e) || e->loc == CO_LOC_APP) {
        return 0;
    }
    (void)co_od_get(od, e, buf);
    return value_of(e, buf);
}

uint32_t co_get_u32(const uint8_t *p)
{
    return (uint32_t)p[0] | ((uint32_t)p[1] << 8) | ((uint32_t)p[2] << 16) | ((uint32_t)p[3] << 24);
}

uint16_t co_get_u16(const uint8_t *p) { return (uint16_t)((uint16_t)p[0] | (uint16_t)((uint16_t)p[1] << 8)); }

void co_put_u32(uint8_t *p, uint32_t v)
{
    p[0] = (uint8_t)v;
    p[1] = (uint8_t)(v >> 8);
    p[2] = (uint8_t)(v >> 16);
    p[3] = (uint8_t)(v >> 24);
}

void co_put_u16(uint8_t *p, uint16_t v)
{
    p[0] = (uint8_t)v;
    p[1] = (uint8_t)(v >> 8);
}
