/*
 * forge_flood - for benchmarks/soak/soak.py: a burst of forged leader states on
 * FLOCK_STATE_<id>, RATE messages a second for SECONDS, each an envelope that names the
 * trusted key (PUB, the leader's .pub) but is signed by another key, so the follower must run
 * the full Ed25519 verification before refusing it (REJECT_BAD_SIGNATURE): the costliest
 * forgery there is. Prints how many it sent.
 * usage: forge_flood ID PUB RATE SECONDS
 */
#define _POSIX_C_SOURCE 200809L

#include <lcm/lcm.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "flock/flock_aircraft_state_t.h"
#include "signing.h"

static int64_t mono_us(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (int64_t)ts.tv_sec * 1000000 + ts.tv_nsec / 1000;
}

int main(int argc, char **argv)
{
    signing_keypair_t forger;
    signing_public_t victim;
    flock_aircraft_state_t s;
    uint8_t state[256], env[SIGNING_MAX_ENVELOPE];
    char err[600], ch[32];
    int64_t start, sent = 0, total;
    double rate, seconds;
    lcm_t *lcm;
    int id, n;
    if (argc != 5) {
        fprintf(stderr, "usage: forge_flood ID PUB RATE SECONDS\n");
        return 1;
    }
    id = atoi(argv[1]);
    rate = atof(argv[3]);
    seconds = atof(argv[4]);
    if (signing_init() != 0 || signing_read_public(argv[2], &victim, err, sizeof err) != 0 ||
        !(rate > 0) || !(seconds > 0) || signing_generate(&forger) != 0) {
        fprintf(stderr, "forge_flood: %s\n", err[0] ? err : "bad arguments");
        return 1;
    }
    forger.pub.key_id = victim.key_id; /* names the trusted key: only the signature fails */
    lcm = lcm_create(NULL);
    if (lcm == NULL) return 1;
    snprintf(ch, sizeof ch, "FLOCK_STATE_%d", id);
    memset(&s, 0, sizeof s);
    s.aircraft_id = id;
    s.altitude_m = 170.0f;
    s.airspeed_mps = 14.0f;
    s.valid = FLOCK_AIRCRAFT_STATE_T_VALID_ALL;
    total = (int64_t)(rate * seconds);
    start = mono_us();
    while (sent < total) {
        const int64_t due = (int64_t)((double)(mono_us() - start) * 1e-6 * rate);
        if (sent >= due) {
            struct timespec ts = {0, 200000};
            nanosleep(&ts, NULL);
            continue;
        }
        s.utime = 1700000000000000LL + sent;
        s.seq = sent;
        n = flock_aircraft_state_t_encode(state, 0, sizeof state, &s);
        n = (int)signing_seal(&forger, id, 1000000000LL + sent, s.utime, state, (size_t)n, env, sizeof env);
        lcm_publish(lcm, ch, env, (unsigned)n);
        sent++;
    }
    lcm_destroy(lcm);
    printf("forge_flood: %lld forged states in %.1f s\n", (long long)sent, (double)(mono_us() - start) * 1e-6);
    return 0;
}
