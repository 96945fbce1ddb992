/*
 * cortexm_count.c - counts the Cortex-M4F instructions of the runtime's table
 * functions (README.md here; docs/RESULTS.md, "Policy table on the Cortex-M4F").
 *
 * Loads the harness image (build-target.sh: the runtime built for the Cortex-M4F
 * with the flags of scripts/arm-size.sh) into the Unicorn engine as a Cortex-M4,
 * maps the table at 0x60000000, and calls flock_table_open, flock_table_decide
 * and flock_table_action there directly, counting every instruction executed
 * (the callee's, libm's sinf/cosf/sqrtf/floorf included) and the deepest stack
 * pointer. Every emulated decision is checked against the host's runtime on the
 * same table. States: random leader/follower pairs (as benchmarks/table), random
 * flat indices (lookup only), and the table's costliest lookup
 * (flock_table_worst_lookup) through both paths.
 *
 * Usage: cortexm_count TARGET_ELF TABLE [--states N] [--seed S] [--count-open]
 *                      [--all-groups] [--check] [--cpi X] [--mhz F] [--follower]
 * --follower (an image of build-target.sh --follower, FOLLOWER_ELF in CMake): counts the
 * follower's follower_decide() per decision with drift feedback off, smoothed, AR(1) at leads 4 and 10 s, on
 * the same flight, each decision checked against the host's follower core.
 * --all-groups: also looks up the last state of every group of rows of every record
 * (codec 1: checkpoint groups), the costliest state of its group: their maximum is the
 * table's worst-case lookup.
 * --check: exit 1 unless every counted lookup stays within the documented bound
 * (docs/table-format.md, "Lookup cost"): flock_table_action <= BOUND_BASE + S (BOUND_PER_SYMBOL
 * + BOUND_PER_WORD ceil(n1 / 16)) instructions, S = the table's costliest lookup in symbols
 * (codec 2: decisions, <= B; codec 1: tokens), and flock_table_decide <= that + BOUND_DECIDE.
 * Exit 2 on a usage or setup error.
 */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <unicorn/unicorn.h>

#include "flock/host/parse.h"
#include "flock/table.h"
#include "flock/table_format.h"

#define FLASH_BASE 0x08000000u
#define FLASH_SIZE 0x00100000u
#define RAM_BASE 0x20000000u
#define RAM_SIZE 0x00020000u
#define TABLE_BASE 0x60000000u
#define STOP_ADDR (FLASH_BASE + FLASH_SIZE - 0x100u) /* return address of every call */

/* The documented bound (docs/table-format.md, "Lookup cost"). */
#define BOUND_BASE 400u
#define BOUND_PER_SYMBOL 64u
#define BOUND_PER_WORD 4u   /* per 16 values of a row (a packed row word of codec 2) */
#define BOUND_DECIDE 2500u  /* relative state, quantization, cost, rate limit */

typedef struct image {
    uint8_t *file;
    size_t size;
} image_t;

typedef struct emu {
    uc_engine *uc;
    uint64_t count;     /* instructions of the current call */
    uint32_t sp_min;    /* lowest stack pointer of the current call */
    uint32_t table, decision, aircraft, action; /* symbol addresses */
    uint32_t fn_open, fn_decide, fn_action;
} emu_t;

static void die(const char *what)
{
    fprintf(stderr, "cortexm_count: %s\n", what);
    exit(2);
}

/* An option's whole number in [lo, hi], else the one refusal line and exit 2 (docs/architecture.md). */
static int64_t whole_number(const char *option, const char *text, int64_t lo, int64_t hi)
{
    int64_t v = 0;
    const host_parse_status_t st = host_parse_int64(text, lo, hi, &v);
    if (st != HOST_PARSE_OK) exit(host_option_error("cortexm_count", option, text, st, (double)lo, (double)hi));
    return v;
}

static uint32_t le32(const uint8_t *p)
{
    return (uint32_t)p[0] | ((uint32_t)p[1] << 8) | ((uint32_t)p[2] << 16) | ((uint32_t)p[3] << 24);
}

static uint16_t le16(const uint8_t *p)
{
    return (uint16_t)(p[0] | (p[1] << 8));
}

