/*
 * fuzz_replay_state.c - libFuzzer target over the follower's replay state file reader
 * (signing_replay_open(), tools/signing, docs/security.md "Replay state across restarts"):
 * the file's bytes come from the input (a damaged or foreign file on the companion's disk).
 * Invariants: a file that opens holds at most SIGNING_MAX_COUNTERS distinct keys, each
 * with a counter in 1..INT64_MAX; writing it back and reading it again gives the same keys
 * and counters (nothing clamped, nothing lost); a refused file is left as it was.
 */
#define _POSIX_C_SOURCE 200809L

#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "signing.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static void check(int ok, const char *what)
{
    if (!ok) {
        fprintf(stderr, "fuzz_replay_state: invariant violated: %s\n", what);
        abort();
    }
}

static char g_path[64];

static void write_all(const uint8_t *data, size_t size)
{
    FILE *fp = fopen(g_path, "wb");
    check(fp != NULL, "cannot write the input file");
    check(size == 0 || fwrite(data, 1, size, fp) == size, "short write");
    fclose(fp);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static signing_replay_t r, back;
    char err[700];
    int i;
    if (g_path[0] == '\0') {
        snprintf(g_path, sizeof g_path, "%s/fuzz-replay-%ld.state",
                 access("/dev/shm", W_OK) == 0 ? "/dev/shm" : "/tmp", (long)getpid());
    }
    if (size > 8192) return 0;
    write_all(data, size);
    if (signing_replay_open(&r, g_path, err, sizeof err) != 0) {
        uint8_t again[8192];
        FILE *fp = fopen(g_path, "rb");
        size_t got;
        check(fp != NULL, "a refused file was removed");
        got = fread(again, 1, sizeof again, fp);
        fclose(fp);
        check(got == size && memcmp(again, data, size) == 0, "a refused file was changed");
        check(err[0] != '\0', "a refusal without a reason");
        unlink(g_path);
        return 0;
    }
    check(r.n >= 0 && r.n <= SIGNING_MAX_COUNTERS, "key count out of range");
    for (i = 0; i < r.n; i++) {
        int j;
        check(r.counter[i] >= 1 && r.lease[i] == r.counter[i], "counter out of range");
        for (j = 0; j < i; j++) check(r.key_id[j] != r.key_id[i], "a key twice");
    }
    check(signing_replay_save(&r, err, sizeof err) == 0, "cannot write the state back");
    check(signing_replay_open(&back, g_path, err, sizeof err) == 0, "the written state does not read");
    check(back.n == r.n, "keys lost on the way back");
    for (i = 0; i < r.n; i++) {
        check(signing_replay_last(&back, r.key_id[i]) == r.counter[i], "a counter changed on the way back");
    }
    unlink(g_path);
    return 0;
}
