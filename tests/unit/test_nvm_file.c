/*
 * test_nvm_file.c - the Linux port's non-volatile memory (port/linux/
 * nvm_file.c) under the store: a new file is erased memory, programming
 * only clears bits, a record written to the file has the format of
 * store.h word for word (read back here from the bytes), survives closing
 * and reopening, and a damaged copy loses to the other.
 */
#define _DEFAULT_SOURCE
#include <fcntl.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>
#include "test_support.h"
#include "nvm_file.h"
#include "store.h"

static char path[64];
static hal_nvm_t nvm;
static co_node_t node;

static void app_send(void *user, const hal_can_frame_t *f) { (void)user; (void)f; }

static uint32_t app_read(void *user, const co_od_entry_t *e, uint8_t *buf, uint8_t *len)
{
    (void)user;
    memset(buf, 0, 4);
    *len = e->size;
    return 0;
}

static uint32_t app_write(void *user, const co_od_entry_t *e, const uint8_t *buf, uint8_t len)
{
    (void)user;
    (void)e;
    (void)buf;
    (void)len;
    return 0;
}

static const co_app_t app = {NULL, app_send, app_read, app_write, NULL, NULL};

static int setup(void **state)
{
    int fd;
    (void)state;
    strcpy(path, "/tmp/haac-nvm-XXXXXX");
    fd = mkstemp(path);
    if (fd < 0) {
        return -1;
    }
    close(fd);
    unlink(path); /* linux_nvm_open creates it */
    return 0;
}

static int teardown(void **state)
{
    (void)state;
    linux_nvm_close(&nvm);
    unlink(path);
    return 0;
}

static uint32_t file_word(uint8_t copy, uint32_t word)
{
    uint8_t b[4];
    int fd = open(path, O_RDONLY);
    assert_true(fd >= 0);
    assert_int_equal(pread(fd, b, 4, (off_t)((copy * NVM_FILE_WORDS + word) * 4u)), 4);
    close(fd);
    return (uint32_t)b[0] | ((uint32_t)b[1] << 8) | ((uint32_t)b[2] << 16) | ((uint32_t)b[3] << 24);
}

static void poke_word(uint8_t copy, uint32_t word, uint32_t v)
{
    uint8_t b[4] = {(uint8_t)v, (uint8_t)(v >> 8), (uint8_t)(v >> 16), (uint8_t)(v >> 24)};
    int fd = open(path, O_WRONLY);
    assert_true(fd >= 0);
    assert_int_equal(pwrite(fd, b, 4, (off_t)((copy * NVM_FILE_WORDS + word) * 4u)), 4);
    close(fd);
}

static store_t boot(void)
{
    store_t s;
    assert_int_equal(co_node_init(&node, 3, &app), HAAC_OK);
    assert_int_equal(store_scan(&s, &nvm), HAAC_OK);
    assert_int_equal(store_load(&s, &nvm, &node), HAAC_OK);
    return s;
}

static void test_new_file_is_erased_and_programming_clears_bits(void **state)
{
    struct stat st;
    uint32_t v;
    (void)state;
    assert_int_equal(linux_nvm_open(&nvm, path), HAAC_OK);
    assert_int_equal(stat(path, &st), 0);
    assert_int_equal(st.st_size, STORE_COPIES * NVM_FILE_WORDS * 4u);
    assert_int_equal(hal_nvm_words(&nvm), NVM_FILE_WORDS);
    assert_int_equal(file_word(0, 0), 0xFFFFFFFFu);
    assert_int_equal(file_word(1, NVM_FILE_WORDS - 1u), 0xFFFFFFFFu);
    assert_int_equal(hal_nvm_program(&nvm, 1, 5, 0x0000FFFFu), HAAC_OK);
    assert_int_equal(hal_nvm_program(&nvm, 1, 5, 0xFF00FF00u), HAAC_OK);
    assert_int_equal(hal_nvm_read(&nvm, 1, 5, &v), HAAC_OK);
    assert_int_equal(v, 0x0000FF00u);
    assert_int_equal(hal_nvm_program(&nvm, 2, 0, 0), HAAC_EINVAL);
    assert_int_equal(hal_nvm_program(&nvm, 0, NVM_FILE_WORDS, 0), HAAC_EINVAL);
    assert_int_equal(hal_nvm_erase(&nvm, 1), HAAC_OK);
    assert_int_equal(file_word(1, 5), 0xFFFFFFFFu);
}