static uint8_t *read_file(const char *path, size_t *size)
{
    FILE *f = fopen(path, "rb");
    uint8_t *buf;
    long n;
    if (f == NULL || fseek(f, 0, SEEK_END) != 0 || (n = ftell(f)) < 0 || fseek(f, 0, SEEK_SET) != 0) {
        fprintf(stderr, "cortexm_count: %s: cannot read\n", path);
        exit(2);
    }
    buf = malloc((size_t)n + 1u);
    if (buf == NULL || fread(buf, 1, (size_t)n, f) != (size_t)n) {
        die("read failed");
    }
    fclose(f);
    *size = (size_t)n;
    return buf;
}

/* The symbol table entry of a symbol of the ELF32 image (NULL if absent). */
static const uint8_t *elf_symbol_entry(const image_t *im, const char *name)
{
    const uint8_t *e = im->file;
    const uint32_t shoff = le32(e + 32);
    const uint16_t shentsize = le16(e + 46), shnum = le16(e + 48);
    uint16_t i;
    for (i = 0; i < shnum; i++) {
        const uint8_t *sh = e + shoff + (size_t)i * shentsize;
        if (le32(sh + 4) == 2u) { /* SHT_SYMTAB */
            const uint8_t *strsh = e + shoff + (size_t)le32(sh + 24) * shentsize;
            const char *strtab = (const char *)e + le32(strsh + 16);
            const uint32_t off = le32(sh + 16), size = le32(sh + 20), ent = le32(sh + 36);
            uint32_t k;
            for (k = 0; k + ent <= size; k += ent) {
                const uint8_t *sym = e + off + k;
                if (strcmp(strtab + le32(sym), name) == 0) {
                    return sym;
                }
            }
        }
    }
    return NULL;
}

/* The value of a symbol of the ELF32 image (0 if absent). */
static uint32_t elf_symbol(const image_t *im, const char *name)
{
    const uint8_t *sym = elf_symbol_entry(im, name);
    return sym != NULL ? le32(sym + 4) : 0u;
}

/* The size of a data symbol of the ELF32 image (0 if absent). */
static uint32_t elf_symbol_size(const image_t *im, const char *name)
{
    const uint8_t *sym = elf_symbol_entry(im, name);
    return sym != NULL ? le32(sym + 8) : 0u;
}

static void hook_code(uc_engine *uc, uint64_t address, uint32_t size, void *user)
{
    emu_t *m = user;
    uint32_t sp;
    (void)address;
    (void)size;
    m->count++;
    uc_reg_read(uc, UC_ARM_REG_SP, &sp);
    if (sp < m->sp_min) {
        m->sp_min = sp;
    }
}

static void check(uc_err err, const char *what)
{
    if (err != UC_ERR_OK) {
        fprintf(stderr, "cortexm_count: %s: %s\n", what, uc_strerror(err));
        exit(2);
    }
}

