/*
 * model_flash.c - the embedded flash and its interface (RM0090 section 3,
 * RM0033 section 2.3): the access control register (wait states, caches)
 * and the program/erase controller, for parameter storage.
 *
 * Memory: 1 MiB at 0x08000000 in sectors 0-3 of 16 KiB, 4 of 64 KiB, 5-11
 * of 128 KiB, erased (0xFF) at the bench's start; it keeps its contents
 * over resets and power cycles (flash is non-volatile). The image itself is
 * not loaded into it: the firmware runs from the PC's memory.
 * Controller: FLASH_CR locked after reset, unlocked by KEY1 then KEY2 in
 * FLASH_KEYR (a wrong key locks it until the next reset); sector erase
 * (SER, SNB, STRT) and mass erase (MER) set every byte to 0xFF after the
 * data sheet's typical times at x32 parallelism; programming (PG) writes a
 * byte, half-word or word as PSIZE says, and can only clear bits (a program
 * is an AND with the old contents); BSY while an operation runs, EOP at its
 * end (with EOPIE). Errors as the manual: PGSERR (a write to the flash with
 * PG clear, or PG with an erase bit), PGPERR (access size other than
 * PSIZE), PGAERR (address not aligned to the access size), and a write to
 * FLASH_CR while BSY is refused. Option bytes and read/write protection are
 * not modelled.
 */
#include <string.h>
#include "bench.h"
#include "models.h"

#define REG_BASE 0x40023C00u
#define KEY1 0x45670123u
#define KEY2 0xCDEF89ABu

#define CR_PG (1u << 0)
#define CR_SER (1u << 1)
#define CR_MER (1u << 2)
#define CR_STRT (1u << 16)
#define CR_EOPIE (1u << 24)
#define CR_LOCK (1u << 31)
#define SR_EOP (1u << 0)
#define SR_PGAERR (1u << 5)
#define SR_PGPERR (1u << 6)
#define SR_PGSERR (1u << 7)
#define SR_BSY (1u << 16)

typedef struct {
    uint32_t acr, cr, sr;
    int key_state; /* 0 none, 1 KEY1 seen, -1 locked until reset */
    bench_event_t ev_done;
    int op_sector;  /* sector being erased, -2 mass erase, -1 program */
    uint32_t prog_addr;
    uint32_t prog_value;
    uint32_t prog_bytes;
} flash_t;

static flash_t fl;
static uint8_t mem[FLASH_MODEL_SIZE];
/* the power-cut scenario (flash_model_cut): operations to go before the cut
 * (-1: none), then every operation is refused (the chip is off) */
static long cut_ops = -1;
static int cut_off;
static uint32_t cut_rng = 0x2545F491u;
static unsigned time_div = 1u;
static uint32_t erases[12];
static uint32_t ops_started;
static uint32_t programs_started;
static int (*cut_hook)(void *ctx, int erase);
static void *cut_hook_ctx;
static int mem_init;

int flash_sector_of(uint32_t addr, uint32_t *start, uint32_t *size)
{
    uint32_t off;
    int s;

    if (addr < FLASH_MODEL_BASE || addr - FLASH_MODEL_BASE >= FLASH_MODEL_SIZE) {
        return -1;
    }
    off = addr - FLASH_MODEL_BASE;
    if (off < 0x10000u) {
        s = (int)(off / 0x4000u);
        *start = FLASH_MODEL_BASE + (uint32_t)s * 0x4000u;
        *size = 0x4000u;
    } else if (off < 0x20000u) {
        s = 4;
        *start = FLASH_MODEL_BASE + 0x10000u;
        *size = 0x10000u;
    } else {
        s = 5 + (int)((off - 0x20000u) / 0x20000u);
        *start = FLASH_MODEL_BASE + 0x20000u + (uint32_t)(s - 5) * 0x20000u;
        *size = 0x20000u;
    }
    return s;
}

const uint8_t *flash_contents(void) { return mem; }
uint32_t flash_erase_count(int sector) { return sector >= 0 && sector < 12 ? erases[sector] : 0u; }
uint32_t flash_latency(void);
uint32_t flash_latency(void) { return fl.acr & 7u; }

static void update_irq(void)
{
    bench_irq_line(4u, (fl.cr & CR_EOPIE) && (fl.sr & SR_EOP)); /* FLASH global interrupt */
}

