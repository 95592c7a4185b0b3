/*
 * sha256.h - SHA-256 (FIPS 180-4) for the image checks: PyCryptodome's
 * implementation (src/SHA256.c of its sdist, fetched by mk/third-party.sh),
 * behind this interface. One hash at a time (its state lives in sha256.c:
 * no heap); haac_sha256_begin refuses a second while one runs.
 */
#ifndef HAAC_SHA256_H
#define HAAC_SHA256_H

#include <stdint.h>
#include "haac_err.h"

#define HAAC_SHA256_BYTES 32u

/* Start a hash. HAAC_OK, HAAC_EAGAIN (one is running). */
haac_err_t haac_sha256_begin(void);
void haac_sha256_update(const uint8_t *p, uint32_t n);
/* The digest of everything since begin; ends the hash. */
void haac_sha256_end(uint8_t out[HAAC_SHA256_BYTES]);

#endif /* HAAC_SHA256_H */