static void emu_setup(emu_t *m, const image_t *im, const uint8_t *table, size_t table_size)
{
    const uint8_t *e = im->file;
    const uint32_t phoff = le32(e + 28);
    const uint16_t phentsize = le16(e + 42), phnum = le16(e + 44);
    const uint32_t table_map = (uint32_t)((table_size + 0xFFFFu) & ~(size_t)0xFFFFu);
    uc_hook hook;
    uint32_t cpacr = 0x00F00000u; /* CP10, CP11: full access (the FPU on) */
    uint16_t i;
    if (im->size < 52 || memcmp(e, "\x7f" "ELF\x01\x01", 6) != 0 || le16(e + 18) != 40u) {
        die("not an ELF32 little-endian ARM image");
    }
    check(uc_open(UC_ARCH_ARM, UC_MODE_THUMB | UC_MODE_MCLASS, &m->uc), "uc_open");
    check(uc_ctl_set_cpu_model(m->uc, UC_CPU_ARM_CORTEX_M4), "cpu model");
    check(uc_mem_map(m->uc, FLASH_BASE, FLASH_SIZE, UC_PROT_READ | UC_PROT_EXEC), "map flash");
    check(uc_mem_map(m->uc, RAM_BASE, RAM_SIZE, UC_PROT_READ | UC_PROT_WRITE), "map ram");
    check(uc_mem_map(m->uc, TABLE_BASE, table_map, UC_PROT_READ), "map table");
    for (i = 0; i < phnum; i++) {
        const uint8_t *ph = e + phoff + (size_t)i * phentsize;
        if (le32(ph) == 1u && le32(ph + 16) > 0u) { /* PT_LOAD with bytes */
            check(uc_mem_write(m->uc, le32(ph + 8), e + le32(ph + 4), le32(ph + 16)), "load segment");
        }
    }
    check(uc_mem_write(m->uc, TABLE_BASE, table, table_size), "load table");
    (void)uc_reg_write(m->uc, UC_ARM_REG_C1_C0_2, &cpacr); /* the FPU on where the model needs it */
    check(uc_hook_add(m->uc, &hook, UC_HOOK_CODE, (void *)hook_code, m, 1, 0), "hook");
    m->table = elf_symbol(im, "flock_target_table");
    m->decision = elf_symbol(im, "flock_target_decision");
    m->aircraft = elf_symbol(im, "flock_target_aircraft");
    m->action = elf_symbol(im, "flock_target_action");
    m->fn_open = elf_symbol(im, "flock_table_open");
    m->fn_decide = elf_symbol(im, "flock_table_decide");
    m->fn_action = elf_symbol(im, "flock_table_action");
    if (!m->table || !m->decision || !m->aircraft || !m->action || !m->fn_open || !m->fn_decide || !m->fn_action) {
        die("harness symbols missing (build the image with build-target.sh)");
    }
}

/* Calls fn(r0, r1, r2, r3) with s0 = f in the emulator; returns r0; m->count, m->sp_min set. */
static int32_t emu_call(emu_t *m, uint32_t fn, uint32_t r0, uint32_t r1, uint32_t r2, uint32_t r3, float f)
{
    uint32_t sp = RAM_BASE + RAM_SIZE, lr = STOP_ADDR | 1u, s0, ret;
    int32_t r;
    memcpy(&s0, &f, sizeof s0);
    uc_reg_write(m->uc, UC_ARM_REG_R0, &r0);
    uc_reg_write(m->uc, UC_ARM_REG_R1, &r1);
    uc_reg_write(m->uc, UC_ARM_REG_R2, &r2);
    uc_reg_write(m->uc, UC_ARM_REG_R3, &r3);
    uc_reg_write(m->uc, UC_ARM_REG_S0, &s0);
    uc_reg_write(m->uc, UC_ARM_REG_SP, &sp);
    uc_reg_write(m->uc, UC_ARM_REG_LR, &lr);
    m->count = 0;
    m->sp_min = sp;
    check(uc_emu_start(m->uc, fn | 1u, STOP_ADDR, 0, 0), "emulation");
    uc_reg_read(m->uc, UC_ARM_REG_R0, &ret);
    memcpy(&r, &ret, sizeof r);
    return r;
}

static uint64_t rng_state = 0x9E3779B97F4A7C15ull;

static double uniform(double lo, double hi)
{
    rng_state ^= rng_state << 13;
    rng_state ^= rng_state >> 7;
    rng_state ^= rng_state << 17;
    return lo + (hi - lo) * (double)(rng_state >> 11) / 9007199254740992.0;
}

static int cmp_u64(const void *a, const void *b)
{
    const uint64_t x = *(const uint64_t *)a, y = *(const uint64_t *)b;
    return x < y ? -1 : x > y;
}

typedef struct summary {
    uint64_t median, p90, p99, max;
    double mean;
} summary_t;

static summary_t summarize(uint64_t *v, size_t n)
{
    summary_t s;
    double sum = 0.0;
    size_t i;
    qsort(v, n, sizeof *v, cmp_u64);
    for (i = 0; i < n; i++) {
        sum += (double)v[i];
    }
    s.median = v[n / 2];
    s.p90 = v[(size_t)(0.90 * (double)(n - 1))];
    s.p99 = v[(size_t)(0.99 * (double)(n - 1))];
    s.max = v[n - 1];
    s.mean = sum / (double)n;
    return s;
}

static double us_at(uint64_t instructions, double cpi, double mhz)
{
    return (double)instructions * cpi / mhz;
}

