/*
 * fuzz_inspect.c - libFuzzer target over flock-inspect's handling of table
 * files: every input is written to a file and run through the subcommands
 * (info, verify, query, slice --ascii, stats, diff, export), once as it is
 * and once with its CRC-32 recomputed, so that inputs get past the checksum
 * into the structure checks and the inspector's walks over the table.
 * Output goes to /dev/null. Whole-table walks are skipped for inputs that
 * open as tables of more than 2 million states (legitimate but slow).
 *
 * Built by tests/fuzz/CMakeLists.txt (scripts/fuzz.sh); seed corpus in
 * tests/fuzz/corpus/fuzz_inspect/.
 */
#include <fcntl.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "flock/crc32.h"
#include "flock/table.h"
#include "flock/table_format.h"
#include "inspect.h"

int LLVMFuzzerInitialize(int *argc, char ***argv);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static char raw_path[64], fixed_path[64];

int LLVMFuzzerInitialize(int *argc, char ***argv)
{
    static FILE *devnull;
    int fd;
    (void)argc;
    (void)argv;
    devnull = fopen("/dev/null", "w");
    inspect_set_diagnostics(devnull);
    fd = open("/dev/null", O_WRONLY);
    if (fd >= 0) {
        dup2(fd, 1); /* the subcommands' reports */
        close(fd);
    }
    snprintf(raw_path, sizeof raw_path, "/tmp/fuzz_inspect_%ld_raw.flkt", (long)getpid());
    snprintf(fixed_path, sizeof fixed_path, "/tmp/fuzz_inspect_%ld_fixed.flkt", (long)getpid());
    return 0;
}

static int write_file(const char *path, const uint8_t *data, size_t size)
{
    FILE *f = fopen(path, "wb");
    if (f == NULL) return -1;
    if (size > 0 && fwrite(data, 1, size, f) != size) {
        fclose(f);
        return -1;
    }
    return fclose(f);
}

static int run(int (*cmd)(int, char **), const char *a0, const char *a1, const char *a2, const char *a3,
               const char *a4, const char *a5)
{
    char *argv[8];
    const char *in[6];
    char buf[6][128];
    int argc = 0, i;
    in[0] = a0; in[1] = a1; in[2] = a2; in[3] = a3; in[4] = a4; in[5] = a5;
    for (i = 0; i < 6 && in[i] != NULL; i++) {
        snprintf(buf[i], sizeof buf[i], "%s", in[i]);
        argv[argc++] = buf[i];
    }
    argv[argc] = NULL;
    return cmd(argc, argv);
}

static void exercise(const char *path, const uint8_t *data, size_t size)
{
    flock_table_t t;
    int big = 1, wide = 1;
    if (flock_table_open(&t, data, size) == FLOCK_OK) {
        big = t.n_states > 2000000u;
        wide = t.slice_states > 200000u;
    }
    run(cmd_info, "info", path, NULL, NULL, NULL, NULL);
    run(cmd_info, "info", "--json", path, NULL, NULL, NULL);
    run(cmd_query, "query", "--z1", "10", "--z3", "45", path);
    run(cmd_query, "query", "--leader", "0,0,90,5,18,0", "--follower", "-40,30,80,-10,17,-10", path);
    if (!wide) {
        run(cmd_slice, "slice", "--ascii", "--z3", "30", path, NULL);
    }
    if (!big) {
        run(cmd_verify, "verify", path, NULL, NULL, NULL, NULL);
        run(cmd_stats, "stats", "--json", path, NULL, NULL, NULL);
        run(cmd_stats, "stats", path, NULL, NULL, NULL, NULL);
        run(cmd_diff, "diff", "--json", path, path, NULL, NULL);
        run(cmd_export, "export", "-o", "/dev/null", "--z4", "10", path);
    }
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    uint8_t *fixed;
    if (write_file(raw_path, data, size) == 0) {
        exercise(raw_path, data, size);
    }
    if (size < FLOCK_TBL_HEADER_BYTES + FLOCK_TBL_CRC_BYTES) {
        return 0;
    }
    fixed = malloc(size);
    if (fixed == NULL) {
        return 0;
    }
    memcpy(fixed, data, size);
    {
        const uint8_t *p = fixed + FLOCK_TBL_OFF_FILE_BYTES;
        const uint32_t n = (uint32_t)p[0] | ((uint32_t)p[1] << 8) | ((uint32_t)p[2] << 16) | ((uint32_t)p[3] << 24);
        if (n >= FLOCK_TBL_HEADER_BYTES + FLOCK_TBL_CRC_BYTES && n <= size) {
            uint32_t crc = 0;
            flock_crc32(&crc, fixed, n - FLOCK_TBL_CRC_BYTES);
            fixed[n - 4] = (uint8_t)crc;
            fixed[n - 3] = (uint8_t)(crc >> 8);
            fixed[n - 2] = (uint8_t)(crc >> 16);
            fixed[n - 1] = (uint8_t)(crc >> 24);
            if (write_file(fixed_path, fixed, size) == 0) {
                exercise(fixed_path, fixed, size);
            }
        }
    }
    free(fixed);
    return 0;
}