static void op_done(void *ctx)
{
    uint32_t start;
    uint32_t size;

    (void)ctx;
    if (cut_hook != NULL && cut_ops < 0 && !cut_off && cut_hook(cut_hook_ctx, fl.op_sector >= 0)) {
        cut_ops = 0;
        cut_rng ^= ops_started * 2654435761u; /* each cut its own part done */
    }
    if (cut_ops == 0) { /* the power goes during this operation: part of it is done */
        uint32_t i, keep;
        cut_rng = cut_rng * 1664525u + 1013904223u;
        keep = cut_rng;
        cut_ops = -1;
        cut_off = 1;
        if (fl.op_sector >= 0) {
            uint32_t start = 0u, size = 0u;
            static const uint32_t first_cut[12] = {0x0u, 0x4000u, 0x8000u, 0xC000u, 0x10000u, 0x20000u,
                                                   0x40000u, 0x60000u, 0x80000u, 0xA0000u, 0xC0000u, 0xE0000u};
            (void)flash_sector_of(FLASH_MODEL_BASE + first_cut[fl.op_sector], &start, &size);
            memset(&mem[start - FLASH_MODEL_BASE], 0xFF, keep % size); /* erased part-way */
        } else if (fl.op_sector == -1) {
            for (i = 0; i < fl.prog_bytes; i++) { /* some of the bits programmed */
                mem[fl.prog_addr - FLASH_MODEL_BASE + i] &= (uint8_t)((fl.prog_value | keep) >> (8u * i));
            }
        }
        fl.sr &= ~SR_BSY;
        fl.sr |= SR_PGSERR;
        fl.cr &= ~CR_STRT;
        update_irq();
        return;
    }
    if (cut_ops > 0) {
        cut_ops--;
    }
    if (fl.op_sector == -2) {
        memset(mem, 0xFF, sizeof mem);
        memset(erases, 0, sizeof erases);
    } else if (fl.op_sector >= 0) {
        static const uint32_t first[12] = {0x0u, 0x4000u, 0x8000u, 0xC000u, 0x10000u, 0x20000u,
                                           0x40000u, 0x60000u, 0x80000u, 0xA0000u, 0xC0000u, 0xE0000u};
        start = 0u;
        size = 0u;
        (void)flash_sector_of(FLASH_MODEL_BASE + first[fl.op_sector], &start, &size);
        memset(&mem[start - FLASH_MODEL_BASE], 0xFF, size);
        erases[fl.op_sector]++;
    } else {
        uint32_t i;
        for (i = 0; i < fl.prog_bytes; i++) {
            mem[fl.prog_addr - FLASH_MODEL_BASE + i] &= (uint8_t)(fl.prog_value >> (8u * i));
        }
    }
    fl.sr &= ~SR_BSY;
    fl.sr |= SR_EOP;
    fl.cr &= ~CR_STRT;
    update_irq();
}

static void start_erase(void)
{
    bench_ns_t t;
    uint32_t snb = (fl.cr >> 3) & 0xFu;

    if (fl.cr & CR_MER) {
        fl.op_sector = -2;
        t = BENCH_S(8); /* mass erase, x32: 8 s typical */
    } else {
        if (snb > 11u) {
            fl.sr |= SR_PGSERR;
            fl.cr &= ~CR_STRT;
            return;
        }
        fl.op_sector = (int)snb;
        t = snb < 4u ? BENCH_MS(250) : (snb == 4u ? BENCH_MS(550) : BENCH_MS(1000));
    }
    if (cut_off) {
        fl.sr |= SR_PGSERR;
        fl.cr &= ~CR_STRT;
        return;
    }
    fl.sr |= SR_BSY;
    ops_started++;
    bench_schedule(&fl.ev_done, bench_now() + t / time_div);
}

static uint32_t regs_read(void *m, uint32_t off)
{
    (void)m;
    switch (off) {
    case 0x00u: return fl.acr;
    case 0x0Cu: return fl.sr;
    case 0x10u: return fl.cr;
    case 0x14u: return 0x0FFFAAEDu; /* OPTCR reset value */
    default: return 0u;             /* KEYR, OPTKEYR read 0 */
    }
}