/* One decision in the emulator and on the host; returns its instruction count (exits on a mismatch). */
static uint64_t decide_both(emu_t *m, const flock_table_t *host, const flock_aircraft_t ac[2], float prev,
                            uint32_t *flat, uint32_t *stack)
{
    flock_decision_t dh, de;
    const int sh = flock_table_decide(host, &ac[0], &ac[1], prev, &dh);
    int se;
    int8_t a = 9;
    uc_mem_write(m->uc, m->aircraft, ac, 2 * sizeof ac[0]);
    se = emu_call(m, m->fn_decide, m->table, m->aircraft, m->aircraft + (uint32_t)sizeof ac[0], m->decision, prev);
    uc_mem_read(m->uc, m->decision, &de, sizeof de);
    /* The table part must agree exactly; the float path may differ in the last bit (newlib's vs the host's libm). */
    if ((se >= 0) != (sh >= 0) ||
        (se >= 0 && (flock_table_action(host, de.flat, &a) != FLOCK_OK || a != de.action))) {
        fprintf(stderr, "cortexm_count: emulated decision disagrees with the host's (status %d/%d, flat %u/%u)\n", se,
                sh, de.flat, dh.flat);
        exit(1);
    }
    *flat = se >= 0 ? de.flat : 0xFFFFFFFFu;
    *stack = RAM_BASE + RAM_SIZE - m->sp_min;
    return m->count;
}

/* One emulated lookup of flat, checked against the host's; returns its instruction count. */
static uint64_t action_both(emu_t *m, const flock_table_t *host, uint32_t flat, uint32_t *stack)
{
    int8_t a = 9, ah = 9;
    const int32_t st = emu_call(m, m->fn_action, m->table, flat, m->action, 0, 0.0f);
    uc_mem_read(m->uc, m->action, &a, 1);
    if (st != FLOCK_OK || flock_table_action(host, flat, &ah) != FLOCK_OK || a != ah) {
        fprintf(stderr, "cortexm_count: emulated lookup of flat %u disagrees with the host's\n", flat);
        exit(1);
    }
    *stack = RAM_BASE + RAM_SIZE - m->sp_min;
    return m->count;
}

/*
 * Looks up the last state of every group of rows of every record in use (the costliest state
 * of its group: a lookup decodes a prefix of what that one decodes); returns the most
 * instructions, its state in *flat, the number of groups in *groups.
 */
static uint64_t all_groups(emu_t *m, const flock_table_t *t, uint32_t *flat, uint32_t *groups, uint32_t *stack)
{
    const uint32_t n1 = t->grid.axis[FLOCK_Z1].count, n2 = t->grid.axis[FLOCK_Z2].count;
    uint32_t *slice_of = malloc((size_t)t->record_count * sizeof *slice_of);
    uint32_t s, u, rec, st;
    uint64_t best = 0;
    if (slice_of == NULL) {
        die("out of memory");
    }
    for (u = 0; u < t->record_count; u++) {
        slice_of[u] = UINT32_MAX;
    }
    for (s = t->slice_count; s-- > 0;) {
        flock_table_block_record(t, s, &rec);
        slice_of[rec] = s;
    }
    *groups = 0;
    for (u = 0; u < t->record_count; u++) {
        uint32_t first = 0, end = 0, dec = 0;
        while (end < n2 && slice_of[u] != UINT32_MAX) {
            uint32_t f;
            uint64_t c;
            flock_table_block_group(t, slice_of[u], end, &first, &end, &dec);
            f = slice_of[u] * t->slice_states + (end - 1u) * n1 + (n1 - 1u);
            c = action_both(m, t, f, &st);
            *stack = st > *stack ? st : *stack;
            (*groups)++;
            if (c > best) {
                best = c;
                *flat = f;
            }
        }
    }
    free(slice_of);
    return best;
}

typedef struct options {
    size_t states;
    int count_open, all_groups, check, follower;
    double cpi, mhz;
} options_t;

