/*
 * test_boot.c - the update's verification code and boot decision
 * (firmware/boot): SHA-256 against FIPS 180-2's examples, Ed25519 verify
 * against RFC 8032's test vectors (typed in: they are facts), the image
 * checks and the boot decision on two slots in memory, with a power cut at
 * every program of the decision and of the confirm.
 */
#include <string.h>
#include "test_support.h"
#include "boot.h"
#include "image.h"
#include "sha256.h"
#include "ed25519.h"

/* ---- two slots in memory, NOR rules, a cut after n programs ---- */
#define SLOT_BYTES 0x4000u
#define SECTOR_BYTES 0x1000u
#define BOARD 0x04050001u

struct hal_slots {
    uint8_t mem[HAL_SLOTS][SLOT_BYTES];
    long cut_after; /* programs left before the power fails; -1: never */
    int off;        /* the power failed: every operation refused */
    uint32_t programs;
};

static struct hal_slots slots;

uint32_t hal_slot_size(hal_slots_t *s, uint8_t slot)
{
    (void)s;
    return slot < HAL_SLOTS ? SLOT_BYTES : 0u;
}

haac_err_t hal_slot_read(hal_slots_t *s, uint8_t slot, uint32_t off, void *buf, uint32_t n)
{
    if (slot >= HAL_SLOTS || off > SLOT_BYTES || n > SLOT_BYTES - off) {
        return HAAC_EINVAL;
    }
    memcpy(buf, &s->mem[slot][off], n);
    return HAAC_OK;
}

haac_err_t hal_slot_program(hal_slots_t *s, uint8_t slot, uint32_t off, uint32_t value)
{
    uint32_t w;

    if (slot >= HAL_SLOTS || off > SLOT_BYTES - 4u || (off & 3u) != 0u) {
        return HAAC_EINVAL;
    }
    if (s->off) {
        return HAAC_EIO;
    }
    if (s->cut_after == 0) {
        /* the cut one: half of its bits */
        memcpy(&w, &s->mem[slot][off], 4u);
        w &= value | 0xFFFF0000u;
        memcpy(&s->mem[slot][off], &w, 4u);
        s->off = 1;
        return HAAC_EIO;
    }
    if (s->cut_after > 0) {
        s->cut_after--;
    }
    memcpy(&w, &s->mem[slot][off], 4u);
    w &= value;
    memcpy(&s->mem[slot][off], &w, 4u);
    s->programs++;
    return HAAC_OK;
}

haac_err_t hal_slot_erase(hal_slots_t *s, uint8_t slot, uint32_t off, uint32_t *end)
{
    uint32_t start = off / SECTOR_BYTES * SECTOR_BYTES;

    if (slot >= HAL_SLOTS || off >= SLOT_BYTES) {
        return HAAC_EINVAL;
    }
    memset(&s->mem[slot][start], 0xFF, SECTOR_BYTES);
    *end = start + SECTOR_BYTES;
    return HAAC_OK;
}

static void power_on(void)
{
    slots.off = 0;
    slots.cut_after = -1;
}

/* ---- a test key (orlp's keypair from a fixed seed) and images signed with it ---- */
static uint8_t pub[32];
static uint8_t priv[64];
static const uint32_t load[HAL_SLOTS] = {0x08010200u, 0x08080200u};

static void put_u32(uint8_t *p, uint32_t v)
{
    p[0] = (uint8_t)v;
    p[1] = (uint8_t)(v >> 8);
    p[2] = (uint8_t)(v >> 16);
    p[3] = (uint8_t)(v >> 24);
}

/* A signed image of version into slot (erased first), installed unless not. */
static void write_image(uint8_t slot, uint32_t version, uint32_t flags, uint32_t board, int install)
{
    uint8_t *m = slots.mem[slot];
    uint32_t code = 1024u;
    uint8_t hash[32];
    uint8_t msg[40];
    uint32_t i;

    memset(m, 0xFF, SLOT_BYTES);
    memset(m, 0, IMAGE_HEADER_BYTES);
    put_u32(&m[0], IMAGE_MAGIC);
    m[4] = IMAGE_FORMAT;
    m[6] = (uint8_t)IMAGE_HEADER_BYTES;
    m[7] = (uint8_t)(IMAGE_HEADER_BYTES >> 8);
    put_u32(&m[8], code);
    put_u32(&m[12], board);
    put_u32(&m[16], version);
    put_u32(&m[20], 0xD7u);
    put_u32(&m[24], flags);
    put_u32(&m[28], load[slot]);
    for (i = 0u; i < code; i++) {
        m[IMAGE_CODE_OFFSET + i] = (uint8_t)(i * 7u + version);
    }
    assert_int_equal(haac_sha256_begin(), HAAC_OK);
    haac_sha256_update(m, IMAGE_HEADER_BYTES);
    haac_sha256_update(&m[IMAGE_CODE_OFFSET], code);
    haac_sha256_end(hash);
    memcpy(&m[IMAGE_CODE_OFFSET + code], hash, 32u);
    memcpy(msg, IMAGE_SIG_TAG, 8u);
    memcpy(&msg[8], hash, 32u);
    ed25519_sign(&m[IMAGE_CODE_OFFSET + code + 32u], msg, sizeof msg, pub, priv);
    if (install) {
        assert_int_equal(boot_install(&slots, slot, 0), HAAC_OK);
    }
}

