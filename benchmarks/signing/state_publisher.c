/*
 * state_publisher - for benchmarks/signing/follower-cpu.sh: publishes a leader's and a
 * follower's aircraft_state_t at RATE Hz for SECONDS on FLOCK_STATE_0 and FLOCK_STATE_1,
 * signed with KEY (a flock-keygen secret) and OWN_KEY, or plain without keys.
 * usage: state_publisher RATE SECONDS [KEY OWN_KEY]
 */
#define _POSIX_C_SOURCE 200809L

#include <lcm/lcm.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "flock/flock_aircraft_state_t.h"
#include "flock/host/channels.h"
#include "flock/host/clock.h"
#include "flock/host/exit.h"
#include "flock/host/parse.h"
#include "signing.h"

static void send_state(lcm_t *lcm, const signing_keypair_t *kp, int id, int64_t counter, int64_t t, double x)
{
    flock_aircraft_state_t s;
    uint8_t buf[256], env[SIGNING_MAX_ENVELOPE];
    char ch[HOST_CHANNEL_BYTES];
    int n;
    memset(&s, 0, sizeof s);
    s.utime = t;
    s.aircraft_id = id;
    s.seq = counter;
    s.x_m = x;
    s.y_m = id * 100.0;
    s.altitude_m = 170.0f;
    s.airspeed_mps = 14.0f;
    s.valid = FLOCK_AIRCRAFT_STATE_T_VALID_ALL;
    host_channel(ch, sizeof ch, HOST_CH_STATE, id);
    n = flock_aircraft_state_t_encode(buf, 0, sizeof buf, &s);
    if (kp == NULL) {
        lcm_publish(lcm, ch, buf, (unsigned)n);
    } else {
        const size_t len = signing_seal(kp, id, counter, t, buf, (size_t)n, env, sizeof env);
        lcm_publish(lcm, ch, env, (unsigned)len);
    }
}

int main(int argc, char **argv)
{
    signing_keypair_t kp[2];
    char err[600];
    double rate = 0.0, seconds = 0.0;
    int64_t k, n, start;
    lcm_t *lcm;
    host_parse_status_t st;
    const int sign = argc == 5;
    if (argc != 3 && argc != 5) {
        fprintf(stderr, "usage: state_publisher RATE SECONDS [KEY OWN_KEY]\n");
        return HOST_EXIT_USAGE;
    }
    if ((st = host_parse_double(argv[1], 0.001, 10000.0, &rate)) != HOST_PARSE_OK) {
        return host_option_error("state_publisher", "RATE", argv[1], st, 0.001, 10000.0);
    }
    if ((st = host_parse_double(argv[2], 0.001, 1e6, &seconds)) != HOST_PARSE_OK) {
        return host_option_error("state_publisher", "SECONDS", argv[2], st, 0.001, 1e6);
    }
    if (signing_init() != 0) return HOST_EXIT_FAILURE;
    if (sign && (signing_read_secret(argv[3], &kp[0], err, sizeof err) != 0 ||
                 signing_read_secret(argv[4], &kp[1], err, sizeof err) != 0)) {
        fprintf(stderr, "state_publisher: %s\n", err);
        return HOST_EXIT_BAD_INPUT;
    }
    lcm = lcm_create(NULL);
    if (lcm == NULL) return HOST_EXIT_IO;
    n = (int64_t)(rate * seconds);
    start = host_wall_us();
    for (k = 0; k < n; k++) {
        const int64_t due = start + (int64_t)((double)k * 1e6 / rate);
        int64_t wait = due - host_wall_us();
        if (wait > 0) {
            struct timespec ts = {(time_t)(wait / 1000000), (long)(wait % 1000000) * 1000};
            nanosleep(&ts, NULL);
        }
        send_state(lcm, sign ? &kp[0] : NULL, 0, k + 1, host_wall_us(), 14.0 * (double)k / rate);
        send_state(lcm, sign ? &kp[1] : NULL, 1, k + 1, host_wall_us(), -200.0 + 14.0 * (double)k / rate);
    }
    lcm_destroy(lcm);
    return 0;
}