static void parse(int argc, char **argv, options_t *o)
{
    int i;
    o->states = 10000;
    o->count_open = o->all_groups = o->check = o->follower = 0;
    o->cpi = 1.5;
    o->mhz = 168.0;
    if (argc < 3) {
        die("usage: cortexm_count TARGET_ELF TABLE [--states N] [--seed S] [--count-open] [--all-groups] [--check] "
            "[--cpi X] [--mhz F] [--follower]");
    }
    for (i = 3; i < argc; i++) {
        const char *a = argv[i];
        const char *v = i + 1 < argc ? argv[i + 1] : NULL;
        if (strcmp(a, "--follower") == 0) {
            o->follower = 1;
            continue;
        }
        if (strcmp(a, "--count-open") == 0 || strcmp(a, "--all-groups") == 0 || strcmp(a, "--check") == 0) {
            *(a[2] == 'c' ? (a[3] == 'o' ? &o->count_open : &o->check) : &o->all_groups) = 1;
            continue;
        }
        if (v == NULL) {
            die("option without a value");
        }
        if (strcmp(a, "--states") == 0) {
            o->states = (size_t)whole_number(a, v, 1, INT32_MAX);
        } else if (strcmp(a, "--seed") == 0) {
            rng_state ^= (uint64_t)whole_number(a, v, 0, INT64_MAX) * 0x2545F4914F6CDD1Dull;
        } else if (strcmp(a, "--cpi") == 0 || strcmp(a, "--mhz") == 0) {
            double x = 0.0;
            const host_parse_status_t st = host_parse_double(v, 0.01, 1e6, &x);
            if (st != HOST_PARSE_OK) exit(host_option_error("cortexm_count", a, v, st, 0.01, 1e6));
            *(a[2] == 'c' ? &o->cpi : &o->mhz) = x;
        } else {
            die("unknown option");
        }
        i++;
    }
    if (o->states < 1) {
        die("--states must be >= 1");
    }
}

/* A random leader/follower pair and previous command, as benchmarks/table/table_size_latency.cpp draws them. */
static float random_pair(flock_aircraft_t ac[2])
{
    int k;
    ac[0].x_m = (float)uniform(-2000, 2000);
    ac[0].y_m = (float)uniform(-2000, 2000);
    for (k = 0; k < 2; k++) {
        if (k == 1) {
            ac[1].x_m = ac[0].x_m + (float)uniform(-320, 320);
            ac[1].y_m = ac[0].y_m + (float)uniform(-320, 320);
        }
        ac[k].heading_rad = (float)uniform(-3.14159, 3.14159);
        ac[k].roll_rad = (float)uniform(-0.61, 0.61);
        ac[k].airspeed_mps = 18.0f;
        ac[k].roll_cmd_rad = (float)uniform(-0.61, 0.61);
    }
    return fmaxf(-0.61f, fminf(0.61f, ac[1].roll_rad + 0.15f * (float)uniform(-0.61, 0.61)));
}

static void print_summary(const char *what, size_t n, uint64_t *v, double cpi, double mhz)
{
    const summary_t d = summarize(v, n);
    printf("  %s: median %llu, p90 %llu, p99 %llu, max %llu instructions (mean %.0f)\n"
           "      = median %.1f us, p99 %.1f us, max %.1f us\n", what, (unsigned long long)d.median,
           (unsigned long long)d.p90, (unsigned long long)d.p99, (unsigned long long)d.max, d.mean,
           us_at(d.median, cpi, mhz), us_at(d.p99, cpi, mhz), us_at(d.max, cpi, mhz));
}

static uint64_t max_of(const uint64_t *v, size_t n)
{
    uint64_t m = 0;
    size_t i;
    for (i = 0; i < n; i++) {
        m = v[i] > m ? v[i] : m;
    }
    return m;
}

#ifdef FLOCK_COUNT_FOLLOWER
#include "follower_core.h"

/* The follower's drift feedback settings counted (tools/follower/follower_core.h). */
typedef struct drift_setting {
    const char *name;
    float lead_s, rho, sigma_m, noise_m;
} drift_setting_t;