static int setup(void **state)
{
    static const uint8_t seed[32] = {1, 2, 3, 4, 5, 6, 7, 8, 9, 10};
    (void)state;
    ed25519_create_keypair(pub, priv, seed);
    memset(&slots, 0xFF, sizeof slots.mem);
    slots.programs = 0u;
    power_on();
    return 0;
}

static void unhex(const char *h, uint8_t *out, size_t n)
{
    size_t i;
    for (i = 0u; i < n; i++) {
        unsigned v = 0u;
        assert_int_equal(sscanf(&h[2u * i], "%2x", &v), 1);
        out[i] = (uint8_t)v;
    }
}

/* FIPS 180-2, appendix B.1 and B.2, and the empty message */
static void test_sha256_known_answers(void **state)
{
    static const struct {
        const char *msg;
        const char *digest;
    } v[] = {
        {"abc", "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad"},
        {"", "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855"},
        {"abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq",
         "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1"},
    };
    size_t i;
    (void)state;
    for (i = 0u; i < sizeof v / sizeof v[0]; i++) {
        uint8_t want[32];
        uint8_t got[32];
        unhex(v[i].digest, want, 32u);
        assert_int_equal(haac_sha256_begin(), HAAC_OK);
        assert_int_equal(haac_sha256_begin(), HAAC_EAGAIN); /* one at a time */
        haac_sha256_update((const uint8_t *)v[i].msg, (uint32_t)strlen(v[i].msg));
        haac_sha256_end(got);
        assert_memory_equal(got, want, 32u);
    }
}

/* RFC 8032 section 7.1, TEST 1, 2, 3 and TEST SHA(abc) */
static void test_ed25519_rfc8032_vectors(void **state)
{
    static const struct {
        const char *pub;
        const char *msg;
        const char *sig;
    } v[] = {
        {"d75a980182b10ab7d54bfed3c964073a0ee172f3daa62325af021a68f707511a", "",
         "e5564300c360ac729086e2cc806e828a84877f1eb8e5d974d873e065224901555fb8821590a33bacc61e39701cf9b46b"
         "d25bf5f0595bbe24655141438e7a100b"},
        {"3d4017c3e843895a92b70aa74d1b7ebc9c982ccf2ec4968cc0cd55f12af4660c", "72",
         "92a009a9f0d4cab8720e820b5f642540a2b27b5416503f8fb3762223ebdb69da085ac1e43e15996e458f3613d0f11d8c"
         "387b2eaeb4302aeeb00d291612bb0c00"},
        {"fc51cd8e6218a1a38da47ed00230f0580816ed13ba3303ac5deb911548908025", "af82",
         "6291d657deec24024827e69c3abe01a30ce548a284743a445e3680d7db5ac3ac18ff9b538d16f290ae67f760984dc659"
         "4a7c15e9716ed28dc027beceea1ec40a"},
        {"ec172b93ad5e563bf4932c70e1245034c35467ef2efd4d64ebf819683467e2bf",
         "ddaf35a193617abacc417349ae20413112e6fa4e89a97ea20a9eeee64b55d39a2192992a274fc1a836ba3c23a3feebbd"
         "454d4423643ce80e2a9ac94fa54ca49f",
         "dc2a4459e7369633a52b1bf277839a00201009a3efbf3ecb69bea2186c26b58909351fc9ac90b3ecfdfbc7c66431e030"
         "3dca179c138ac17ad9bef1177331a704"},
    };
    size_t i;
    (void)state;
    for (i = 0u; i < sizeof v / sizeof v[0]; i++) {
        uint8_t k[32];
        uint8_t m[64];
        uint8_t s[64];
        size_t n = strlen(v[i].msg) / 2u;
        unhex(v[i].pub, k, 32u);
        unhex(v[i].msg, m, n);
        unhex(v[i].sig, s, 64u);
        assert_int_equal(ed25519_verify(s, m, n, k), 1);
        s[i % 64u] ^= 0x10u; /* any changed bit fails */
        assert_int_equal(ed25519_verify(s, m, n, k), 0);
        s[i % 64u] ^= 0x10u;
        if (n > 0u) {
            m[0] ^= 1u;
            assert_int_equal(ed25519_verify(s, m, n, k), 0);
        }
    }
}

