/*
 * image.h - the signed firmware image (docs/update.md, "Image format").
 * In a slot, as on the bus and in a .himg file but for the status words:
 *
 *   slot + 0x000  header, 256 bytes (signed), little-endian:
 *       0  magic 0x474D4948 ("HIMG")     4  format version (u16), header size (u16)
 *       8  image size: bytes of the code from the vector table on (u32)
 *      12  board id (u32: chip << 16 | board)
 *      16  firmware version (u32: major << 24 | minor << 16 | patch)
 *      20  parameter layout id (u32: CTRL_PARAMS_LAYOUT_ID, the store's)
 *      24  flags (u32: IMAGE_FLAG_*)     28  load address: the vector table (u32)
 *      32  build id, 20 bytes (the commit)   52..255 zero
 *   slot + 0x100  the slot's status words, 256 bytes (boot.h; not signed)
 *   slot + 0x200  the image: vector table, code, .data's initial values
 *   then          trailer: SHA-256 of header || image (32), Ed25519
 *                 signature of IMAGE_SIG_TAG || that hash (64)
 *
 * The bytes sent (UpdateBegin's size) are header || image || trailer.
 */
#ifndef HAAC_IMAGE_H
#define HAAC_IMAGE_H

#include <stdint.h>
#include "haac_err.h"
#include "hal_slot.h"

#define IMAGE_MAGIC 0x474D4948u
#define IMAGE_FORMAT 1u
#define IMAGE_HEADER_BYTES 256u
#define IMAGE_STATUS_OFFSET 0x100u
#define IMAGE_CODE_OFFSET 0x200u
#define IMAGE_HASH_BYTES 32u
#define IMAGE_SIG_BYTES 64u
#define IMAGE_TRAILER_BYTES (IMAGE_HASH_BYTES + IMAGE_SIG_BYTES)
#define IMAGE_BUILD_ID_BYTES 20u
#define IMAGE_SIG_TAG "HAACIMG1" /* 8 bytes before the hash in the signed message */
#define IMAGE_SIG_TAG_BYTES 8u

#define IMAGE_FLAG_ALLOW_DOWNGRADE 1u

typedef struct {
    uint32_t magic;
    uint16_t format;
    uint16_t header_bytes;
    uint32_t image_bytes;
    uint32_t board_id;
    uint32_t version;
    uint32_t param_layout;
    uint32_t flags;
    uint32_t load_address;
    uint8_t build_id[IMAGE_BUILD_ID_BYTES];
} image_header_t;

/* Why an image is refused (UpdateAck's Reason, the boot report). */
typedef enum {
    IMAGE_OK = 0,
    IMAGE_BAD_HEADER = 1,    /* no magic, another format, sizes that do not fit the slot */
    IMAGE_BAD_BOARD = 2,     /* another board's image                                    */
    IMAGE_BAD_SLOT = 3,      /* linked for the other slot                                */
    IMAGE_TRUNCATED = 4,     /* fewer bytes than the header says                          */
    IMAGE_BAD_HASH = 5,      /* the bytes do not hash to the trailer's SHA-256           */
    IMAGE_BAD_SIGNATURE = 6, /* the signature is not the build key's                      */
    IMAGE_DOWNGRADE = 7      /* older than the confirmed image, no allow-downgrade        */
} image_result_t;

/* The header's fields from its 256 bytes (little-endian). */
void image_header_decode(const uint8_t *raw, image_header_t *h);

/* The header alone: magic, format, size within slot_bytes, board, load
 * address (0 skips the check). */
image_result_t image_header_check(const image_header_t *h, uint32_t slot_bytes, uint32_t board_id,
                                  uint32_t load_address);

/* The whole image in a slot: header, hash, signature with key (32 bytes).
 * *h: its header; digest (may be NULL): the SHA-256 computed. */
image_result_t image_verify_slot(hal_slots_t *s, uint8_t slot, uint32_t board_id, uint32_t load_address,
                                 const uint8_t *key, image_header_t *h, uint8_t *digest);

/* The signature alone: of IMAGE_SIG_TAG || hash, by key. 1 if valid. */
int image_signature_ok(const uint8_t *hash, const uint8_t *sig, const uint8_t *key);

/* The public key the build was given (UPDATE_KEY, docs/update.md). */
extern const uint8_t image_public_key[32];

#endif /* HAAC_IMAGE_H */