static const drift_setting_t drift_settings[] = {
    {"drift feedback off (the default)", 0.0f, 0.0f, 3.0f, 0.5f},
    {"--drift-lead-s 4 (smoothed estimate)", 4.0f, 0.0f, 3.0f, 0.5f},
    {"--drift-lead-s 4 --drift-rho 0.81 --drift-sigma-m 3.16 (AR(1) estimate)", 4.0f, 0.81f, 3.16f, 0.5f},
    {"--drift-lead-s 10 --drift-rho 0.81 --drift-sigma-m 3.16 (AR(1), turbulent air)", 10.0f, 0.81f, 3.16f, 0.5f},
};

/* Step k of a flight: the leader east at 18 m/s, the follower about 50 m behind and 10 m right
 * of it, carried by an AR(1) relative drift (*drift, m), its heading and roll random. */
static void follower_step_states(int64_t k, flock_aircraft_state_t s[2], double drift[2])
{
    int i;
    memset(s, 0, 2 * sizeof s[0]);
    for (i = 0; i < 2; i++) {
        drift[i] = 0.8 * drift[i] + uniform(-5.0, 5.0);
        s[i].utime = 1000000000LL + k * 2000000LL;
        s[i].aircraft_id = i;
        s[i].seq = k;
        s[i].altitude_m = 100.0f;
        s[i].airspeed_mps = 18.0f;
        s[i].valid = FLOCK_AIRCRAFT_STATE_T_VALID_ALL;
    }
    s[0].x_m = 36.0 * (double)k;
    s[1].x_m = s[0].x_m - 50.0 + drift[0];
    s[1].y_m = -10.0 + drift[1];
    s[1].heading_rad = (float)uniform(-0.3, 0.3);
    s[1].roll_rad = (float)uniform(-0.35, 0.35);
    s[1].roll_cmd_rad = s[1].roll_rad;
}

typedef struct follower_syms {
    uint32_t init, states, decide, drift, st, cmd, t_us;
} follower_syms_t;

/* One setting: steps decisions in the emulator and on the host's follower core, the same
 * states; fills v with the instructions of each follower_decide(); returns the deepest stack. */
static uint32_t follower_setting(emu_t *m, const follower_syms_t *y, const flock_table_t *host,
                                 const drift_setting_t *d, size_t steps, uint64_t *v)
{
    const float drift_cfg[4] = {d->lead_s, d->rho, d->sigma_m, d->noise_m};
    follower_config_t cfg;
    follower_t *hf = malloc(sizeof *hf);
    double drift[2] = {0.0, 0.0};
    uint32_t stack = 0;
    size_t k, differ = 0;
    if (hf == NULL) {
        die("out of memory");
    }
    uc_mem_write(m->uc, y->drift, drift_cfg, sizeof drift_cfg);
    follower_config_default(&cfg);
    cfg.drift_lead_s = d->lead_s;
    cfg.drift_rho = d->rho;
    cfg.drift_sigma_m = d->sigma_m;
    cfg.drift_noise_m = d->noise_m;
    if (emu_call(m, y->init, 0, 0, 0, 0, 0.0f) != FLOCK_OK || follower_init(hf, &cfg, host) != FLOCK_OK) {
        die("follower_init failed");
    }
    for (k = 0; k < steps; k++) {
        flock_aircraft_state_t s[2];
        flock_roll_command_t ce, ch;
        follower_step_states((int64_t)k, s, drift);
        uc_mem_write(m->uc, y->st, s, sizeof s);
        uc_mem_write(m->uc, y->t_us, &s[0].utime, sizeof s[0].utime);
        emu_call(m, y->states, 0, 0, 0, 0, 0.0f);
        if (emu_call(m, y->decide, 0, 0, 0, 0, 0.0f) != FLOCK_OK) {
            die("follower_decide failed in the emulator");
        }
        v[k] = m->count;
        stack = RAM_BASE + RAM_SIZE - m->sp_min > stack ? RAM_BASE + RAM_SIZE - m->sp_min : stack;
        uc_mem_read(m->uc, y->cmd, &ce, sizeof ce);
        hf->leader.last = s[0];
        hf->own.last = s[1];
        hf->leader.have = hf->own.have = 1;
        follower_decide(hf, s[0].utime, 0, &ch);
        differ += ce.mode != ch.mode || ce.roll_cmd_rad != ch.roll_cmd_rad;
    }
    free(hf);
    if (differ != 0) {
        fprintf(stderr, "cortexm_count: %zu emulated follower decisions disagree with the host's\n", differ);
        exit(1);
    }
    return stack;
}