static void test_image_refusals(void **state)
{
    image_header_t h;
    (void)state;
    write_image(0, 0x01000000u, 0u, BOARD, 1);
    assert_int_equal(image_verify_slot(&slots, 0, BOARD, load[0], pub, &h, NULL), IMAGE_OK);
    assert_int_equal(image_verify_slot(&slots, 0, 0x02050001u, load[0], pub, &h, NULL), IMAGE_BAD_BOARD);
    assert_int_equal(image_verify_slot(&slots, 0, BOARD, load[1], pub, &h, NULL), IMAGE_BAD_SLOT);
    slots.mem[0][IMAGE_CODE_OFFSET + 100u] ^= 4u;
    assert_int_equal(image_verify_slot(&slots, 0, BOARD, load[0], pub, &h, NULL), IMAGE_BAD_HASH);
    slots.mem[0][IMAGE_CODE_OFFSET + 100u] ^= 4u;
    slots.mem[0][IMAGE_CODE_OFFSET + 1024u + 40u] ^= 1u; /* the signature */
    assert_int_equal(image_verify_slot(&slots, 0, BOARD, load[0], pub, &h, NULL), IMAGE_BAD_SIGNATURE);
    slots.mem[0][IMAGE_CODE_OFFSET + 1024u + 40u] ^= 1u;
    put_u32(&slots.mem[0][8], SLOT_BYTES); /* bigger than the slot */
    assert_int_equal(image_verify_slot(&slots, 0, BOARD, load[0], pub, &h, NULL), IMAGE_BAD_HEADER);
}

static void decide(boot_result_t *r, uint32_t cause)
{
    assert_int_equal(boot_decide(&slots, BOARD, load, pub, cause, r), HAAC_OK);
}

static void test_new_image_trial_confirm(void **state)
{
    boot_result_t r;
    (void)state;
    write_image(0, 0x01000000u, 0u, BOARD, 1);
    decide(&r, 0u);
    assert_int_equal(r.slot, 0);
    assert_int_equal(r.reason, BOOT_REASON_TRIAL);
    assert_int_equal(boot_confirm(&slots, 0), HAAC_OK);
    decide(&r, 0u);
    assert_int_equal(r.slot, 0);
    assert_int_equal(r.reason, BOOT_REASON_NONE);
    write_image(1, 0x01010000u, 0u, BOARD, 1); /* the update */
    decide(&r, 0u);
    assert_int_equal(r.slot, 1);
    assert_int_equal(r.trial, 1);
    assert_int_equal(boot_report(&slots, 1), BOOT_REASON_TRIAL);
    assert_int_equal(boot_confirm(&slots, 1), HAAC_OK);
    decide(&r, 0u);
    assert_int_equal(r.slot, 1);
    assert_int_equal(r.version, 0x01010000u);
    assert_int_equal(boot_report(&slots, 1), BOOT_REASON_NONE);
}

static void confirmed_a_pending_b(uint32_t b_version, uint32_t b_flags)
{
    write_image(0, 0x01000000u, 0u, BOARD, 1);
    assert_int_equal(boot_confirm(&slots, 0), HAAC_OK);
    write_image(1, b_version, b_flags, BOARD, 1);
}

static void test_unconfirmed_reverts_after_n_boots(void **state)
{
    boot_result_t r;
    uint32_t i;
    (void)state;
    confirmed_a_pending_b(0x01010000u, 0u);
    for (i = 0u; i < BOOT_TRIALS; i++) {
        decide(&r, 0u);
        assert_int_equal(r.slot, 1);
        assert_int_equal(r.reason, BOOT_REASON_TRIAL);
    }
    decide(&r, 0u);
    assert_int_equal(r.slot, 0);
    assert_int_equal(r.reason, BOOT_REASON_UNCONFIRMED);
    assert_int_equal(boot_report(&slots, 0), BOOT_REASON_UNCONFIRMED);
    decide(&r, 0u); /* and it stays so */
    assert_int_equal(r.slot, 0);
    assert_int_equal(r.reason, BOOT_REASON_UNCONFIRMED);
}

static void test_watchdog_or_fault_on_trial_reverts_at_once(void **state)
{
    boot_result_t r;
    (void)state;
    confirmed_a_pending_b(0x01010000u, 0u);
    decide(&r, BOOT_CAUSE_WATCHDOG); /* the watchdog of the old image's run: no trial yet, so it counts not */
    assert_int_equal(r.slot, 1);
    decide(&r, BOOT_CAUSE_WATCHDOG);
    assert_int_equal(r.slot, 0);
    assert_int_equal(r.reason, BOOT_REASON_WATCHDOG);
    confirmed_a_pending_b(0x01010000u, 0u);
    decide(&r, 0u);
    decide(&r, BOOT_CAUSE_FAULT);
    assert_int_equal(r.slot, 0);
    assert_int_equal(r.reason, BOOT_REASON_FAULT);
}

