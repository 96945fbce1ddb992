/*
 * cmd_source - a stand-in for flock-follower in the bridge's rule tests (e2e_rules.sh): publishes
 * roll_command_t MODE_FLOCK with a fixed roll on FLOCK_CMD_<id> at 5 Hz for a given time.
 * usage: cmd_source LCM_URL ID ROLL_RAD DURATION_S
 */
#define _DEFAULT_SOURCE 1
#include <lcm/lcm.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

#include "flock/flock_roll_command_t.h"
#include "flock/host/clock.h"
#include "flock/host/exit.h"
#include "flock/host/parse.h"

int main(int argc, char **argv)
{
    lcm_t *lcm;
    flock_roll_command_t c;
    char channel[64];
    int64_t id = 0;
    double roll = 0.0, duration = 0.0;
    int i, n;
    if (argc != 5 || host_parse_int64(argv[2], 0, 1000000, &id) != HOST_PARSE_OK ||
        host_parse_double(argv[3], -1.0, 1.0, &roll) != HOST_PARSE_OK ||
        host_parse_double(argv[4], 0.0, 3600.0, &duration) != HOST_PARSE_OK) {
        fprintf(stderr, "usage: cmd_source LCM_URL ID ROLL_RAD DURATION_S\n");
        return HOST_EXIT_USAGE;
    }
    lcm = lcm_create(argv[1]);
    if (!lcm) {
        fprintf(stderr, "cmd_source: cannot open LCM %s\n", argv[1]);
        return HOST_EXIT_IO;
    }
    memset(&c, 0, sizeof c);
    c.aircraft_id = (int32_t)id;
    c.mode = FLOCK_ROLL_COMMAND_T_MODE_FLOCK;
    c.roll_cmd_rad = (float)roll;
    c.cost_g = 10.0f;
    snprintf(channel, sizeof channel, "FLOCK_CMD_%d", c.aircraft_id);
    n = (int)(duration * 5.0);
    for (i = 0; i < n; i++) {
        c.utime = host_wall_us();
        c.step = i;
        flock_roll_command_t_publish(lcm, channel, &c);
        usleep(200000);
    }
    lcm_destroy(lcm);
    return 0;
}
