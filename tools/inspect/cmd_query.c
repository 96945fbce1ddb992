/*
 * cmd_query.c - `flock-inspect query FILE`: the table's command for one
 * relative state (metres, degrees) or for a leader and a follower state,
 * through the runtime's own decision path (flock_table_decide()).
 */
#include <getopt.h>
#include <math.h>
#include <string.h>

#include "inspect.h"
#include "json.h"

static void usage(FILE *out)
{
    fputs("usage: flock-inspect query [--z1 M] [--z2 M] [--z3 DEG] [--z4 DEG] [--z5 DEG] [--z6 DEG]\n"
          "                           [--prev-cmd DEG] [--json] FILE\n"
          "       flock-inspect query --leader X,Y,HDG,ROLL,SPEED,CMD --follower X,Y,HDG,ROLL,SPEED,CMD\n"
          "                           [--prev-cmd DEG] [--json] FILE\n"
          "\n"
          "Prints the table's roll command for a relative state, or for a leader and a\n"
          "follower given as aircraft states: the quantized grid point, the table's\n"
          "action, the resulting (rate-limited) roll command, the cost g(z) and whether\n"
          "the state was clamped at the grid's edge. It runs the runtime's decision\n"
          "path, exactly as a follower does.\n"
          "\n"
          "  --z1 M, --z2 M   follower position ahead of / left of the leader, metres (default 0)\n"
          "  --z3 DEG         heading difference psi_f - psi_l, degrees (default 0)\n"
          "  --z4 DEG         follower roll, degrees (positive = right wing down; default 0)\n"
          "  --z5 DEG         leader roll, degrees (default 0)\n"
          "  --z6 DEG         leader roll command, degrees (default 0)\n"
          "  --leader LIST, --follower LIST\n"
          "                   aircraft state: east m, north m, heading deg (CCW from east),\n"
          "                   roll deg, airspeed m/s, roll command deg\n"
          "  --prev-cmd DEG   the follower's previous roll command, for the 10-degree rate\n"
          "                   limit (default: the follower's roll command with --follower,\n"
          "                   otherwise the quantized z4, i.e. no limiting)\n"
          "  --json           print one JSON object instead of text\n"
          "  -h, --help       show this help\n"
          "\n"
          "Example: flock-inspect query --z1 -80 --z2 20 --z3 30 policy.flkt\n"
          "\n"
          "Exit status: 0 ok, 2 usage error (also: state values out of range),\n"
          "3 unreadable or corrupt file.\n",
          out);
}

static void print_text(const flock_table_t *t, const float z_in[FLOCK_DIMS], const flock_decision_t *d,
                       int status, double unlimited_cmd, float rho, float dist, double prev_cmd)
{
    char v[FLOCK_DIMS][32];
    int i;
    for (i = 0; i < FLOCK_DIMS; i++) {
        inspect_format_value(v[i], sizeof v[i], inspect_axis_to_human(i, (double)z_in[i]));
    }
    printf("state         z1 = %s m, z2 = %s m, z3 = %s deg, z4 = %s deg, z5 = %s deg, z6 = %s deg\n", v[0], v[1],
           v[2], v[3], v[4], v[5]);
    for (i = 0; i < FLOCK_DIMS; i++) {
        inspect_format_value(v[i], sizeof v[i], inspect_axis_to_human(i, inspect_axis_value(&t->grid, i, d->idx[i])));
    }
    printf("grid point    z1 = %s m, z2 = %s m, z3 = %s deg, z4 = %s deg, z5 = %s deg, z6 = %s deg\n", v[0], v[1],
           v[2], v[3], v[4], v[5]);
    printf("              index (%lu, %lu, %lu, %lu, %lu, %lu), flat %lu\n", (unsigned long)d->idx[0],
           (unsigned long)d->idx[1], (unsigned long)d->idx[2], (unsigned long)d->idx[3], (unsigned long)d->idx[4],
           (unsigned long)d->idx[5], (unsigned long)d->flat);
    printf("clamped       ");
    if (status == FLOCK_CLAMPED) {
        int first = 1;
        for (i = 0; i < FLOCK_DIMS; i++) {
            if (d->clamped_mask & (1u << i)) {
                printf("%s%s", first ? "yes: " : ", ", inspect_axis_name(i));
                first = 0;
            }
        }
        printf(" outside the grid, the edge value was used\n");
    } else {
        printf("no\n");
    }
    inspect_format_value(v[0], sizeof v[0], inspect_axis_to_human(FLOCK_Z4, unlimited_cmd));
    printf("action        %s (command %s deg: %s)\n", inspect_action_str(d->action), v[0],
           d->action == 0 ? "hold the quantized roll" : d->action < 0 ? "one step left" : "one step right");
    inspect_format_value(v[0], sizeof v[0], inspect_axis_to_human(FLOCK_Z4, (double)d->roll_cmd_rad));
    inspect_format_value(v[1], sizeof v[1], inspect_axis_to_human(FLOCK_Z4, prev_cmd));
    printf("roll command  %s deg%s (previous command %s deg)\n", v[0],
           d->rate_limited ? ", rate limited" : "", v[1]);
    printf("cost g(z)     %.4g m (distance rho = %.4g m, outside the %s by %.4g m; a = %g m, b = %g m)\n",
           (double)d->cost_g, (double)rho, flock_cost_has_slot(&t->cost) ? "slot" : "annulus", (double)dist,
           (double)t->cost.a_m, (double)t->cost.b_m);
}