static void test_downgrade_refused_unless_allowed(void **state)
{
    boot_result_t r;
    (void)state;
    confirmed_a_pending_b(0x00090000u, 0u);
    decide(&r, 0u);
    assert_int_equal(r.slot, 0);
    assert_int_equal(r.reason, BOOT_REASON_DOWNGRADE);
    confirmed_a_pending_b(0x00090000u, IMAGE_FLAG_ALLOW_DOWNGRADE);
    decide(&r, 0u);
    assert_int_equal(r.slot, 1);
    confirmed_a_pending_b(0x00090000u, 0u);
    memset(&slots.mem[1][IMAGE_STATUS_OFFSET], 0xFF, 4u); /* install again, the command allowing it */
    assert_int_equal(boot_install(&slots, 1, 1), HAAC_OK);
    decide(&r, 0u);
    assert_int_equal(r.slot, 1);
}

static void test_bad_image_never_boots(void **state)
{
    boot_result_t r;
    (void)state;
    confirmed_a_pending_b(0x01010000u, 0u);
    slots.mem[1][IMAGE_CODE_OFFSET + 10u] ^= 1u;
    decide(&r, 0u);
    assert_int_equal(r.slot, 0);
    assert_int_equal(r.reason, BOOT_REASON_INVALID);
    assert_int_equal(r.verdict[1], IMAGE_BAD_HASH);
    write_image(0, 0x01000000u, 0u, 0x02050001u, 1); /* another board's, alone */
    memset(slots.mem[1], 0xFF, SLOT_BYTES);
    decide(&r, 0u);
    assert_int_equal(r.slot, BOOT_NONE);
    assert_int_equal(r.reason, BOOT_REASON_NO_IMAGE);
}

/* A power cut at every program of the boots of an update (the install word,
 * each trial, the confirm, the rejects): after each, a power-on boots a
 * valid image, and the sequence completes. */
static void test_power_cut_at_every_program(void **state)
{
    long cut;
    uint32_t cuts = 0u;
    (void)state;
    for (cut = 0;; cut++) {
        boot_result_t r;
        int done;
        uint32_t boots;
        confirmed_a_pending_b(0x01010000u, 0u);
        memset(&slots.mem[1][IMAGE_STATUS_OFFSET], 0xFF, IMAGE_HEADER_BYTES); /* not installed yet */
        slots.cut_after = cut;
        slots.programs = 0u;
        (void)boot_install(&slots, 1, 0);
        if (!slots.off) {
            (void)boot_decide(&slots, BOARD, load, pub, 0u, &r);
        }
        if (!slots.off && r.slot == 1u) {
            (void)boot_confirm(&slots, 1);
        }
        done = !slots.off;
        if (done) {
            break;
        }
        cuts++;
        power_on();
        for (boots = 0u; boots < 2u * BOOT_TRIALS; boots++) {
            decide(&r, 0u);
            assert_true(r.slot == 0u || r.slot == 1u);
            assert_int_equal(image_verify_slot(&slots, r.slot, BOARD, load[r.slot], pub, &(image_header_t){0}, NULL),
                             IMAGE_OK);
            if (r.slot == 1u) {
                assert_int_equal(boot_confirm(&slots, 1), HAAC_OK);
            }
        }
        decide(&r, 0u);
        /* the new image, once installed whole, ends confirmed; a cut install word leaves the old one */
        assert_true((r.slot == 1u && r.reason == BOOT_REASON_NONE) || (r.slot == 0u && cut == 0));
    }
    print_message("power cuts tried: %u, all booted a valid image\n", (unsigned)cuts);
    assert_true(cuts >= 3u);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_sha256_known_answers),
        cmocka_unit_test(test_ed25519_rfc8032_vectors),
        cmocka_unit_test_setup(test_image_refusals, setup),
        cmocka_unit_test_setup(test_new_image_trial_confirm, setup),
        cmocka_unit_test_setup(test_unconfirmed_reverts_after_n_boots, setup),
        cmocka_unit_test_setup(test_watchdog_or_fault_on_trial_reverts_at_once, setup),
        cmocka_unit_test_setup(test_downgrade_refused_unless_allowed, setup),
        cmocka_unit_test_setup(test_bad_image_never_boots, setup),
        cmocka_unit_test_setup(test_power_cut_at_every_program, setup),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
