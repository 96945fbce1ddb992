/*
 * test_replay.c - the replay state file (docs/security.md, "Replay state across
 * restarts"): the lease (writes about once per lease per key, for counters that count
 * messages and counters that count microseconds), no accepted counter accepted again
 * after a restart at any instant, a failing disk (kept in memory, flagged, retried,
 * recovered), counters beyond INT64_MAX refused and never written back, and the
 * operator's reset of one key's counter.
 */
#define _POSIX_C_SOURCE 200809L

#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cmocka.h>

#include "flock/flock_aircraft_state_t.h"
#include "signing.h"

#define NOW_US 1700000000000000LL

static char g_dir[256];

static int setup(void **st)
{
    (void)st;
    /* thousands of fsynced writes: in memory (tmpfs) where there is one */
    snprintf(g_dir, sizeof g_dir, "%s/flock-replay-test-XXXXXX", access("/dev/shm", W_OK) == 0 ? "/dev/shm" : "/tmp");
    assert_non_null(mkdtemp(g_dir));
    assert_int_equal(signing_init(), 0);
    return 0;
}

static int teardown(void **st)
{
    char cmd[300];
    (void)st;
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", g_dir);
    return system(cmd) == 0 ? 0 : -1;
}

static signing_envelope_t env(int64_t key_id, int64_t counter)
{
    signing_envelope_t e;
    memset(&e, 0, sizeof e);
    e.key_id = key_id;
    e.counter = counter;
    e.utime = NOW_US;
    return e;
}

static void write_text(const char *path, const char *text)
{
    FILE *fp = fopen(path, "w");
    assert_non_null(fp);
    fputs(text, fp);
    fclose(fp);
}

static void read_text(const char *path, char *out, size_t n)
{
    FILE *fp = fopen(path, "r");
    size_t got;
    assert_non_null(fp);
    got = fread(out, 1, n - 1, fp);
    out[got] = '\0';
    fclose(fp);
}

/* Feeds counters first, first + step, ... one per period_us for seconds of simulated time
 * through a replay state at path with a restart (re-open from the file) every restart_every
 * messages (0: none). After each restart every counter accepted before it is refused. Returns
 * the writes; *lost gets the genuine messages refused after restarts. */
static int64_t feed(const char *path, int64_t lease_us, int64_t first, int64_t step, int64_t period_us,
                    int64_t seconds, int restart_every, int64_t *lost)
{
    const int64_t key = 0x1234567890abcdefLL;
    const int64_t n = seconds * 1000000 / period_us;
    signing_replay_t r;
    int64_t i, writes = 0, highest = 0, mono = 1000;
    *lost = 0;
    unlink(path);
    assert_int_equal(signing_replay_open(&r, path, NULL, 0), 0);
    r.lease_us = lease_us;
    for (i = 0; i < n; i++, mono += period_us) {
        const int64_t c = first + i * step;
        signing_envelope_t e = env(key, c);
        if (restart_every > 0 && i > 0 && i % restart_every == 0) {
            writes += r.n_writes;
            assert_int_equal(signing_replay_open(&r, path, NULL, 0), 0);
            r.lease_us = lease_us;
            /* the proof's claim: nothing accepted before the restart passes after it */
            assert_true(signing_replay_last(&r, key) >= highest);
        }
        if (c <= signing_replay_last(&r, key)) {
            assert_true(restart_every > 0); /* only a restart refuses a genuine counter */
            (*lost)++;
            continue;
        }
        assert_int_equal(signing_accept(&r, &e, mono), 0);
        highest = c;
    }
    return writes + r.n_writes;
}

static void test_lease_writes(void **st)
{
    char path[300];
    int64_t lost, w;
    (void)st;
    snprintf(path, sizeof path, "%s/lease.state", g_dir);
    /* today's scheme (lease 0): one write per message (36,000 an hour at 10 Hz) */
    w = feed(path, 0, 1, 1, 100000, 60, 0, &lost);
    assert_int_equal(w, 600);
    /* a 5 s lease, counter = message number, 10 Hz for an hour: about 720 writes */
    w = feed(path, 5000000, 1, 1, 100000, 3600, 0, &lost);
    print_message("lease 5 s, 10 Hz, message counter: %lld writes/h\n", (long long)w);
    assert_in_range(w, 700, 760);
    /* the same with microsecond counters (a sender counting its GPS time) */
    w = feed(path, 5000000, NOW_US, 100000, 100000, 3600, 0, &lost);
    print_message("lease 5 s, 10 Hz, microsecond counter: %lld writes/h\n", (long long)w);
    assert_in_range(w, 700, 760);
    /* 50 Hz */
    w = feed(path, 5000000, 1, 1, 20000, 3600, 0, &lost);
    print_message("lease 5 s, 50 Hz, message counter: %lld writes/h\n", (long long)w);
    assert_in_range(w, 700, 780);
}

