/*
 * test_signing.c - flock_signing (docs/security.md): the envelope signed and verified,
 * every byte tampered, counters (replay, wrap), the freshness window's edges, the replay
 * state across a restart, key files (permissions, length, type), and the follower's
 * gate (unsigned accepted only without keys, refusals counted by reason).
 */
#define _POSIX_C_SOURCE 200809L

#include <dirent.h>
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
#include "flock/flock_signed_state_t.h"
#include "follower_auth.h"
#include "follower_core.h"
#include "signing.h"

#define NOW_US 1700000000000000LL
#define WINDOW_US 2000000LL

static char g_dir[256];

static size_t state_bytes(int32_t id, int64_t utime, uint8_t *buf, size_t cap)
{
    flock_aircraft_state_t s;
    memset(&s, 0, sizeof s);
    s.utime = utime;
    s.aircraft_id = id;
    s.x_m = 10.0;
    s.y_m = -20.0;
    s.altitude_m = 170.0f;
    s.airspeed_mps = 14.0f;
    s.valid = FLOCK_AIRCRAFT_STATE_T_VALID_ALL;
    return (size_t)flock_aircraft_state_t_encode(buf, 0, (int)cap, &s);
}

static size_t seal(const signing_keypair_t *kp, int32_t sender, int64_t counter, int64_t utime,
                   uint8_t *out)
{
    uint8_t st[256];
    const size_t n = state_bytes(sender, utime, st, sizeof st);
    return signing_seal(kp, sender, counter, utime, st, n, out, SIGNING_MAX_ENVELOPE);
}

