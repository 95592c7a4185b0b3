/*
 * image.c - the signed image's checks (image.h). The hash is PyCryptodome's
 * SHA-256 (sha256_pkg.c), the signature check orlp's ed25519_verify (RFC
 * 8032), both packaged sources built from their sdists.
 */
#include <string.h>
#include "image.h"
#include "sha256.h"
#include "ed25519.h"

#define CHUNK_BYTES 256u

static uint32_t get_u32(const uint8_t *p)
{
    return (uint32_t)p[0] | ((uint32_t)p[1] << 8) | ((uint32_t)p[2] << 16) | ((uint32_t)p[3] << 24);
}

void image_header_decode(const uint8_t *raw, image_header_t *h)
{
    h->magic = get_u32(&raw[0]);
    h->format = (uint16_t)(raw[4] | (raw[5] << 8));
    h->header_bytes = (uint16_t)(raw[6] | (raw[7] << 8));
    h->image_bytes = get_u32(&raw[8]);
    h->board_id = get_u32(&raw[12]);
    h->version = get_u32(&raw[16]);
    h->param_layout = get_u32(&raw[20]);
    h->flags = get_u32(&raw[24]);
    h->load_address = get_u32(&raw[28]);
    memcpy(h->build_id, &raw[32], IMAGE_BUILD_ID_BYTES);
}

image_result_t image_header_check(const image_header_t *h, uint32_t slot_bytes, uint32_t board_id,
                                  uint32_t load_address)
{
    if (h->magic != IMAGE_MAGIC || h->format != IMAGE_FORMAT || h->header_bytes != IMAGE_HEADER_BYTES ||
        h->image_bytes == 0u || slot_bytes < IMAGE_CODE_OFFSET + IMAGE_TRAILER_BYTES ||
        h->image_bytes > slot_bytes - IMAGE_CODE_OFFSET - IMAGE_TRAILER_BYTES || (h->image_bytes & 3u) != 0u) {
        return IMAGE_BAD_HEADER;
    }
    if (h->board_id != board_id) {
        return IMAGE_BAD_BOARD;
    }
    if (load_address != 0u && h->load_address != load_address) {
        return IMAGE_BAD_SLOT;
    }
    return IMAGE_OK;
}

int image_signature_ok(const uint8_t *hash, const uint8_t *sig, const uint8_t *key)
{
    uint8_t msg[IMAGE_SIG_TAG_BYTES + IMAGE_HASH_BYTES];

    memcpy(msg, IMAGE_SIG_TAG, IMAGE_SIG_TAG_BYTES);
    memcpy(&msg[IMAGE_SIG_TAG_BYTES], hash, IMAGE_HASH_BYTES);
    return ed25519_verify(sig, msg, sizeof msg, key) == 1;
}

/* SHA-256 of n bytes of slot from off, continuing the running hash. */
static haac_err_t hash_range(hal_slots_t *s, uint8_t slot, uint32_t off, uint32_t n)
{
    uint8_t buf[CHUNK_BYTES];

    while (n > 0u) {
        uint32_t k = n < CHUNK_BYTES ? n : CHUNK_BYTES;
        haac_err_t err = hal_slot_read(s, slot, off, buf, k);
        if (err != HAAC_OK) {
            return err;
        }
        haac_sha256_update(buf, k);
        off += k;
        n -= k;
    }
    return HAAC_OK;
}

image_result_t image_verify_slot(hal_slots_t *s, uint8_t slot, uint32_t board_id, uint32_t load_address,
                                 const uint8_t *key, image_header_t *h, uint8_t *digest)
{
    uint8_t raw[IMAGE_HEADER_BYTES];
    uint8_t trailer[IMAGE_TRAILER_BYTES];
    uint8_t hash[IMAGE_HASH_BYTES];
    uint32_t slot_bytes = hal_slot_size(s, slot);
    image_result_t r;
    haac_err_t err;

    if (hal_slot_read(s, slot, 0u, raw, sizeof raw) != HAAC_OK) {
        return IMAGE_TRUNCATED;
    }
    image_header_decode(raw, h);
    r = image_header_check(h, slot_bytes, board_id, load_address);
    if (r != IMAGE_OK) {
        return r;
    }
    if (hal_slot_read(s, slot, IMAGE_CODE_OFFSET + h->image_bytes, trailer, sizeof trailer) != HAAC_OK) {
        return IMAGE_TRUNCATED;
    }
    if (haac_sha256_begin() != HAAC_OK) {
        return IMAGE_BAD_HASH;
    }
    haac_sha256_update(raw, sizeof raw);
    err = hash_range(s, slot, IMAGE_CODE_OFFSET, h->image_bytes);
    haac_sha256_end(hash);
    if (err != HAAC_OK) {
        return IMAGE_TRUNCATED;
    }
    if (digest != NULL) {
        memcpy(digest, hash, IMAGE_HASH_BYTES);
    }
    if (memcmp(hash, trailer, IMAGE_HASH_BYTES) != 0) {
        return IMAGE_BAD_HASH;
    }
    if (!image_signature_ok(hash, &trailer[IMAGE_HASH_BYTES], key)) {
        return IMAGE_BAD_SIGNATURE;
    }
    return IMAGE_OK;
}