static void regs_write(void *m, uint32_t off, uint32_t v, uint32_t bytes)
{
    (void)m;
    (void)bytes;
    switch (off) {
    case 0x00u: fl.acr = v & 0x1F07u; break;
    case 0x04u: /* KEYR */
        if (fl.key_state == 0 && v == KEY1) {
            fl.key_state = 1;
        } else if (fl.key_state == 1 && v == KEY2) {
            fl.key_state = 0;
            fl.cr &= ~CR_LOCK;
        } else {
            fl.key_state = -1; /* a wrong sequence locks FLASH_CR until the next reset */
            bench_violation("flash: wrong unlock sequence (FLASH_CR locked until reset)");
        }
        break;
    case 0x0Cu: fl.sr &= ~(v & 0xF3u); update_irq(); break; /* rc_w1 */
    case 0x10u:
        if (fl.sr & SR_BSY) {
            bench_violation("flash: FLASH_CR written while BSY");
            break;
        }
        if (fl.cr & CR_LOCK) {
            if (v & CR_LOCK) break;
            bench_violation("flash: FLASH_CR written while locked");
            break;
        }
        fl.cr = v & 0x8301037Fu;
        if ((fl.cr & CR_PG) && (fl.cr & (CR_SER | CR_MER))) {
            fl.sr |= SR_PGSERR;
        } else if ((fl.cr & CR_STRT) && (fl.cr & (CR_SER | CR_MER))) {
            start_erase();
        }
        update_irq();
        break;
    default: break;
    }
}

static uint32_t mem_read(void *m, uint32_t off)
{
    uint32_t v;

    (void)m;
    if (fl.sr & SR_BSY) {
        /* the bus stalls until the operation ends; the model does not stall
         * the core: a read during an erase is flagged */
        bench_violation("flash: read while BSY (would stall the core for the erase)");
    }
    memcpy(&v, &mem[off & ~3u], 4);
    return v;
}

static void mem_write(void *m, uint32_t off, uint32_t v, uint32_t bytes)
{
    uint32_t psize = 1u << ((fl.cr >> 8) & 3u);

    (void)m;
    if (!(fl.cr & CR_PG) || (fl.cr & CR_LOCK) || (fl.cr & (CR_SER | CR_MER)) || (fl.sr & SR_BSY)) {
        fl.sr |= SR_PGSERR;
        return;
    }
    if (bytes != psize) {
        fl.sr |= SR_PGPERR;
        return;
    }
    if ((off % bytes) != 0u) {
        fl.sr |= SR_PGAERR;
        return;
    }
    if (cut_off) {
        fl.sr |= SR_PGSERR;
        return;
    }
    fl.op_sector = -1;
    fl.prog_addr = FLASH_MODEL_BASE + off;
    fl.prog_value = bytes == 4u ? v : (v >> (8u * (off & 3u)));
    fl.prog_bytes = bytes;
    fl.sr |= SR_BSY;
    ops_started++;
    programs_started++;
    bench_schedule(&fl.ev_done, bench_now() + BENCH_US(16)); /* word program, x32: 16 us typical */
}

void flash_model_cut(long ops, unsigned erase_time_div)
{
    cut_ops = ops;
    cut_off = 0;
    time_div = erase_time_div != 0u ? erase_time_div : 1u;
}

int flash_model_cut_done(void) { return cut_off; }
void flash_model_cut_hook(int (*hook)(void *ctx, int erase), void *ctx)
{
    cut_hook = hook;
    cut_hook_ctx = ctx;
}
uint32_t flash_model_ops(void) { return ops_started; }
uint32_t flash_model_programs(void) { return programs_started; }
void flash_model_save(uint8_t *buf) { memcpy(buf, mem, sizeof mem); }
void flash_model_load(const uint8_t *buf) { memcpy(mem, buf, sizeof mem); }

void flash_model_reset(void);
void flash_model_reset(void)
{
    bench_cancel(&fl.ev_done);
    memset(&fl, 0, sizeof fl);
    bench_event_init(&fl.ev_done, op_done, NULL);
    fl.cr = CR_LOCK;
    if (!mem_init) {
        memset(mem, 0xFF, sizeof mem);
        mem_init = 1;
    }
}

void flash_model_map(void);
void flash_model_map(void)
{
    static const bench_region_t r = {"FLASH interface", REG_BASE, 0x400u, NULL, regs_read, regs_write};
    static const bench_region_t a = {"flash memory", FLASH_MODEL_BASE, FLASH_MODEL_SIZE, NULL, mem_read, mem_write};
    bench_map(&r);
    bench_map(&a);
}