static void test_record_in_the_file_has_the_store_format(void **state)
{
    store_t s;
    uint8_t bytes[4 * 1024];
    uint32_t i, L, crc;
    (void)state;
    assert_int_equal(linux_nvm_open(&nvm, path), HAAC_OK);
    s = boot();
    assert_int_equal(s.source, STORE_SRC_DEFAULTS);
    node.ram.hb_producer_ms = 250;
    memcpy(node.ram.label, "elbow", 6);
    assert_int_equal(store_save(&s, &nvm, &node, STORE_SET_ALL, 0), HAAC_OK);
    assert_int_equal(s.copy, 0);
    /* the words of store.h, read from the file's bytes */
    assert_int_equal(file_word(0, 0), STORE_MAGIC);
    assert_int_equal(file_word(0, 1) & 0xFFFFu, HAAC_OD_STORE_FORMAT);
    assert_int_equal(file_word(0, 2), s.seq);
    L = file_word(0, 3);
    assert_true(L > 0 && (L + STORE_HEADER_WORDS) * 4u <= sizeof bytes);
    for (i = 0; i < STORE_HEADER_WORDS + L; i++) {
        uint32_t w = file_word(0, i);
        bytes[4 * i] = (uint8_t)w;
        bytes[4 * i + 1] = (uint8_t)(w >> 8);
        bytes[4 * i + 2] = (uint8_t)(w >> 16);
        bytes[4 * i + 3] = (uint8_t)(w >> 24);
    }
    crc = store_crc32(0, bytes, 4u * (STORE_HEADER_WORDS + L));
    assert_int_equal(file_word(0, STORE_HEADER_WORDS + L), crc);
    assert_int_equal(file_word(1, 0), 0xFFFFFFFFu); /* the other copy untouched */
    /* closed and opened again (a restarted process): the values are back */
    linux_nvm_close(&nvm);
    assert_int_equal(linux_nvm_open(&nvm, path), HAAC_OK);
    s = boot();
    assert_int_equal(s.source, STORE_SRC_COPY_A);
    assert_int_equal(node.ram.hb_producer_ms, 250);
    assert_memory_equal(node.ram.label, "elbow", 6);
}

static void test_a_damaged_copy_loses_to_the_other(void **state)
{
    store_t s;
    uint32_t L;
    (void)state;
    assert_int_equal(linux_nvm_open(&nvm, path), HAAC_OK);
    s = boot();
    node.ram.hb_producer_ms = 111;
    assert_int_equal(store_save(&s, &nvm, &node, STORE_SET_ALL, 0), HAAC_OK);
    node.ram.hb_producer_ms = 222;
    assert_int_equal(store_save(&s, &nvm, &node, STORE_SET_ALL, 0), HAAC_OK);
    assert_int_equal(s.copy, 1);
    /* a process killed while writing copy B's CRC: the word half written */
    L = file_word(1, 3);
    poke_word(1, STORE_HEADER_WORDS + L, file_word(1, STORE_HEADER_WORDS + L) | 0x00FF0000u);
    linux_nvm_close(&nvm);
    assert_int_equal(linux_nvm_open(&nvm, path), HAAC_OK);
    s = boot();
    assert_int_equal(s.source, STORE_SRC_COPY_A);
    assert_int_equal(node.ram.hb_producer_ms, 111);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup_teardown(test_new_file_is_erased_and_programming_clears_bits, setup, teardown),
        cmocka_unit_test_setup_teardown(test_record_in_the_file_has_the_store_format, setup, teardown),
        cmocka_unit_test_setup_teardown(test_a_damaged_copy_loses_to_the_other, setup, teardown),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
