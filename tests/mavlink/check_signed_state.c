/*
 * check_signed_state - listens on FLOCK_STATE_<id> and checks what flock-mavlink --key
 * publishes (docs/security.md): every message is a signed_state_t envelope that verifies with
 * the aircraft's public key (counter above all accepted before, kept in REPLAY across runs;
 * timestamp within 2 s of when LCM received it: the bridge's delay is what is bounded, not this
 * checker's, which may be scheduled late on a busy machine), is refused as REJECT_UNKNOWN_KEY with another key and
 * as REJECT_BAD_SIGNATURE with another key under the aircraft's key id; the inner state is the
 * aircraft's and its utime is the envelope's. Exits 0 after N good messages, 1 otherwise.
 * usage: check_signed_state URL ID N TIMEOUT_S AIRCRAFT.pub OTHER.pub REPLAY
 */
#define _DEFAULT_SOURCE 1
#include <lcm/lcm.h>
#include <poll.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "flock/flock_aircraft_state_t.h"
#include "flock/host/clock.h"
#include "flock/host/parse.h"
#include "signing.h"

typedef struct check {
    int id, good, bad;
    signing_trust_t mine, other, forged;
    signing_replay_t replay, scratch;
    int64_t last_counter;
} check_t;

static void fail(check_t *c, const char *what, int rc)
{
    if (c->bad++ < 5) {
        fprintf(stderr, "check_signed_state: %s (rc %d: %s)\n", what, rc,
                rc > 0 ? signing_reason_name(SIGNING_REJECT_REASON(rc)) : "-");
    }
}

static void on_state(const lcm_recv_buf_t *rbuf, const char *channel, void *user)
{
    check_t *c = (check_t *)user;
    signing_envelope_t env;
    flock_aircraft_state_t s;
    int rc;
    (void)channel;
    if (!signing_is_envelope(rbuf->data, rbuf->data_size)) {
        fail(c, "a plain (unsigned) state was published", 0);
        return;
    }
    rc = signing_verify(&c->other, &c->scratch, rbuf->data, rbuf->data_size, c->id, -1, 0, NULL);
    if (rc != SIGNING_REJECTED(SIGNING_REJECT_UNKNOWN_KEY)) {
        fail(c, "another key is not refused as unknown", rc);
    }
    rc = signing_verify(&c->forged, &c->scratch, rbuf->data, rbuf->data_size, c->id, -1, 0, NULL);
    if (rc != SIGNING_REJECTED(SIGNING_REJECT_BAD_SIGNATURE)) {
        fail(c, "another key under the aircraft's key id is not refused as a bad signature", rc);
    }
    rc = signing_verify(&c->mine, &c->replay, rbuf->data, rbuf->data_size, c->id, rbuf->recv_utime, 2000000, &env);
    if (rc == SIGNING_REJECTED(SIGNING_REJECT_STALE)) {
        fail(c, "timing miss: the state's timestamp is more than 2 s from its receipt (the bridge or the "
                "simulated autopilot was late by over 2 s under load; the window is the point of the check)", rc);
        return;
    }
    if (rc != SIGNING_OK) {
        fail(c, "the aircraft's key does not accept it", rc);
        return;
    }
    if (flock_aircraft_state_t_decode(env.state, 0, (int)env.state_len, &s) != (int)env.state_len) {
        fail(c, "inner state does not decode", 0);
        return;
    }
    if (s.aircraft_id != c->id || s.utime != env.utime || env.counter < env.utime || env.counter <= c->last_counter) {
        fail(c, "inner state: id, utime or counter wrong", 0);
    } else {
        c->good++;
    }
    c->last_counter = env.counter;
    flock_aircraft_state_t_decode_cleanup(&s);
}

static int read_pub(const char *path, signing_public_t *pub)
{
    char err[600] = "";
    if (signing_read_public(path, pub, err, sizeof err) != 0) {
        fprintf(stderr, "check_signed_state: %s\n", err);
        return -1;
    }
    return 0;
}

/* ID N TIMEOUT_S, checked. Returns 0, or HOST_EXIT_USAGE after the line. */
static int read_numbers(char **argv, int *id, int *want, int64_t *timeout_us)
{
    int64_t v = 0;
    host_parse_status_t st;
    if ((st = host_parse_int64(argv[2], 0, INT32_MAX, &v)) != HOST_PARSE_OK)
        return host_option_error("check_signed_state", "ID", argv[2], st, 0.0, (double)INT32_MAX);
    *id = (int)v;
    if ((st = host_parse_int64(argv[3], 0, INT32_MAX, &v)) != HOST_PARSE_OK)
        return host_option_error("check_signed_state", "N", argv[3], st, 0.0, (double)INT32_MAX);
    *want = (int)v;
    if ((st = host_parse_seconds_us(argv[4], 0.0, 3600.0, timeout_us)) != HOST_PARSE_OK)
        return host_option_error("check_signed_state", "TIMEOUT_S", argv[4], st, 0.0, 3600.0);
    return 0;
}

int main(int argc, char **argv)
{
    static check_t c;
    signing_public_t a, b, forged;
    char err[600] = "", ch[64];
    lcm_t *lcm;
    int want = 0, rc;
    int64_t t_end, timeout_us = 0;
    if (argc != 8) {
        fprintf(stderr, "usage: check_signed_state URL ID N TIMEOUT_S AIRCRAFT.pub OTHER.pub REPLAY\n");
        return 2;
    }
    if ((rc = read_numbers(argv, &c.id, &want, &timeout_us)) != 0) return rc;
    t_end = host_wall_us() + timeout_us;
    if (signing_init() != 0 || read_pub(argv[5], &a) || read_pub(argv[6], &b)) return 2;
    forged = b;
    forged.key_id = a.key_id;
    signing_trust_add(&c.mine, &a);
    signing_trust_add(&c.other, &b);
    signing_trust_add(&c.forged, &forged);
    if (signing_replay_open(&c.replay, argv[7], err, sizeof err) != 0 ||
        signing_replay_open(&c.scratch, NULL, err, sizeof err) != 0) {
        fprintf(stderr, "check_signed_state: %s\n", err);
        return 2;
    }
    /* the file holds the highest counter itself (no lease ahead): a restarted bridge must
     * continue strictly above the last counter it signed, not above a follower's lease */
    c.replay.lease_us = 0;
    lcm = lcm_create(argv[1]);
    if (!lcm) return 2;
    snprintf(ch, sizeof ch, "FLOCK_STATE_%d", c.id);
    lcm_subscribe(lcm, ch, on_state, &c);
    while (c.good < want && c.bad == 0 && host_wall_us() < t_end) {
        struct pollfd p = {lcm_get_fileno(lcm), POLLIN, 0};
        if (poll(&p, 1, 100) > 0) lcm_handle(lcm);
    }
    lcm_destroy(lcm);
    printf("check_signed_state: %d signed states verified, %d failures, last counter %lld\n", c.good, c.bad,
           (long long)c.last_counter);
    if (c.good < want && c.bad == 0) {
        printf("check_signed_state: timing miss: %d of %d signed states within %s s of wall clock (at 10 Hz they "
               "take about 2 s once the link is up)\n", c.good, want, argv[4]);
    }
    return c.good >= want && c.bad == 0 ? 0 : 1;
}