/* --follower: instructions of follower_decide() per decision for each drift setting, the same
 * flight for each (the drawn states restart from one seed). */
static void count_follower(emu_t *m, const image_t *im, const flock_table_t *host, const options_t *o)
{
    const follower_syms_t y = {elf_symbol(im, "flock_target_follower_init"),
                               elf_symbol(im, "flock_target_follower_states"),
                               elf_symbol(im, "flock_target_follower_decide"), elf_symbol(im, "flock_target_drift"),
                               elf_symbol(im, "flock_target_states"), elf_symbol(im, "flock_target_command"),
                               elf_symbol(im, "flock_target_t_us")};
    const uint64_t seed = rng_state;
    uint64_t *v = malloc(o->states * sizeof *v);
    size_t i;
    if (!y.init || !y.states || !y.decide || !y.drift || !y.st || !y.cmd || !y.t_us) {
        die("follower harness symbols missing (build the image with build-target.sh --follower)");
    }
    if (elf_symbol_size(im, "flock_target_states") != 2u * sizeof(flock_aircraft_state_t) ||
        elf_symbol_size(im, "flock_target_command") != sizeof(flock_roll_command_t)) {
        die("the message structs' layout differs between the host and the target");
    }
    if (v == NULL) {
        die("out of memory");
    }
    printf("follower_decide (tools/follower/follower_core.c) on this table, %zu decisions of a flight near the "
           "slot, each checked against the host's follower core:\n", o->states);
    for (i = 0; i < sizeof drift_settings / sizeof drift_settings[0]; i++) {
        uint32_t stack;
        rng_state = seed;
        stack = follower_setting(m, &y, host, &drift_settings[i], o->states, v);
        print_summary(drift_settings[i].name, o->states, v, o->cpi, o->mhz);
        printf("      deepest stack %u B\n", stack);
    }
    free(v);
}
#endif

