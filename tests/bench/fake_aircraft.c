/*
 * fake_aircraft.c - a stand-in for a real aircraft in the --external test: publishes
 * FLOCK_STATE_<id> at 10 Hz for a given time, flying a 200 m circle around (x0, y0)
 * counter-clockwise at 18 m/s, wall-clock timestamps.
 * With KEY (a secret key file) every state is signed with it (counter: its time, as
 * flock-mavlink --key signs), and every 10th step three bad copies follow the genuine one: the
 * state of 5 steps ago again (a replay), a state 1 km away signed with ATTACKER (forged), and
 * that state unsigned. At exit it prints "genuine G replayed R forged F unsigned U".
 * usage: fake_aircraft URL ID SECONDS X0 Y0 [KEY ATTACKER]
 */
#define _POSIX_C_SOURCE 200809L
#include <lcm/lcm.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "flock/flock_aircraft_state_t.h"
#include "flock/host/clock.h"
#include "flock/host/parse.h"
#include "signing.h"

/* The numeric arguments ID SECONDS X0 Y0, checked. Returns 0, or HOST_EXIT_USAGE after the line. */
static int read_numbers(char **argv, int *id, int *steps, double *x0, double *y0)
{
    int64_t v = 0;
    double seconds = 0.0;
    host_parse_status_t st;
    if ((st = host_parse_int64(argv[2], 0, INT32_MAX, &v)) != HOST_PARSE_OK)
        return host_option_error("fake_aircraft", "ID", argv[2], st, 0.0, (double)INT32_MAX);
    *id = (int)v;
    if ((st = host_parse_double(argv[3], 0.0, 86400.0, &seconds)) != HOST_PARSE_OK)
        return host_option_error("fake_aircraft", "SECONDS", argv[3], st, 0.0, 86400.0);
    *steps = (int)(seconds * 10.0);
    if ((st = host_parse_double(argv[4], -1e7, 1e7, x0)) != HOST_PARSE_OK)
        return host_option_error("fake_aircraft", "X0", argv[4], st, -1e7, 1e7);
    if ((st = host_parse_double(argv[5], -1e7, 1e7, y0)) != HOST_PARSE_OK)
        return host_option_error("fake_aircraft", "Y0", argv[5], st, -1e7, 1e7);
    return 0;
}

static size_t seal(const signing_keypair_t *kp, const flock_aircraft_state_t *s, uint8_t *env, size_t cap)
{
    uint8_t state[SIGNING_MAX_STATE];
    const int n = flock_aircraft_state_t_encode(state, 0, (int)sizeof state, s);
    return n > 0 ? signing_seal(kp, s->aircraft_id, s->utime, s->utime, state, (size_t)n, env, cap) : 0;
}

int main(int argc, char **argv)
{
    lcm_t *lcm;
    char channel[64];
    int id = 0, k, n = 0, rc, sign = argc == 8;
    long genuine = 0, replayed = 0, forged = 0, plain = 0;
    double x0 = 0.0, y0 = 0.0;
    signing_keypair_t key, attacker;
    static uint8_t env[8][SIGNING_MAX_ENVELOPE]; /* the last 8 steps' signed states */
    size_t env_len[8] = {0};
    char err[600];
    if (argc != 6 && argc != 8) {
        fprintf(stderr, "usage: fake_aircraft URL ID SECONDS X0 Y0 [KEY ATTACKER]\n");
        return 1;
    }
    if ((rc = read_numbers(argv, &id, &n, &x0, &y0)) != 0) return rc;
    if (sign && (signing_init() != 0 || signing_read_secret(argv[6], &key, err, sizeof err) != 0 ||
                 signing_read_secret(argv[7], &attacker, err, sizeof err) != 0)) {
        fprintf(stderr, "fake_aircraft: %s\n", err);
        return 3;
    }
    lcm = lcm_create(argv[1]);
    if (lcm == NULL) {
        return 3;
    }
    snprintf(channel, sizeof channel, "FLOCK_STATE_%d", id);
    for (k = 0; k < n; ++k) {
        const double t = 0.1 * k, w = 18.0 / 200.0;
        flock_aircraft_state_t s;
        struct timespec d = {0, 100000000};
        memset(&s, 0, sizeof s);
        s.utime = host_wall_us();
        s.aircraft_id = id;
        s.seq = k;
        s.x_m = x0 + 200.0 * cos(w * t);
        s.y_m = y0 + 200.0 * sin(w * t);
        s.altitude_m = 250.0f;
        s.heading_rad = (float)atan2(cos(w * t), -sin(w * t));
        s.roll_rad = (float)-atan(18.0 * w / 9.81);
        s.airspeed_mps = 18.0f;
        s.roll_cmd_rad = s.roll_rad;
        s.valid = FLOCK_AIRCRAFT_STATE_T_VALID_ALL;
        if (!sign) {
            flock_aircraft_state_t_publish(lcm, channel, &s);
            nanosleep(&d, NULL);
            continue;
        }
        env_len[k % 8] = seal(&key, &s, env[k % 8], sizeof env[0]);
        lcm_publish(lcm, channel, env[k % 8], (unsigned)env_len[k % 8]);
        genuine++;
        if (k % 10 == 9) {
            uint8_t bad[SIGNING_MAX_ENVELOPE];
            size_t len;
            lcm_publish(lcm, channel, env[(k - 5) % 8], (unsigned)env_len[(k - 5) % 8]);
            replayed++;
            s.x_m += 1000.0;
            s.utime += 1;
            len = seal(&attacker, &s, bad, sizeof bad);
            lcm_publish(lcm, channel, bad, (unsigned)len);
            forged++;
            flock_aircraft_state_t_publish(lcm, channel, &s);
            plain++;
        }
        nanosleep(&d, NULL);
    }
    lcm_destroy(lcm);
    if (sign) {
        printf("genuine %ld replayed %ld forged %ld unsigned %ld\n", genuine, replayed, forged, plain);
    }
    return 0;
}
