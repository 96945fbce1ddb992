/*
 * fuzz_follower.c - libFuzzer target over the follower node's parser of
 * outside bytes: LCM state messages on the leader and own channels, and the
 * decision that follows, with arbitrary timing.
 *
 * Input: a sequence of records [kind:1][time:2][len:2][bytes:len]. kind & 3:
 *   0 leader state bytes, 1 own state bytes, 2 decide, 3 lock-step tick bytes.
 * time advances a clock in 10 ms units. Invariants checked after every
 * decision: the command is a member of the command set, at most one step
 * from the previous instruction (MODE_NO_OWN_STATE is none: it repeats the
 * last one), and every used state passed the checks.
 *
 * Built as a libFuzzer target by scripts/fuzz.sh (tests/fuzz/CMakeLists.txt)
 * and, without libFuzzer, as fuzz_follower_replay, which runs the inputs
 * given on its command line (files or directories) and writes the seed
 * corpus with --write-corpus DIR.
 */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "flock/flock_bench_tick_t.h"
#include "follower_core.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static void check(int ok, const char *what)
{
    if (!ok) {
        fprintf(stderr, "fuzz_follower: invariant violated: %s\n", what);
        abort();
    }
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    follower_t f;
    follower_config_t cfg;
    int64_t now = 1600000000000000LL;
    int64_t step = 0;
    float prev = 0.0f;
    int have_prev = 0;
    size_t pos = 0;
    follower_config_default(&cfg);
    cfg.controller = FLOCK_ROLL_COMMAND_T_CONTROLLER_PURSUIT;
    if (follower_init(&f, &cfg, NULL) != FLOCK_OK) {
        abort();
    }
    while (pos + 5 <= size) {
        const uint8_t kind = data[pos] & 3u;
        const uint32_t dt = (uint32_t)data[pos + 1] | ((uint32_t)data[pos + 2] << 8);
        size_t len = (size_t)data[pos + 3] | ((size_t)data[pos + 4] << 8);
        const uint8_t *p = data + pos + 5;
        pos += 5;
        if (len > size - pos) {
            len = size - pos;
        }
        now += (int64_t)dt * 10000;
        if (kind == 0 || kind == 1) {
            const int rc = follower_on_state(&f, kind == 0 ? FOLLOWER_SRC_LEADER : FOLLOWER_SRC_OWN,
                                                   p, len, now);
            check(rc == FOLLOWER_ACCEPTED || (rc >= FOLLOWER_REJECTED(0) && rc <= FOLLOWER_REJECTED(FOLLOWER_N_REJECT - 1)),
                  "status");
            if (rc == FOLLOWER_ACCEPTED) {
                const flock_aircraft_state_t *s = kind == 0 ? &f.leader.last : &f.own.last;
                check(isfinite(s->x_m) && isfinite(s->y_m) && isfinite(s->heading_rad) &&
                          isfinite(s->airspeed_mps) && s->airspeed_mps <= cfg.max_airspeed_mps,
                      "accepted state is plausible");
            }
        } else if (kind == 2) {
            flock_roll_command_t c;
            const flock_axis_t *ax = &f.grid.axis[FLOCK_Z4];
            float u;
            check(follower_decide(&f, now, step++, &c) == FLOCK_OK, "decide");
            check(isfinite(c.roll_cmd_rad), "finite command");
            u = (c.roll_cmd_rad - ax->first) / ax->step;
            check(fabsf(u - roundf(u)) < 1e-3f && u > -0.01f && u < (float)ax->count - 0.99f,
                  "command in the command set");
            if (c.mode == FLOCK_ROLL_COMMAND_T_MODE_NO_OWN_STATE) {
                /* not an instruction: repeats the last one */
                check(!have_prev || c.roll_cmd_rad == prev, "no-own-state repeats the last command");
            } else {
                if (have_prev) {
                    check(fabsf(c.roll_cmd_rad - prev) <= ax->step * 1.0001f, "at most one step");
                }
                prev = c.roll_cmd_rad;
                have_prev = 1;
            }
        } else {
            flock_bench_tick_t t;
            if (len <= 0x7fffffff && flock_bench_tick_t_decode(p, 0, (int)len, &t) >= 0) {
                now = t.utime;
            }
        }
        pos += len;
    }
    return 0;
}

#ifdef FLOCK_FUZZ_REPLAY
#include <dirent.h>