static void test_lease_restarts(void **st)
{
    char path[300];
    int64_t lost, w;
    (void)st;
    snprintf(path, sizeof path, "%s/restart.state", g_dir);
    /* a restart every 97 messages (9.7 s at 10 Hz): each costs at most the lease's messages */
    w = feed(path, 5000000, 1, 1, 100000, 1200, 97, &lost);
    print_message("restart every 97 messages: %lld writes, %lld genuine messages refused\n", (long long)w,
                  (long long)lost);
    assert_true(w > 0);
    assert_in_range(lost, 1, (1200 * 10 / 97) * (2 * 50 + 1));
    w = feed(path, 5000000, NOW_US, 100000, 100000, 1200, 131, &lost);
    assert_true(lost > 0);
    /* without a lease a restart loses nothing */
    feed(path, 0, 1, 1, 100000, 60, 97, &lost);
    assert_int_equal(lost, 0);
}

/* A crash between the acceptance and the write cannot happen: the write comes first.
 * A crash after the write leaves a bound at or above every accepted counter. */
static void test_file_bound_covers_every_accept(void **st)
{
    const int64_t key = 77;
    char path[300];
    signing_replay_t r, after;
    int64_t c, mono = 0;
    (void)st;
    snprintf(path, sizeof path, "%s/cover.state", g_dir);
    assert_int_equal(signing_replay_open(&r, path, NULL, 0), 0);
    for (c = 1; c < 5000; c += 1 + (c % 7), mono += 100000) {
        signing_envelope_t e = env(key, c);
        assert_int_equal(signing_accept(&r, &e, mono), 0);
        assert_int_equal(signing_replay_open(&after, path, NULL, 0), 0); /* a crash now */
        assert_true(signing_replay_last(&after, key) >= c);
    }
}

static void test_failing_disk(void **st)
{
    const int64_t key = 5;
    char dir[300], path[320];
    signing_replay_t r, after;
    signing_envelope_t e;
    (void)st;
    snprintf(dir, sizeof dir, "%s/gone", g_dir);
    snprintf(path, sizeof path, "%s/x.state", dir);
    assert_int_equal(signing_replay_open(&r, path, NULL, 0), 0);
    assert_int_equal(signing_replay_persist(&r), SIGNING_PERSIST_OK);
    /* the folder does not exist: the write fails, the counter is kept in memory */
    e = env(key, 10);
    assert_int_equal(signing_accept(&r, &e, 1000), 1);
    assert_int_equal(signing_replay_persist(&r), SIGNING_PERSIST_FAILING);
    assert_int_equal(signing_replay_last(&r, key), 10);
    assert_int_equal(r.save_errors, 1);
    assert_non_null(strstr(r.last_error, "x.state"));
    /* retried at most once a second */
    e = env(key, 11);
    assert_int_equal(signing_accept(&r, &e, 500000), 1);
    assert_int_equal(r.save_errors, 1);
    assert_int_equal(mkdir(dir, 0700), 0);
    e = env(key, 12);
    assert_int_equal(signing_accept(&r, &e, 900000), 1); /* before the retry time */
    assert_int_not_equal(access(path, F_OK), 0);
    e = env(key, 13);
    assert_int_equal(signing_accept(&r, &e, 1001000), 0); /* retried: written */
    assert_int_equal(signing_replay_persist(&r), SIGNING_PERSIST_OK);
    assert_int_equal(signing_replay_open(&after, path, NULL, 0), 0);
    assert_true(signing_replay_last(&after, key) >= 13);
    /* no path: memory only */
    assert_int_equal(signing_replay_open(&r, NULL, NULL, 0), 0);
    assert_int_equal(signing_replay_persist(&r), SIGNING_PERSIST_MEMORY);
    e = env(key, 1);
    assert_int_equal(signing_accept(&r, &e, 0), 0);
}