static void print_json(const flock_table_t *t, const float z_in[FLOCK_DIMS], const flock_decision_t *d,
                       int status, double unlimited_cmd, float rho, float dist, double prev_cmd)
{
    json_t j;
    int i;
    json_init(&j, stdout);
    json_object_begin(&j, NULL);
    json_object_begin(&j, "state");
    for (i = 0; i < FLOCK_DIMS; i++) {
        char key[16];
        snprintf(key, sizeof key, "%s_%s", inspect_axis_name(i), inspect_axis_unit(i));
        json_number(&j, key, inspect_axis_to_human(i, (double)z_in[i]));
    }
    json_object_end(&j);
    json_object_begin(&j, "grid_point");
    for (i = 0; i < FLOCK_DIMS; i++) {
        char key[16];
        snprintf(key, sizeof key, "%s_%s", inspect_axis_name(i), inspect_axis_unit(i));
        json_number(&j, key, inspect_axis_to_human(i, inspect_axis_value(&t->grid, i, d->idx[i])));
    }
    json_object_end(&j);
    json_array_begin(&j, "index");
    for (i = 0; i < FLOCK_DIMS; i++) {
        json_uint(&j, NULL, d->idx[i]);
    }
    json_array_end(&j);
    json_uint(&j, "flat", d->flat);
    json_bool(&j, "clamped", status == FLOCK_CLAMPED);
    json_array_begin(&j, "clamped_axes");
    for (i = 0; i < FLOCK_DIMS; i++) {
        if (d->clamped_mask & (1u << i)) {
            json_string(&j, NULL, inspect_axis_name(i));
        }
    }
    json_array_end(&j);
    json_int(&j, "action", d->action);
    json_number(&j, "action_cmd_deg", inspect_axis_to_human(FLOCK_Z4, unlimited_cmd));
    json_number(&j, "roll_cmd_deg", inspect_axis_to_human(FLOCK_Z4, (double)d->roll_cmd_rad));
    json_number(&j, "prev_cmd_deg", inspect_axis_to_human(FLOCK_Z4, prev_cmd));
    json_bool(&j, "rate_limited", d->rate_limited != 0);
    json_number(&j, "cost_g_m", (double)d->cost_g);
    json_number(&j, "rho_m", (double)rho);
    json_number(&j, "d_m", (double)dist);
    json_object_end(&j);
    json_finish(&j);
}

static int parse_aircraft(const char *text, const char *what, flock_aircraft_t *ac)
{
    double v[6];
    if (inspect_parse_list(text, v, 6) != 0) {
        inspect_error("query", "--%s needs six numbers X,Y,HEADING_DEG,ROLL_DEG,AIRSPEED_MPS,CMD_DEG, not '%s'",
                            what, text);
        return -1;
    }
    ac->x_m = (float)v[0];
    ac->y_m = (float)v[1];
    ac->heading_rad = (float)inspect_axis_from_human(FLOCK_Z3, v[2]);
    ac->roll_rad = (float)inspect_axis_from_human(FLOCK_Z4, v[3]);
    ac->airspeed_mps = (float)v[4];
    ac->roll_cmd_rad = (float)inspect_axis_from_human(FLOCK_Z4, v[5]);
    if (flock_aircraft_validate(ac) != FLOCK_OK) {
        inspect_error("query", "--%s %s: %s (limits: |x|, |y| <= 1e6 m, |roll|, |cmd| < 90 deg, "
                            "0 <= airspeed <= 200 m/s)", what, text, flock_strerror(flock_aircraft_validate(ac)));
        return -1;
    }
    return 0;
}

