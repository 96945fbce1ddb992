/*
 * cmd_source - a stand-in for flock-follower in the bridge's rule tests (e2e_rules.sh): publishes
 * roll_command_t MODE_FLOCK with a fixed roll on FLOCK_CMD_<id> at 5 Hz for a given time.
 * usage: cmd_source LCM_URL ID ROLL_RAD DURATION_S
 */
#define _DEFAULT_SOURCE 1
#include <lcm/lcm.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "flock/flock_roll_command_t.h"

int main(int argc, char **argv)
{
    lcm_t *lcm;
    flock_roll_command_t c;
    char channel[64];
    int i, n;
    if (argc != 5) {
        fprintf(stderr, "usage: cmd_source LCM_URL ID ROLL_RAD DURATION_S\n");
        return 2;
    }
    lcm = lcm_create(argv[1]);
    if (!lcm) {
        fprintf(stderr, "cmd_source: cannot open LCM %s\n", argv[1]);
        return 1;
    }
    memset(&c, 0, sizeof c);
    c.aircraft_id = atoi(argv[2]);
    c.mode = FLOCK_ROLL_COMMAND_T_MODE_FLOCK;
    c.roll_cmd_rad = (float)atof(argv[3]);
    c.cost_g = 10.0f;
    snprintf(channel, sizeof channel, "FLOCK_CMD_%d", c.aircraft_id);
    n = (int)(atof(argv[4]) * 5.0);
    for (i = 0; i < n; i++) {
        struct timespec ts;
        clock_gettime(CLOCK_REALTIME, &ts);
        c.utime = (int64_t)ts.tv_sec * 1000000 + ts.tv_nsec / 1000;
        c.step = i;
        flock_roll_command_t_publish(lcm, channel, &c);
        usleep(200000);
    }
    lcm_destroy(lcm);
    return 0;
}