static void test_counter_beyond_int64(void **st)
{
    char path[300], err[600], text[200];
    signing_replay_t r;
    (void)st;
    snprintf(path, sizeof path, "%s/big.state", g_dir);
    write_text(path, "flock-replay 1\n00000000000000aa 9223372036854775807\n");
    assert_int_equal(signing_replay_open(&r, path, err, sizeof err), 0);
    assert_int_equal(signing_replay_last(&r, 0xaa), INT64_MAX);
    /* one above, far above, and 30 digits: refused, and the file left as it was */
    {
        static const char *const bad[] = {
            "flock-replay 1\n00000000000000aa 9223372036854775808\n",
            "flock-replay 1\n00000000000000aa 18446744073709551616\n",
            "flock-replay 1\n00000000000000aa 123456789012345678901234567890\n",
            "flock-replay 1\n00000000000000aa -1\n",
            "flock-replay 1\n00000000000000aa 0\n",
            "flock-replay 1\n00000000000000aa 12 \n",
            "flock-replay 1\n00000000000000aaa 12\n",
            "flock-replay 1\n00000000000000aa 12",
        };
        size_t i;
        for (i = 0; i < sizeof bad / sizeof bad[0]; i++) {
            err[0] = '\0';
            write_text(path, bad[i]);
            assert_int_equal(signing_replay_open(&r, path, err, sizeof err), -1);
            assert_non_null(strstr(err, ":2:"));
            read_text(path, text, sizeof text);
            assert_string_equal(text, bad[i]);
        }
    }
}

static void test_reset(void **st)
{
    char path[300], err[600], text[300];
    signing_replay_t r;
    signing_envelope_t e;
    (void)st;
    snprintf(path, sizeof path, "%s/reset.state", g_dir);
    /* a sender's bug signed a counter 2^40 ahead: everything after it is a "replay" */
    assert_int_equal(signing_replay_open(&r, path, NULL, 0), 0);
    e = env(0xaa, 100);
    assert_int_equal(signing_accept(&r, &e, 0), 0);
    e = env(0xbb, 7);
    assert_int_equal(signing_accept(&r, &e, 0), 0);
    e = env(0xaa, 100 + (1LL << 40));
    assert_int_equal(signing_accept(&r, &e, 1000), 0);
    assert_int_equal(signing_replay_open(&r, path, NULL, 0), 0);
    assert_true(signing_replay_last(&r, 0xaa) >= 100 + (1LL << 40));
    /* the operator sets that key back (follower stopped); the other key keeps its counter */
    assert_int_equal(signing_replay_reset(path, 0xaa, 150, err, sizeof err), 0);
    assert_int_equal(signing_replay_open(&r, path, NULL, 0), 0);
    assert_int_equal(signing_replay_last(&r, 0xaa), 150);
    assert_int_equal(signing_replay_last(&r, 0xbb), 7);
    /* ... or forgets it */
    assert_int_equal(signing_replay_reset(path, 0xaa, 0, err, sizeof err), 0);
    read_text(path, text, sizeof text);
    assert_string_equal(text, "flock-replay 1\n00000000000000bb 7\n");
    /* a key that is not there, a missing file, a damaged file: refused, file unchanged */
    assert_int_equal(signing_replay_reset(path, 0xcc, 1, err, sizeof err), -1);
    assert_non_null(strstr(err, "00000000000000cc"));
    assert_int_equal(signing_replay_reset("/nonexistent/x.state", 0xbb, 1, err, sizeof err), -1);
    write_text(path, "flock-replay 1\nzz\n");
    assert_int_equal(signing_replay_reset(path, 0xbb, 1, err, sizeof err), -1);
    read_text(path, text, sizeof text);
    assert_string_equal(text, "flock-replay 1\nzz\n");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_lease_writes),
        cmocka_unit_test(test_lease_restarts),
        cmocka_unit_test(test_file_bound_covers_every_accept),
        cmocka_unit_test(test_failing_disk),
        cmocka_unit_test(test_counter_beyond_int64),
        cmocka_unit_test(test_reset),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
