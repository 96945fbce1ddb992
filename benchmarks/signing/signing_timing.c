/*
 * signing_timing - the cost of signed state (docs/security.md, docs/RESULTS.md "Signed
 * state"): time per message to seal (encode + Ed25519 sign) an aircraft_state_t, to parse
 * an envelope, to verify it (signing_verify(): key lookup, signature, counter, window) with
 * the replay state in memory and with its state file written (fsync, rename) on every
 * accepted message. Prints the CPU model first.
 * usage: signing_timing [N] [STATE_DIR]   (N messages per figure, default 20000; the state
 *        file goes to STATE_DIR, default /tmp, and is timed over N / 20 messages)
 */
#define _POSIX_C_SOURCE 200809L

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "flock/flock_aircraft_state_t.h"
#include "flock/host/clock.h"
#include "flock/host/machine.h"
#include "flock/host/parse.h"
#include "signing.h"

static double now_s(void)
{
    return (double)host_mono_us() * 1e-6;
}

static void report(const char *what, double seconds, long n)
{
    printf("%-44s %9.2f us/message  (%ld messages)\n", what, seconds / (double)n * 1e6, n);
}

int main(int argc, char **argv)
{
    int64_t n_messages = 20000;
    const host_parse_status_t st = argc > 1 ? host_parse_int64(argv[1], 20, 100000000, &n_messages) : HOST_PARSE_OK;
    const long n = (long)n_messages;
    const char *dir = argc > 2 ? argv[2] : "/tmp";
    signing_keypair_t kp;
    signing_trust_t trust;
    signing_replay_t replay;
    flock_aircraft_state_t s;
    uint8_t state[256], (*env)[SIGNING_MAX_ENVELOPE];
    size_t *len;
    char cpu[200], path[600];
    const int64_t t0 = 1700000000000000LL;
    double t;
    long i, ok = 0, nf;
    int sn = 0;
    if (st != HOST_PARSE_OK) return host_option_error("signing_timing", "N", argv[1], st, 20, 1e8);
    if (signing_init() != 0 || signing_generate(&kp) != 0) return 1;
    env = malloc((size_t)n * sizeof *env);
    len = malloc((size_t)n * sizeof *len);
    if (env == NULL || len == NULL) return 1;
    host_cpu_model(cpu, sizeof cpu);
    printf("CPU: %s (%ld online)\n", cpu, sysconf(_SC_NPROCESSORS_ONLN));
    memset(&s, 0, sizeof s);
    s.aircraft_id = 0;
    s.x_m = 120.0;
    s.y_m = -40.0;
    s.airspeed_mps = 14.0f;
    s.valid = FLOCK_AIRCRAFT_STATE_T_VALID_ALL;
    t = now_s();
    for (i = 0; i < n; i++) {
        s.utime = t0 + i * 100000;
        s.seq = i;
        sn = flock_aircraft_state_t_encode(state, 0, sizeof state, &s);
        len[i] = signing_seal(&kp, 0, i + 1, s.utime, state, (size_t)sn, env[i], SIGNING_MAX_ENVELOPE);
        if (len[i] == 0) return 1;
    }
    report("seal (encode + sign)", now_s() - t, n);
    printf("envelope: %zu bytes (aircraft_state_t %d bytes)\n", len[0], sn);
    memset(&trust, 0, sizeof trust);
    signing_trust_add(&trust, &kp.pub);
    {
        signing_envelope_t e;
        t = now_s();
        for (i = 0; i < n; i++) ok += signing_parse(env[i], len[i], &e) == 0;
        report("parse only", now_s() - t, n);
    }
    signing_replay_open(&replay, NULL, NULL, 0);
    t = now_s();
    for (i = 0; i < n; i++) {
        ok += signing_verify(&trust, &replay, env[i], len[i], 0, t0 + i * 100000, 2000000, NULL) == SIGNING_OK;
    }
    report("verify, replay state in memory", now_s() - t, n);
    snprintf(path, sizeof path, "%s/signing_timing.%ld.replay", dir, (long)getpid());
    signing_replay_open(&replay, path, NULL, 0);
    nf = n / 20;
    t = now_s();
    for (i = 0; i < nf; i++) {
        ok += signing_verify(&trust, &replay, env[i], len[i], 0, t0 + i * 100000, 2000000, NULL) == SIGNING_OK;
    }
    report("verify + state file (fsync, rename)", now_s() - t, nf);
    printf("state file in %s\n", dir);
    unlink(path);
    if (ok != 2 * n + nf) {
        fprintf(stderr, "signing_timing: %ld of %ld checks failed\n", 2 * n + nf - ok, 2 * n + nf);
        return 1;
    }
    free(env);
    free(len);
    return 0;
}