int cmd_query(int argc, char **argv)
{
    static const struct option opts[] = {
        {"z1", required_argument, NULL, '1'},       {"z2", required_argument, NULL, '2'},
        {"z3", required_argument, NULL, '3'},       {"z4", required_argument, NULL, '4'},
        {"z5", required_argument, NULL, '5'},       {"z6", required_argument, NULL, '6'},
        {"leader", required_argument, NULL, 'l'},   {"follower", required_argument, NULL, 'f'},
        {"prev-cmd", required_argument, NULL, 'p'}, {"json", no_argument, NULL, 'j'},
        {"help", no_argument, NULL, 'h'},           {NULL, 0, NULL, 0}};
    double zh[FLOCK_DIMS] = {0, 0, 0, 0, 0, 0}, prev_deg = 0.0, prev_cmd;
    const char *leader_s = NULL, *follower_s = NULL;
    int have_z = 0, have_prev = 0, json = 0, c, rc, st, i;
    flock_aircraft_t leader, follower;
    inspect_file_t f;
    flock_decision_t d;
    float z_in[FLOCK_DIMS], g = 0, dist = 0, rho = 0;
    double unlimited = 0.0;

    optind = 0;
    opterr = 0;
    while ((c = getopt_long(argc, argv, ":h", opts, NULL)) != -1) {
        switch (c) {
        case '1': case '2': case '3': case '4': case '5': case '6':
            if (inspect_parse_double(optarg, &zh[c - '1']) != 0) {
                inspect_error("query", "--z%c needs a number, not '%s'", c, optarg);
                return HOST_EXIT_USAGE;
            }
            have_z = 1;
            break;
        case 'l': leader_s = optarg; break;
        case 'f': follower_s = optarg; break;
        case 'p':
            if (inspect_parse_double(optarg, &prev_deg) != 0) {
                inspect_error("query", "--prev-cmd needs a number of degrees, not '%s'", optarg);
                return HOST_EXIT_USAGE;
            }
            have_prev = 1;
            break;
        case 'j': json = 1; break;
        case 'h': usage(stdout); return HOST_EXIT_OK;
        default: return inspect_bad_option("query", c, argv);
        }
    }
    if (argc - optind != 1) {
        inspect_error("query", "expected one FILE (see 'flock-inspect query --help')");
        return HOST_EXIT_USAGE;
    }
    if ((leader_s != NULL) != (follower_s != NULL)) {
        inspect_error("query", "--leader and --follower go together");
        return HOST_EXIT_USAGE;
    }
    if (leader_s != NULL && have_z) {
        inspect_error("query", "give either --z1..--z6 or --leader/--follower, not both");
        return HOST_EXIT_USAGE;
    }
    if (leader_s != NULL) {
        if (parse_aircraft(leader_s, "leader", &leader) != 0 || parse_aircraft(follower_s, "follower", &follower) != 0) {
            return HOST_EXIT_USAGE;
        }
    }
    rc = inspect_load(&f, argv[optind]);
    if (rc != HOST_EXIT_OK) {
        return rc;
    }
    if (leader_s == NULL) {
        /* The relative state as a leader at the origin heading east: z comes back unchanged. */
        uint32_t idx[FLOCK_DIMS], mask = 0;
        for (i = 0; i < FLOCK_DIMS; i++) {
            z_in[i] = (float)inspect_axis_from_human(i, zh[i]);
        }
        memset(&leader, 0, sizeof leader);
        memset(&follower, 0, sizeof follower);
        leader.roll_rad = z_in[FLOCK_Z5];
        leader.roll_cmd_rad = z_in[FLOCK_Z6];
        leader.airspeed_mps = (float)f.table.airspeed_mean_mps;
        follower.x_m = z_in[FLOCK_Z1];
        follower.y_m = z_in[FLOCK_Z2];
        follower.heading_rad = z_in[FLOCK_Z3];
        follower.roll_rad = z_in[FLOCK_Z4];
        follower.airspeed_mps = (float)f.table.airspeed_mean_mps;
        st = flock_quantize(&f.table.grid, z_in, idx, &mask);
        if (st < 0) {
            inspect_error("query", "state out of range: %s", flock_strerror(st));
            inspect_unload(&f);
            return HOST_EXIT_USAGE;
        }
        prev_cmd = inspect_axis_value(&f.table.grid, FLOCK_Z4, idx[FLOCK_Z4]);
        follower.roll_cmd_rad = (float)prev_cmd;
    } else {
        prev_cmd = (double)follower.roll_cmd_rad;
    }
    if (have_prev) {
        prev_cmd = inspect_axis_from_human(FLOCK_Z4, prev_deg);
    }
    st = flock_table_decide(&f.table, &leader, &follower, (float)prev_cmd, &d);
    if (st < 0) {
        inspect_error("query", "cannot decide for this state: %s%s", flock_strerror(st),
                            st == FLOCK_ERANGE ? " (|roll|, |prev-cmd| must stay below 90 deg, positions "
                                                 "within 1000 km, angles within 64 rad)" : "");
        inspect_unload(&f);
        return HOST_EXIT_USAGE;
    }
    if (leader_s != NULL) {
        memcpy(z_in, d.z, sizeof z_in);
    } else {
        z_in[FLOCK_Z3] = d.z[FLOCK_Z3]; /* wrapped to [-180, 180) */
    }
    flock_cost(&f.table.cost, d.z, &g, &dist, &rho);
    if (inspect_action_command(&f.table.grid, d.idx[FLOCK_Z4], d.action, &unlimited) != 0) {
        unlimited = (double)d.roll_cmd_rad;
    }
    if (json) {
        print_json(&f.table, z_in, &d, st, unlimited, rho, dist, prev_cmd);
    } else {
        print_text(&f.table, z_in, &d, st, unlimited, rho, dist, prev_cmd);
    }
    inspect_unload(&f);
    return HOST_EXIT_OK;
}
