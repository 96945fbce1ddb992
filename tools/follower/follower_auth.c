/* follower_auth.c - see follower_auth.h. */
#define _POSIX_C_SOURCE 200809L

#include "follower_auth.h"

#include <stdio.h>
#include <string.h>

#include "flock/flock_aircraft_state_t.h"
#include "follower_core.h"

/* security_status_t.rejected[] has one counter per SIGNING_REJECT_* reason. */
typedef char follower_auth_reject_check[(sizeof(((flock_security_status_t *)0)->rejected) /
                                         sizeof(int32_t) == SIGNING_N_REJECT &&
                                         FLOCK_SECURITY_STATUS_T_REJECT_UNSIGNED == SIGNING_REJECT_UNSIGNED &&
                                         FLOCK_SECURITY_STATUS_T_REJECT_STALE == SIGNING_REJECT_STALE &&
                                         FLOCK_SECURITY_STATUS_T_REPLAY_FAILING == SIGNING_PERSIST_FAILING &&
                                         FLOCK_SECURITY_STATUS_T_REPLAY_OK == SIGNING_PERSIST_OK)
                                            ? 1
                                            : -1];

void follower_auth_init(follower_auth_t *a, int32_t self_id)
{
    memset(a, 0, sizeof *a);
    a->window_us = 2000000;
    a->lease_clock_us = SIGNING_CLOCK_SYSTEM;
    a->self_id = self_id;
}

int follower_auth_trust(follower_auth_t *a, int src, const char *path)
{
    signing_public_t pub;
    char err[600];
    char hex[17];
    if (signing_read_public(path, &pub, err, sizeof err) != 0) {
        fprintf(stderr, "flock-follower: --trust: %s\n", err);
        return -1;
    }
    if (signing_trust_add(&a->trust[src], &pub) != 0) {
        fprintf(stderr, "flock-follower: more than %d trusted keys\n", SIGNING_MAX_KEYS);
        return -1;
    }
    signing_key_id_hex(pub.key_id, hex);
    fprintf(stderr, "flock-follower %d: trusting key %s for the %s channel\n", a->self_id, hex,
            src == FOLLOWER_SRC_LEADER ? "leader's" : "own state");
    return 0;
}

int follower_auth_state_file(follower_auth_t *a, const char *path)
{
    char err[700];
    if (signing_replay_open(&a->replay, path, err, sizeof err) != 0) {
        fprintf(stderr, "flock-follower: --replay-state: %s\n", err);
        return -1;
    }
    return 0;
}

int follower_auth_signing(const follower_auth_t *a)
{
    return a->trust[FOLLOWER_SRC_LEADER].n > 0;
}

static int refuse(follower_auth_t *a, int reason, const char *channel, int64_t key_id)
{
    if (a->rejected[reason]++ == 0 && !a->quiet) {
        char id[17], hex[32] = "";
        if (reason != SIGNING_REJECT_UNSIGNED && reason != SIGNING_REJECT_MALFORMED) {
            signing_key_id_hex(key_id, id);
            snprintf(hex, sizeof hex, " (key %s)", id);
        }
        fprintf(stderr,
                "flock-follower %d: REFUSED state on %s: %s%s; the first of this kind, "
                "the rest are counted in FLOCK_SECURITY_%d\n",
                a->self_id, channel, signing_reason_name(reason), hex, a->self_id);
    }
    a->n_rejected++;
    return 0;
}

/* 1 if the message starts with flock.aircraft_state_t's fingerprint (a plain state). */
static int is_plain_state(const void *data, size_t len)
{
    int64_t want;
    const uint8_t *p = (const uint8_t *)data;
    uint64_t got = 0;
    int i;
    if (data == NULL || len < 8) return 0;
    want = __flock_aircraft_state_t_get_hash();
    for (i = 0; i < 8; i++) got = (got << 8) | p[i];
    return got == (uint64_t)want;
}

/* 1 if the envelope's inner bytes are exactly one aircraft_state_t (nothing after it). */
static int inner_state_decodes(const signing_envelope_t *e)
{
    flock_aircraft_state_t s;
    return e->state_len <= 0x7fffffff &&
           flock_aircraft_state_t_decode(e->state, 0, (int)e->state_len, &s) == (int)e->state_len;
}

static void warn_persist(follower_auth_t *a)
{
    const int failing = a->replay.failing;
    if (failing && !a->warned_save) {
        a->warned_save = 1;
        if (!a->quiet) {
            fprintf(stderr,
                    "flock-follower %d: WARNING: cannot write the replay state file (%s); counters "
                    "are kept in memory (status replay_state = FAILING), retried once a second\n",
                    a->self_id, a->replay.last_error);
        }
    } else if (!failing && a->warned_save) {
        a->warned_save = 0;
        if (!a->quiet) {
            fprintf(stderr, "flock-follower %d: the replay state file %s is written again\n",
                    a->self_id, a->replay.path);
        }
    }
}

int follower_auth_check(follower_auth_t *a, int src, const void *data, size_t len,
                        int32_t want_id, int64_t now_us, const char *channel,
                        follower_auth_pass_t *pass)
{
    const signing_trust_t *trust = &a->trust[src == FOLLOWER_SRC_LEADER ? 0 : 1];
    if (signing_is_envelope(data, len)) {
        signing_envelope_t e;
        const int rc = signing_check(trust, &a->replay, data, len, want_id, now_us, a->window_us, &e);
        if (rc != SIGNING_OK) {
            return refuse(a, SIGNING_REJECT_REASON(rc), channel,
                          signing_parse(data, len, &e) == 0 ? e.key_id : 0);
        }
        /* a signed state that is not exactly one aircraft_state_t is refused before its
         * counter is used up: nothing of it may count as accepted */
        if (!inner_state_decodes(&e)) {
            return refuse(a, SIGNING_REJECT_MALFORMED, channel, e.key_id);
        }
        signing_accept(&a->replay, &e, a->lease_clock_us);
        warn_persist(a);
        a->n_signed_ok++;
        pass->data = e.state;
        pass->len = e.state_len;
        pass->is_signed = 1;
        return 1;
    }
    if (trust->n > 0) {
        /* only a plain aircraft_state_t is "unsigned"; anything else is malformed */
        return refuse(a, is_plain_state(data, len) ? SIGNING_REJECT_UNSIGNED : SIGNING_REJECT_MALFORMED,
                      channel, 0);
    }
    pass->data = data;
    pass->len = len;
    pass->is_signed = 0;
    return 1;
}

void follower_auth_status(const follower_auth_t *a, int64_t utime, int64_t step,
                          flock_security_status_t *out)
{
    int i;
    memset(out, 0, sizeof *out);
    out->utime = utime;
    out->aircraft_id = a->self_id;
    out->step = step;
    out->signing = (int8_t)follower_auth_signing(a);
    out->n_trusted = a->trust[0].n;
    out->n_own_trusted = a->trust[1].n;
    out->n_signed_ok = a->n_signed_ok;
    out->n_unsigned_ok = a->n_unsigned_ok;
    out->n_rejected = a->n_rejected;
    for (i = 0; i < SIGNING_N_REJECT; i++) out->rejected[i] = a->rejected[i];
    out->replay_state = (int8_t)signing_replay_persist(&a->replay);
    out->n_replay_writes = a->replay.n_writes;
}
