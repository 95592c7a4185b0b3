/*
 * sha256_pkg.c - sha256.h on PyCryptodome's SHA256.c (the packaged source,
 * compiled here as it is). Its init allocates the state with calloc; that
 * one allocation is served from a static state, so the image has no heap.
 * Compiled without the project's warning set (third-party code).
 */
#include <stdlib.h>
#include <string.h>
#include <malloc.h>
#include <assert.h>
#include "sha256.h"

#define HAVE_STDINT_H 1
#define NO_CPYTHON_MODULE 1
#define HAVE_MEMALIGN 1 /* for common.h; its aligned allocator is not used */
void *haac_sha256_state_alloc(size_t n, size_t size);
void haac_sha256_state_free(void *p);
#define calloc haac_sha256_state_alloc
#define free haac_sha256_state_free
#include "SHA256.c"
#undef calloc
#undef free

static hash_state sha_state;
static hash_state *sha_running;
static int sha_taken;

void *haac_sha256_state_alloc(size_t n, size_t size)
{
    if (sha_taken || n * size > sizeof sha_state) {
        return NULL;
    }
    sha_taken = 1;
    memset(&sha_state, 0, sizeof sha_state);
    return &sha_state;
}

void haac_sha256_state_free(void *p)
{
    if (p == &sha_state) {
        sha_taken = 0;
    }
}

haac_err_t haac_sha256_begin(void)
{
    if (sha_running != NULL || SHA256_init(&sha_running) != 0) {
        return HAAC_EAGAIN;
    }
    return HAAC_OK;
}

void haac_sha256_update(const uint8_t *p, uint32_t n)
{
    if (sha_running != NULL && n > 0u) {
        (void)SHA256_update(sha_running, p, n);
    }
}

void haac_sha256_end(uint8_t out[HAAC_SHA256_BYTES])
{
    if (sha_running == NULL) {
        memset(out, 0, HAAC_SHA256_BYTES);
        return;
    }
    (void)SHA256_digest(sha_running, out, HAAC_SHA256_BYTES);
    (void)SHA256_destroy(sha_running);
    sha_running = NULL;
}
