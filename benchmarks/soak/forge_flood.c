/*
 * forge_flood - for benchmarks/soak/soak.py: a burst of forged leader states on
 * FLOCK_STATE_<id>, RATE messages a second for SECONDS, each an envelope that names the
 * trusted key (PUB, the leader's .pub) but is signed by another key, so the follower must run
 * the full Ed25519 verification before refusing it (REJECT_BAD_SIGNATURE): the costliest
 * forgery there is. Prints how many it sent.
 * usage: forge_flood ID PUB RATE SECONDS   (exit codes: docs/architecture.md)
 */
#define _POSIX_C_SOURCE 200809L

#include <lcm/lcm.h>
#include <stdio.h>
#include <string.h>
#include <time.h>

#include "flock/flock_aircraft_state_t.h"
#include "flock/host/channels.h"
#include "flock/host/clock.h"
#include "flock/host/exit.h"
#include "flock/host/parse.h"
#include "signing.h"

int main(int argc, char **argv)
{
    signing_keypair_t forger;
    signing_public_t victim;
    flock_aircraft_state_t s;
    uint8_t state[256], env[SIGNING_MAX_ENVELOPE];
    char err[600], ch[32];
    int64_t start, sent = 0, total, id;
    double rate, seconds;
    lcm_t *lcm;
    host_parse_status_t st;
    int n;
    if (argc != 5) {
        fprintf(stderr, "usage: forge_flood ID PUB RATE SECONDS\n");
        return HOST_EXIT_USAGE;
    }
    if ((st = host_parse_int64(argv[1], 0, INT32_MAX, &id)) != HOST_PARSE_OK)
        return host_option_error("forge_flood", "ID", argv[1], st, 0, INT32_MAX);
    if ((st = host_parse_double(argv[3], 0.001, 1e6, &rate)) != HOST_PARSE_OK)
        return host_option_error("forge_flood", "RATE", argv[3], st, 0.001, 1e6);
    if ((st = host_parse_double(argv[4], 0.001, 1e6, &seconds)) != HOST_PARSE_OK)
        return host_option_error("forge_flood", "SECONDS", argv[4], st, 0.001, 1e6);
    err[0] = '\0';
    if (signing_init() != 0 || signing_generate(&forger) != 0) return HOST_EXIT_FAILURE;
    if (signing_read_public(argv[2], &victim, err, sizeof err) != 0) {
        fprintf(stderr, "forge_flood: %s\n", err);
        return HOST_EXIT_BAD_INPUT;
    }
    forger.pub.key_id = victim.key_id; /* names the trusted key: only the signature fails */
    lcm = lcm_create(NULL);
    if (lcm == NULL) return HOST_EXIT_IO;
    host_channel(ch, sizeof ch, HOST_CH_STATE, (int32_t)id);
    memset(&s, 0, sizeof s);
    s.aircraft_id = (int32_t)id;
    s.altitude_m = 170.0f;
    s.airspeed_mps = 14.0f;
    s.valid = FLOCK_AIRCRAFT_STATE_T_VALID_ALL;
    total = (int64_t)(rate * seconds);
    start = host_mono_us();
    while (sent < total) {
        const int64_t due = (int64_t)((double)(host_mono_us() - start) * 1e-6 * rate);
        if (sent >= due) {
            struct timespec ts = {0, 200000};
            nanosleep(&ts, NULL);
            continue;
        }
        s.utime = 1700000000000000LL + sent;
        s.seq = sent;
        n = flock_aircraft_state_t_encode(state, 0, sizeof state, &s);
        n = (int)signing_seal(&forger, (int32_t)id, 1000000000LL + sent, s.utime, state, (size_t)n, env, sizeof env);
        lcm_publish(lcm, ch, env, (unsigned)n);
        sent++;
    }
    lcm_destroy(lcm);
    printf("forge_flood: %lld forged states in %.1f s\n", (long long)sent, (double)(host_mono_us() - start) * 1e-6);
    return HOST_EXIT_OK;
}
