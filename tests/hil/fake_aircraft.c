/*
 * fake_aircraft.c - a stand-in for a real aircraft in the --external test: publishes
 * FLOCK_STATE_<id> at 10 Hz for a given time, flying a 200 m circle around (x0, y0)
 * counter-clockwise at 18 m/s, wall-clock timestamps.
 * usage: fake_aircraft URL ID SECONDS X0 Y0
 */
#define _POSIX_C_SOURCE 200809L
#include <lcm/lcm.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "flock/flock_aircraft_state_t.h"
#include "flock/host/clock.h"

int main(int argc, char **argv)
{
    lcm_t *lcm;
    char channel[64];
    int id, k, n;
    double x0, y0;
    if (argc != 6) {
        fprintf(stderr, "usage: fake_aircraft URL ID SECONDS X0 Y0\n");
        return 1;
    }
    lcm = lcm_create(argv[1]);
    if (lcm == NULL) {
        return 3;
    }
    id = atoi(argv[2]);
    n = (int)(atof(argv[3]) * 10.0);
    x0 = atof(argv[4]);
    y0 = atof(argv[5]);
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
        flock_aircraft_state_t_publish(lcm, channel, &s);
        nanosleep(&d, NULL);
    }
    lcm_destroy(lcm);
    return 0;
}