static int run_file(const char *path)
{
    FILE *fp = fopen(path, "rb");
    uint8_t *buf;
    long n;
    if (fp == NULL) {
        fprintf(stderr, "fuzz_follower_replay: cannot open %s\n", path);
        return 1;
    }
    fseek(fp, 0, SEEK_END);
    n = ftell(fp);
    fseek(fp, 0, SEEK_SET);
    buf = (uint8_t *)malloc(n > 0 ? (size_t)n : 1u);
    if (n > 0 && fread(buf, 1, (size_t)n, fp) != (size_t)n) {
        fclose(fp);
        free(buf);
        return 1;
    }
    fclose(fp);
    LLVMFuzzerTestOneInput(buf, (size_t)n);
    free(buf);
    return 0;
}

static size_t put_record(uint8_t *out, uint8_t kind, uint16_t dt, const void *bytes, uint16_t len)
{
    out[0] = kind;
    out[1] = (uint8_t)(dt & 0xff);
    out[2] = (uint8_t)(dt >> 8);
    out[3] = (uint8_t)(len & 0xff);
    out[4] = (uint8_t)(len >> 8);
    if (len) {
        memcpy(out + 5, bytes, len);
    }
    return 5u + len;
}

/* A plausible flight: leader and own states every 2 s, decisions, with a few bad messages. */
static size_t seed_input(uint8_t *out, int variant)
{
    size_t n = 0;
    int k;
    for (k = 0; k < 12; ++k) {
        flock_aircraft_state_t s;
        uint8_t b[128];
        int len;
        memset(&s, 0, sizeof s);
        s.utime = 1600000000000000LL + (int64_t)(k + 1) * 2000000;
        s.aircraft_id = 0;
        s.x_m = 36.0 * k;
        s.y_m = 0.0;
        s.altitude_m = 170.0f;
        s.airspeed_mps = 18.0f;
        s.valid = FLOCK_AIRCRAFT_STATE_T_VALID_ALL;
        if (variant == 1 && k == 5) s.x_m = NAN;
        if (variant == 2 && k == 5) s.x_m += 3000.0;
        len = flock_aircraft_state_t_encode(b, 0, (int)sizeof b, &s);
        n += put_record(out + n, 0, 200, b, (uint16_t)len);
        s.aircraft_id = 1;
        s.y_m = 50.0;
        s.heading_rad = variant == 3 ? 3.0f : 0.2f;
        len = flock_aircraft_state_t_encode(b, 0, (int)sizeof b, &s);
        n += put_record(out + n, 1, 0, b, (uint16_t)len);
        n += put_record(out + n, 2, 0, NULL, 0);
    }
    return n;
}

int main(int argc, char **argv)
{
    int i, failures = 0;
    if (argc == 3 && strcmp(argv[1], "--write-corpus") == 0) {
        int v;
        for (v = 0; v < 4; ++v) {
            uint8_t buf[8192];
            char path[4096];
            const size_t n = seed_input(buf, v);
            FILE *fp;
            snprintf(path, sizeof path, "%s/seed%d", argv[2], v);
            fp = fopen(path, "wb");
            if (fp == NULL || fwrite(buf, 1, n, fp) != n) {
                fprintf(stderr, "fuzz_follower_replay: cannot write %s\n", path);
                return 1;
            }
            fclose(fp);
        }
        return 0;
    }
    for (i = 1; i < argc; ++i) {
        DIR *d = opendir(argv[i]);
        if (d != NULL) {
            struct dirent *e;
            while ((e = readdir(d)) != NULL) {
                char path[4096];
                if (e->d_name[0] == '.') continue;
                snprintf(path, sizeof path, "%s/%s", argv[i], e->d_name);
                failures += run_file(path);
            }
            closedir(d);
        } else {
            failures += run_file(argv[i]);
        }
    }
    /* Plus the built-in seeds and pseudo-random mutations of them (deterministic). */
    {
        uint32_t x = 12345u;
        int v, m;
        for (v = 0; v < 4; ++v) {
            uint8_t buf[8192];
            const size_t n = seed_input(buf, v);
            LLVMFuzzerTestOneInput(buf, n);
            for (m = 0; m < 2000; ++m) {
                uint8_t mut[8192];
                int j;
                memcpy(mut, buf, n);
                for (j = 0; j < 1 + m % 8; ++j) {
                    x = x * 1664525u + 1013904223u;
                    mut[(x >> 8) % n] = (uint8_t)(x >> 24);
                }
                LLVMFuzzerTestOneInput(mut, n - (m % 3 == 0 ? (x >> 4) % 64 : 0));
            }
        }
    }
    printf("fuzz_follower_replay: ran %d inputs from the command line plus 8004 built-in, %d unreadable\n",
           argc - 1, failures);
    return failures ? 1 : 0;
}
#endif