int main(int argc, char **argv)
{
    options_t o;
    image_t im;
    size_t table_size, i;
    uint8_t *table;
    flock_table_t host;
    emu_t m;
    uint64_t *vd, *va, worst_decide, worst_action, groups_max = 0, action_max, decide_max;
    uint32_t worst_flat = 0, worst_symbols = 0, stack = 0, stack_max = 0, flat = 0, groups_flat = 0, groups = 0;
    int status = 0, st;
    const char *unit;
    parse(argc, argv, &o);
    im.file = read_file(argv[1], &im.size);
    table = read_file(argv[2], &table_size);
    if (flock_table_open(&host, table, table_size) != FLOCK_OK) {
        die("the table does not open on the host");
    }
    flock_table_worst_lookup(&host, &worst_flat, &worst_symbols);
    unit = host.codec == FLOCK_TBL_CODEC_EDGE ? "decisions" : "tokens";
    emu_setup(&m, &im, table, table_size);
    st = emu_call(&m, m.fn_open, m.table, TABLE_BASE, (uint32_t)table_size, 0, 0.0f);
    if (st != FLOCK_OK) {
        fprintf(stderr, "cortexm_count: flock_table_open in the emulator: %d\n", st);
        return 1;
    }
    printf("table %s: codec %u, %u bytes, %u states, %u records; costliest lookup %u %s (flat %u)\n", argv[2],
           host.codec, host.file_bytes, host.n_states, host.record_count, worst_symbols, unit, worst_flat);
    printf("emulated Cortex-M4 (Unicorn %d.%d, the runtime at -Os as scripts/arm-size.sh builds it); "
           "time at %.0f MHz assuming %.2f cycles per instruction\n", UC_VERSION_MAJOR, UC_VERSION_MINOR, o.mhz, o.cpi);
    if (o.count_open) {
        printf("  flock_table_open: %llu instructions (%.1f ms), stack %u B\n", (unsigned long long)m.count,
               us_at(m.count, o.cpi, o.mhz) / 1000.0, RAM_BASE + RAM_SIZE - m.sp_min);
    }
    if (o.follower) {
#ifdef FLOCK_COUNT_FOLLOWER
        count_follower(&m, &im, &host, &o);
        uc_close(m.uc);
        free(table);
        free(im.file);
        return 0;
#else
        die("--follower: built without the follower core (configure with the tools)");
#endif
    }
    vd = malloc(o.states * sizeof *vd);
    va = malloc(o.states * sizeof *va);
    if (vd == NULL || va == NULL) {
        die("out of memory");
    }
    for (i = 0; i < o.states; i++) {
        flock_aircraft_t ac[2];
        const float prev = random_pair(ac);
        uint32_t f = (uint32_t)uniform(0.0, (double)host.n_states);
        vd[i] = decide_both(&m, &host, ac, prev, &flat, &stack);
        stack_max = stack > stack_max ? stack : stack_max;
        va[i] = action_both(&m, &host, f < host.n_states ? f : host.n_states - 1u, &stack);
        stack_max = stack > stack_max ? stack : stack_max;
    }
    /* The costliest lookup, alone and through the full path (a pair that quantizes to it, as benchmarks/table). */
    {
        uint32_t idx[FLOCK_DIMS];
        float z[FLOCK_DIMS];
        flock_aircraft_t ac[2];
        worst_action = action_both(&m, &host, worst_flat, &stack);
        flock_grid_unflatten(&host.grid, worst_flat, idx);
        flock_grid_point(&host.grid, idx, z);
        ac[0] = (flock_aircraft_t){0.0f, 0.0f, 0.0f, z[4], 18.0f, z[5]};
        ac[1] = (flock_aircraft_t){z[0], z[1], z[2], z[3], 18.0f, 0.0f};
        worst_decide = decide_both(&m, &host, ac, z[3], &flat, &stack);
        stack_max = stack > stack_max ? stack : stack_max;
    }
    if (o.all_groups) {
        groups_max = all_groups(&m, &host, &groups_flat, &groups, &stack_max);
    }
    action_max = max_of(va, o.states);
    action_max = worst_action > action_max ? worst_action : action_max;
    action_max = groups_max > action_max ? groups_max : action_max;
    decide_max = max_of(vd, o.states);
    decide_max = worst_decide > decide_max ? worst_decide : decide_max;
    print_summary("flock_table_decide, random leader/follower pairs", o.states, vd, o.cpi, o.mhz);
    print_summary("flock_table_action, random states", o.states, va, o.cpi, o.mhz);
    printf("  costliest lookup by %s (flat %u, %u %s): flock_table_action %llu instructions (%.1f us); "
           "flock_table_decide %llu (%.1f us)%s\n", unit, worst_flat, worst_symbols, unit,
           (unsigned long long)worst_action, us_at(worst_action, o.cpi, o.mhz), (unsigned long long)worst_decide,
           us_at(worst_decide, o.cpi, o.mhz), flat != worst_flat ? " [decide quantized to another state]" : "");
    if (o.all_groups) {
        printf("  last state of every group (%u groups): most %llu instructions (%.1f us) at flat %u: the table's "
               "worst lookup\n", groups, (unsigned long long)groups_max, us_at(groups_max, o.cpi, o.mhz), groups_flat);
    }
    printf("  deepest stack of the lookups and decisions: %u B\n", stack_max);
    if (o.check) {
        const uint64_t words = (host.grid.axis[FLOCK_Z1].count + 15u) / 16u;
        const uint64_t bound = BOUND_BASE + (uint64_t)worst_symbols * (BOUND_PER_SYMBOL + BOUND_PER_WORD * words);
        printf("  bound flock_table_action <= %llu (S = %u %s): %s (most %llu)\n", (unsigned long long)bound,
               worst_symbols, unit, action_max <= bound ? "met" : "EXCEEDED", (unsigned long long)action_max);
        printf("  bound flock_table_decide <= %llu: %s (most %llu)\n", (unsigned long long)(bound + BOUND_DECIDE),
               decide_max <= bound + BOUND_DECIDE ? "met" : "EXCEEDED", (unsigned long long)decide_max);
        status = action_max > bound || decide_max > bound + BOUND_DECIDE;
    }
    uc_close(m.uc);
    free(vd);
    free(va);
    free(table);
    free(im.file);
    return status;
}