static int setup(void **st)
{
    (void)st;
    snprintf(g_dir, sizeof g_dir, "/tmp/flock-signing-test-XXXXXX");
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

static void trust_of(const signing_keypair_t *kp, signing_trust_t *t)
{
    memset(t, 0, sizeof *t);
    assert_int_equal(signing_trust_add(t, &kp->pub), 0);
}

static void test_sign_verify(void **st)
{
    signing_keypair_t kp;
    signing_trust_t t;
    signing_replay_t r;
    signing_envelope_t e;
    flock_signed_state_t m;
    flock_aircraft_state_t inner;
    uint8_t buf[SIGNING_MAX_ENVELOPE];
    size_t n;
    (void)st;
    assert_int_equal(signing_generate(&kp), 0);
    trust_of(&kp, &t);
    assert_int_equal(signing_replay_open(&r, NULL, NULL, 0), 0);
    n = seal(&kp, 0, 1, NOW_US, buf);
    assert_true(n > 0);
    assert_true(signing_is_envelope(buf, n));
    assert_int_equal(signing_verify(&t, &r, buf, n, 0, NOW_US, WINDOW_US, &e), SIGNING_OK);
    assert_int_equal(e.counter, 1);
    assert_int_equal(e.sender_id, 0);
    assert_int_equal(e.key_id, kp.pub.key_id);
    assert_int_equal(flock_aircraft_state_t_decode(e.state, 0, (int)e.state_len, &inner), (int)e.state_len);
    assert_int_equal(inner.utime, NOW_US);
    /* the bytes are the LCM encoding of flock.signed_state_t: lcm-gen's code decodes them */
    assert_int_equal(flock_signed_state_t_decode(buf, 0, (int)n, &m), (int)n);
    assert_int_equal(m.key_id, kp.pub.key_id);
    assert_int_equal(m.counter, 1);
    assert_int_equal(m.utime, NOW_US);
    assert_int_equal(m.state_len, (int)e.state_len);
    assert_memory_equal(m.signature, buf + n - 64, 64);
    /* ... and lcm-gen's encoding of the same fields is the same bytes */
    {
        uint8_t again[SIGNING_MAX_ENVELOPE];
        assert_int_equal(flock_signed_state_t_encode(again, 0, sizeof again, &m), (int)n);
        assert_memory_equal(again, buf, n);
    }
    flock_signed_state_t_decode_cleanup(&m);
    /* the same message again is a replay */
    assert_int_equal(signing_verify(&t, &r, buf, n, 0, NOW_US, WINDOW_US, NULL),
                     SIGNING_REJECTED(SIGNING_REJECT_REPLAY));
}

static void test_every_byte_tampered(void **st)
{
    signing_keypair_t kp;
    signing_trust_t t;
    uint8_t buf[SIGNING_MAX_ENVELOPE], bad[SIGNING_MAX_ENVELOPE];
    size_t n, i;
    (void)st;
    assert_int_equal(signing_generate(&kp), 0);
    trust_of(&kp, &t);
    n = seal(&kp, 0, 7, NOW_US, buf);
    for (i = 0; i < n; i++) {
        int bit;
        for (bit = 0; bit < 8; bit += 7) {
            signing_replay_t r;
            int want = SIGNING_REJECTED(SIGNING_REJECT_BAD_SIGNATURE);
            assert_int_equal(signing_replay_open(&r, NULL, NULL, 0), 0);
            memcpy(bad, buf, n);
            bad[i] ^= (uint8_t)(1u << bit);
            if (i < 8 || (i >= 36 && i < 40)) {
                want = SIGNING_REJECTED(SIGNING_REJECT_MALFORMED); /* fingerprint, length */
            } else if (i < 16) {
                want = SIGNING_REJECTED(SIGNING_REJECT_UNKNOWN_KEY); /* key id */
            }
            assert_int_equal(signing_verify(&t, &r, bad, n, 0, NOW_US, WINDOW_US, NULL), want);
            assert_int_equal(r.n, 0); /* nothing remembered from a refused message */
        }
    }
    /* truncated and extended */
    {
        signing_replay_t r;
        assert_int_equal(signing_replay_open(&r, NULL, NULL, 0), 0);
        for (i = 0; i < n; i++) {
            assert_int_equal(signing_verify(&t, &r, buf, i, 0, NOW_US, WINDOW_US, NULL),
                             SIGNING_REJECTED(SIGNING_REJECT_MALFORMED));
        }
        memcpy(bad, buf, n);
        bad[n] = 0;
        assert_int_equal(signing_verify(&t, &r, bad, n + 1, 0, NOW_US, WINDOW_US, NULL),
                         SIGNING_REJECTED(SIGNING_REJECT_MALFORMED));
        assert_int_equal(signing_verify(&t, &r, buf, n, 0, NOW_US, WINDOW_US, NULL), SIGNING_OK);
    }
}

static void test_sender_and_key(void **st)
{
    signing_keypair_t kp, other;
    signing_trust_t t;
    signing_replay_t r;
    uint8_t buf[SIGNING_MAX_ENVELOPE];
    size_t n;
    (void)st;
    assert_int_equal(signing_generate(&kp), 0);
    assert_int_equal(signing_generate(&other), 0);
    trust_of(&kp, &t);
    assert_int_equal(signing_replay_open(&r, NULL, NULL, 0), 0);
    n = seal(&other, 0, 1, NOW_US, buf);
    assert_int_equal(signing_verify(&t, &r, buf, n, 0, NOW_US, WINDOW_US, NULL),
                     SIGNING_REJECTED(SIGNING_REJECT_UNKNOWN_KEY));
    /* a trusted key signing for another aircraft than the channel's */
    n = seal(&kp, 3, 1, NOW_US, buf);
    assert_int_equal(signing_verify(&t, &r, buf, n, 0, NOW_US, WINDOW_US, NULL),
                     SIGNING_REJECTED(SIGNING_REJECT_MALFORMED));
    /* a key id collision with a forged key fails on the signature */
    other.pub.key_id = kp.pub.key_id;
    n = seal(&other, 0, 1, NOW_US, buf);
    assert_int_equal(signing_verify(&t, &r, buf, n, 0, NOW_US, WINDOW_US, NULL),
                     SIGNING_REJECTED(SIGNING_REJECT_BAD_SIGNATURE));
    assert_int_equal(r.n, 0);
}

static void test_counters(void **st)
{
    signing_keypair_t kp;
    signing_trust_t t;
    signing_replay_t r;
    uint8_t buf[SIGNING_MAX_ENVELOPE];
    size_t n;
    (void)st;
    assert_int_equal(signing_generate(&kp), 0);
    trust_of(&kp, &t);
    assert_int_equal(signing_replay_open(&r, NULL, NULL, 0), 0);
    n = seal(&kp, 0, 0, NOW_US, buf); /* counters start at 1 */
    assert_int_equal(signing_verify(&t, &r, buf, n, 0, NOW_US, WINDOW_US, NULL), SIGNING_REJECTED(SIGNING_REJECT_REPLAY));
    n = seal(&kp, 0, -5, NOW_US, buf);
    assert_int_equal(signing_verify(&t, &r, buf, n, 0, NOW_US, WINDOW_US, NULL), SIGNING_REJECTED(SIGNING_REJECT_REPLAY));
    n = seal(&kp, 0, 10, NOW_US, buf);
    assert_int_equal(signing_verify(&t, &r, buf, n, 0, NOW_US, WINDOW_US, NULL), SIGNING_OK);
    n = seal(&kp, 0, 9, NOW_US, buf); /* older */
    assert_int_equal(signing_verify(&t, &r, buf, n, 0, NOW_US, WINDOW_US, NULL), SIGNING_REJECTED(SIGNING_REJECT_REPLAY));
    n = seal(&kp, 0, 12, NOW_US, buf); /* gaps are fine (lost messages) */
    assert_int_equal(signing_verify(&t, &r, buf, n, 0, NOW_US, WINDOW_US, NULL), SIGNING_OK);
    /* wrap: the last counter is accepted once, and nothing after it */
    n = seal(&kp, 0, INT64_MAX, NOW_US, buf);
    assert_int_equal(signing_verify(&t, &r, buf, n, 0, NOW_US, WINDOW_US, NULL), SIGNING_OK);
    assert_int_equal(signing_verify(&t, &r, buf, n, 0, NOW_US, WINDOW_US, NULL), SIGNING_REJECTED(SIGNING_REJECT_REPLAY));
    n = seal(&kp, 0, INT64_MIN, NOW_US, buf);
    assert_int_equal(signing_verify(&t, &r, buf, n, 0, NOW_US, WINDOW_US, NULL), SIGNING_REJECTED(SIGNING_REJECT_REPLAY));
    n = seal(&kp, 0, 1, NOW_US, buf);
    assert_int_equal(signing_verify(&t, &r, buf, n, 0, NOW_US, WINDOW_US, NULL), SIGNING_REJECTED(SIGNING_REJECT_REPLAY));
    assert_int_equal(signing_replay_last(&r, kp.pub.key_id), INT64_MAX);
}

static void test_window_edges(void **st)
{
    signing_keypair_t kp;
    signing_trust_t t;
    signing_replay_t r;
    uint8_t buf[SIGNING_MAX_ENVELOPE];
    size_t n;
    int64_t c = 1;
    (void)st;
    assert_int_equal(signing_generate(&kp), 0);
    trust_of(&kp, &t);
    assert_int_equal(signing_replay_open(&r, NULL, NULL, 0), 0);
#define AT(utime, now, want)                                                                  \
    do {                                                                                      \
        n = seal(&kp, 0, c++, (utime), buf);                                                 \
        assert_int_equal(signing_verify(&t, &r, buf, n, 0, (now), WINDOW_US, NULL), (want)); \
    } while (0)
    AT(NOW_US + WINDOW_US, NOW_US, SIGNING_OK);
    AT(NOW_US - WINDOW_US, NOW_US, SIGNING_OK);
    AT(NOW_US + WINDOW_US + 1, NOW_US, SIGNING_REJECTED(SIGNING_REJECT_STALE));
    assert_int_equal(signing_replay_last(&r, kp.pub.key_id), 2); /* stale: counter not raised */
    AT(NOW_US - WINDOW_US - 1, NOW_US, SIGNING_REJECTED(SIGNING_REJECT_STALE));
    AT(INT64_MIN, NOW_US, SIGNING_REJECTED(SIGNING_REJECT_STALE));
    AT(INT64_MAX, NOW_US, SIGNING_REJECTED(SIGNING_REJECT_STALE));
    AT(INT64_MAX, -NOW_US, SIGNING_OK); /* clock unknown (negative): no window */
#undef AT
    assert_int_equal(signing_replay_last(&r, kp.pub.key_id), 7);
}

/* Entries of g_dir named as the atomic writer names a temporary file of NAME ("NAME.tmp-XXXXXX"). */
static int temporaries_of(const char *name)
{
    char prefix[64];
    const struct dirent *e;
    DIR *d = opendir(g_dir);
    int n = 0;
    snprintf(prefix, sizeof prefix, "%s.tmp", name);
    assert_non_null(d);
    while ((e = readdir(d)) != NULL) n += strncmp(e->d_name, prefix, strlen(prefix)) == 0;
    closedir(d);
    return n;
}

static void test_restart(void **st)
{
    signing_keypair_t kp;
    signing_trust_t t;
    signing_replay_t r;
    uint8_t buf[SIGNING_MAX_ENVELOPE];
    char path[300];
    struct stat sb;
    size_t n;
    FILE *fp;
    (void)st;
    assert_int_equal(signing_generate(&kp), 0);
    trust_of(&kp, &t);
    snprintf(path, sizeof path, "%s/replay.state", g_dir);
    assert_int_equal(signing_replay_open(&r, path, NULL, 0), 0); /* no file: first start */
    n = seal(&kp, 0, 41, NOW_US, buf);
    assert_int_equal(signing_verify(&t, &r, buf, n, 0, NOW_US, WINDOW_US, NULL), SIGNING_OK);
    assert_int_equal(stat(path, &sb), 0);
    assert_int_equal(sb.st_mode & 0777, 0600);
    assert_int_equal(temporaries_of("replay.state"), 0); /* no temporary file left */
    /* restart: a fresh state from the file refuses the message and the ones before */
    assert_int_equal(signing_replay_open(&r, path, NULL, 0), 0);
    assert_int_equal(signing_replay_last(&r, kp.pub.key_id), 41);
    assert_int_equal(signing_verify(&t, &r, buf, n, 0, NOW_US, WINDOW_US, NULL), SIGNING_REJECTED(SIGNING_REJECT_REPLAY));
    n = seal(&kp, 0, 42, NOW_US, buf);
    assert_int_equal(signing_verify(&t, &r, buf, n, 0, NOW_US, WINDOW_US, NULL), SIGNING_OK);
    assert_int_equal(signing_replay_open(&r, path, NULL, 0), 0);
    assert_int_equal(signing_replay_last(&r, kp.pub.key_id), 42);
    /* a damaged state file stops the node instead of forgetting the counters */
    fp = fopen(path, "w");
    assert_non_null(fp);
    fputs("flock-replay 1\nzz 12\n", fp);
    fclose(fp);
    {
        char err[600] = "";
        assert_int_equal(signing_replay_open(&r, path, err, sizeof err), -1);
        assert_non_null(strstr(err, ":2:"));
    }
    fp = fopen(path, "w");
    assert_non_null(fp);
    fputs("something else\n", fp);
    fclose(fp);
    assert_int_equal(signing_replay_open(&r, path, NULL, 0), -1);
}

static void write_text(const char *path, const char *text, mode_t mode)
{
    FILE *fp = fopen(path, "w");
    assert_non_null(fp);
    fputs(text, fp);
    fclose(fp);
    assert_int_equal(chmod(path, mode), 0);
}

static void test_key_files(void **st)
{
    signing_keypair_t kp, back;
    signing_public_t pub;
    char base[300], key[310], pubp[310], err[600], line[400];
    struct stat sb;
    FILE *fp;
    (void)st;
    snprintf(base, sizeof base, "%s/k1", g_dir);
    snprintf(key, sizeof key, "%s.key", base);
    snprintf(pubp, sizeof pubp, "%s.pub", base);
    assert_int_equal(signing_generate(&kp), 0);
    assert_int_equal(signing_write_keypair(base, &kp, 0, err, sizeof err), 0);
    assert_int_equal(stat(key, &sb), 0);
    assert_int_equal(sb.st_mode & 0777, 0600);
    assert_int_equal(signing_read_secret(key, &back, err, sizeof err), 0);
    assert_memory_equal(back.sk, kp.sk, sizeof kp.sk);
    assert_int_equal(back.pub.key_id, kp.pub.key_id);
    assert_int_equal(signing_read_public(pubp, &pub, err, sizeof err), 0);
    assert_memory_equal(pub.pk, kp.pub.pk, 32);
    assert_int_equal(pub.key_id, kp.pub.key_id);
    /* never replaced without overwrite */
    assert_int_equal(signing_write_keypair(base, &kp, 0, err, sizeof err), -1);
    /* permissions: anything beyond the owner is refused */
    assert_int_equal(chmod(key, 0640), 0);
    assert_int_equal(signing_read_secret(key, &back, err, sizeof err), -1);
    assert_non_null(strstr(err, "0640"));
    assert_int_equal(chmod(key, 0604), 0);
    assert_int_equal(signing_read_secret(key, &back, err, sizeof err), -1);
    assert_int_equal(chmod(key, 0400), 0);
    assert_int_equal(signing_read_secret(key, &back, err, sizeof err), 0);
    /* wrong type */
    assert_int_equal(signing_read_public(key, &pub, err, sizeof err), -1);
    assert_non_null(strstr(err, "secret key file"));
    assert_int_equal(chmod(pubp, 0600), 0);
    assert_int_equal(signing_read_secret(pubp, &back, err, sizeof err), -1);
    assert_non_null(strstr(err, "public key file"));
    /* wrong length: one hex digit short, one too many */
    fp = fopen(pubp, "r");
    assert_non_null(fgets(line, sizeof line, fp));
    fclose(fp);
    line[strlen(line) - 2] = '\n';
    line[strlen(line) - 1] = '\0';
    write_text(pubp, line, 0644);
    assert_int_equal(signing_read_public(pubp, &pub, err, sizeof err), -1);
    assert_non_null(strstr(err, "64 hex digits"));
    write_text(pubp, "flock-ed25519-public 000000000000000000000000000000000000000000000000000000000000000000\n", 0644);
    assert_int_equal(signing_read_public(pubp, &pub, err, sizeof err), -1);
    write_text(pubp, "flock-ed25519-public zz00000000000000000000000000000000000000000000000000000000000000\n", 0644);
    assert_int_equal(signing_read_public(pubp, &pub, err, sizeof err), -1);
    write_text(pubp, "ssh-ed25519 AAAAC3NzaC1lZDI1NTE5AAAAI\n", 0644);
    assert_int_equal(signing_read_public(pubp, &pub, err, sizeof err), -1);
    assert_int_equal(signing_read_public("/nonexistent/x.pub", &pub, err, sizeof err), -1);
    /* a secret whose public half is not its seed's */
    fp = fopen(key, "r");
    assert_non_null(fgets(line, sizeof line, fp));
    fclose(fp);
    line[strlen(line) - 2] = line[strlen(line) - 2] == '0' ? '1' : '0';
    assert_int_equal(chmod(key, 0600), 0);
    write_text(key, line, 0600);
    assert_int_equal(signing_read_secret(key, &back, err, sizeof err), -1);
    assert_non_null(strstr(err, "corrupt"));
}

static void test_gate(void **st)
{
    follower_auth_t a;
    follower_auth_pass_t pass;
    signing_keypair_t kp;
    char base[300], pubp[310];
    uint8_t plain[256], buf[SIGNING_MAX_ENVELOPE];
    size_t np, n;
    (void)st;
    follower_auth_init(&a, 1);
    np = state_bytes(0, NOW_US, plain, sizeof plain);
    /* no keys: plain passes (and the status says so), signed cannot be checked */
    assert_int_equal(follower_auth_check(&a, FOLLOWER_SRC_LEADER, plain, np, 0, NOW_US, "L", &pass), 1);
    assert_ptr_equal(pass.data, plain);
    assert_int_equal(pass.is_signed, 0);
    assert_int_equal(signing_generate(&kp), 0);
    n = seal(&kp, 0, 1, NOW_US, buf);
    assert_int_equal(follower_auth_check(&a, FOLLOWER_SRC_LEADER, buf, n, 0, NOW_US, "L", &pass), 0);
    assert_int_equal(a.rejected[SIGNING_REJECT_UNKNOWN_KEY], 1);
    /* with a key: signed passes with its inner state, plain is refused */
    snprintf(base, sizeof base, "%s/gate", g_dir);
    snprintf(pubp, sizeof pubp, "%s.pub", base);
    assert_int_equal(signing_write_keypair(base, &kp, 0, NULL, 0), 0);
    assert_int_equal(follower_auth_trust(&a, FOLLOWER_SRC_LEADER, pubp), 0);
    assert_int_equal(follower_auth_signing(&a), 1);
    assert_int_equal(follower_auth_check(&a, FOLLOWER_SRC_LEADER, buf, n, 0, NOW_US, "L", &pass), 1);
    assert_int_equal(pass.is_signed, 1);
    assert_int_equal(pass.len, np);
    assert_memory_equal(pass.data, plain, np);
    assert_int_equal(follower_auth_check(&a, FOLLOWER_SRC_LEADER, buf, n, 0, NOW_US, "L", &pass), 0);
    assert_int_equal(follower_auth_check(&a, FOLLOWER_SRC_LEADER, plain, np, 0, NOW_US, "L", &pass), 0);
    /* the leader's key does not authenticate the own state channel */
    assert_int_equal(follower_auth_check(&a, FOLLOWER_SRC_OWN, plain, np, 1, NOW_US, "O", &pass), 1);
    n = seal(&kp, 1, 2, NOW_US, buf);
    assert_int_equal(follower_auth_check(&a, FOLLOWER_SRC_OWN, buf, n, 1, NOW_US, "O", &pass), 0);
    assert_int_equal(a.rejected[SIGNING_REJECT_UNKNOWN_KEY], 2);
    assert_int_equal(a.rejected[SIGNING_REJECT_REPLAY], 1);
    assert_int_equal(a.rejected[SIGNING_REJECT_UNSIGNED], 1);
    assert_int_equal(a.n_rejected, 4);
    assert_int_equal(a.n_signed_ok, 1);
    {
        flock_security_status_t s;
        follower_auth_status(&a, NOW_US, 3, &s);
        assert_int_equal(s.signing, 1);
        assert_int_equal(s.n_trusted, 1);
        assert_int_equal(s.n_own_trusted, 0);
        assert_int_equal(s.n_rejected, 4);
        assert_int_equal(s.rejected[FLOCK_SECURITY_STATUS_T_REJECT_UNKNOWN_KEY], 2);
    }
}

/* The attacker's findings: a signed inner state that does not decode exactly, or with
 * bytes after it, is MALFORMED and uses up no counter; short messages and unknown
 * fingerprints are MALFORMED, only a plain aircraft_state_t is UNSIGNED. */
static void test_gate_departures(void **st)
{
    follower_auth_t a;
    follower_auth_pass_t pass;
    signing_keypair_t kp;
    char base[300], pubp[310];
    uint8_t plain[256], inner[300], buf[SIGNING_MAX_ENVELOPE];
    size_t np, n, i;
    (void)st;
    follower_auth_init(&a, 1);
    a.quiet = 1;
    assert_int_equal(signing_generate(&kp), 0);
    snprintf(base, sizeof base, "%s/departures", g_dir);
    snprintf(pubp, sizeof pubp, "%s.pub", base);
    assert_int_equal(signing_write_keypair(base, &kp, 0, NULL, 0), 0);
    assert_int_equal(follower_auth_trust(&a, FOLLOWER_SRC_LEADER, pubp), 0);
    np = state_bytes(0, NOW_US, plain, sizeof plain);
    /* validly signed, but the inner bytes are not an aircraft_state_t (its hash is wrong) */
    memcpy(inner, plain, np);
    inner[0] ^= 0x40;
    n = signing_seal(&kp, 0, 5, NOW_US, inner, np, buf, sizeof buf);
    assert_int_equal(follower_auth_check(&a, FOLLOWER_SRC_LEADER, buf, n, 0, NOW_US, "L", &pass), 0);
    /* ... truncated by one byte */
    n = signing_seal(&kp, 0, 5, NOW_US, plain, np - 1, buf, sizeof buf);
    assert_int_equal(follower_auth_check(&a, FOLLOWER_SRC_LEADER, buf, n, 0, NOW_US, "L", &pass), 0);
    /* ... 12 trailing bytes after a complete state */
    memcpy(inner, plain, np);
    memset(inner + np, 0xab, 12);
    n = signing_seal(&kp, 0, 5, NOW_US, inner, np + 12, buf, sizeof buf);
    assert_int_equal(follower_auth_check(&a, FOLLOWER_SRC_LEADER, buf, n, 0, NOW_US, "L", &pass), 0);
    assert_int_equal(a.rejected[SIGNING_REJECT_MALFORMED], 3);
    assert_int_equal(a.n_signed_ok, 0);
    assert_int_equal(signing_replay_last(&a.replay, kp.pub.key_id), 0); /* no counter used up */
    /* so the genuine message with the same counter is still accepted */
    n = signing_seal(&kp, 0, 5, NOW_US, plain, np, buf, sizeof buf);
    assert_int_equal(follower_auth_check(&a, FOLLOWER_SRC_LEADER, buf, n, 0, NOW_US, "L", &pass), 1);
    assert_int_equal(a.n_signed_ok, 1);
    /* under 8 bytes: malformed, whatever the bytes */
    for (i = 0; i < 8; i++) {
        assert_int_equal(follower_auth_check(&a, FOLLOWER_SRC_LEADER, plain, i, 0, NOW_US, "L", &pass), 0);
    }
    assert_int_equal(a.rejected[SIGNING_REJECT_MALFORMED], 3 + 8);
    /* neither fingerprint: malformed; a plain aircraft_state_t: unsigned */
    memcpy(inner, plain, np);
    inner[3] ^= 1;
    assert_int_equal(follower_auth_check(&a, FOLLOWER_SRC_LEADER, inner, np, 0, NOW_US, "L", &pass), 0);
    assert_int_equal(a.rejected[SIGNING_REJECT_MALFORMED], 3 + 8 + 1);
    assert_int_equal(a.rejected[SIGNING_REJECT_UNSIGNED], 0);
    assert_int_equal(follower_auth_check(&a, FOLLOWER_SRC_LEADER, plain, np, 0, NOW_US, "L", &pass), 0);
    assert_int_equal(a.rejected[SIGNING_REJECT_UNSIGNED], 1);
    assert_int_equal(a.n_rejected, 3 + 8 + 1 + 1);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_sign_verify),     cmocka_unit_test(test_every_byte_tampered),
        cmocka_unit_test(test_sender_and_key),  cmocka_unit_test(test_counters),
        cmocka_unit_test(test_window_edges),    cmocka_unit_test(test_restart),
        cmocka_unit_test(test_key_files),       cmocka_unit_test(test_gate),
        cmocka_unit_test(test_gate_departures),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
