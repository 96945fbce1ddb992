/*
 * flock-follower - the follower node: LCM leader state + own state in, roll
 * command + status out, every 2 s. See docs/follower.md.
 */
#define _POSIX_C_SOURCE 200809L

#include <getopt.h>
#include <lcm/lcm.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "flock/flock_bench_tick_t.h"
#include "flock/flock_security_status_t.h"
#include "flock/host/channels.h"
#include "flock/host/clock.h"
#include "flock/host/exit.h"
#include "flock/host/memory.h"
#include "flock/host/parse.h"
#include "flock/host/stop.h"
#include "flock/host/table_file.h"
#include "follower_auth.h"
#include "follower_core.h"

#define PROGRAM "flock-follower"

typedef struct node {
    follower_t core;
    lcm_t *lcm;
    char cmd_channel[128];
    char sec_channel[HOST_CHANNEL_BYTES];
    follower_auth_t auth; /* the authentication gate (follower_auth.h) */
    int lockstep;
    int verbose;
    int64_t step_us;
    int64_t last_tick_us; /* -1 before the first tick */
    int64_t tick_step;
    int have_tick;        /* a tick arrived and awaits its decision */
    int last_tick_final;
    int64_t n_bad_ticks;
} node_t;

/* What the command line says. */
typedef struct options {
    follower_config_t cfg;
    const char *table_path;
    const char *url;
    char tick_ch[128];
    char leader_ch[128];
    char state_ch[128];
    char cmd_ch[128];
    int lockstep;
    int verbose;
    double max_runtime_s;
    const char *trust[2][SIGNING_MAX_KEYS]; /* --trust, --own-trust: key files */
    int n_trust[2];
    const char *replay_state;               /* --replay-state FILE */
    double replay_lease_s;                  /* --replay-lease-s; < 0: the default */
    int allow_unsigned;                     /* --allow-unsigned: no warning without keys */
    double sig_window_s;                    /* --sig-window-s */
    int lock_memory;                        /* --lock-memory: mlockall at start */
} options_t;

static int64_t node_now_us(const node_t *n)
{
    if (n->lockstep) {
        return n->last_tick_us >= 0 ? n->last_tick_us + n->step_us : -1;
    }
    return host_wall_us();
}

static void on_state(node_t *n, int src, const lcm_recv_buf_t *rbuf, const char *channel)
{
    follower_auth_pass_t pass;
    const int32_t want = src == FOLLOWER_SRC_LEADER ? n->core.cfg.leader_id : n->core.cfg.self_id;
    int rc;
    if (n->lockstep) { /* the bench's time: a lease of T s is T simulated seconds */
        n->auth.lease_clock_us = n->last_tick_us >= 0 ? n->last_tick_us : SIGNING_CLOCK_UNKNOWN;
    }
    if (!follower_auth_check(&n->auth, src, rbuf->data, rbuf->data_size, want, node_now_us(n), channel,
                             &pass)) {
        return; /* refused: counted, never used */
    }
    rc = follower_on_state(&n->core, src, pass.data, pass.len, node_now_us(n));
    if (rc == FOLLOWER_ACCEPTED && !pass.is_signed) {
        n->auth.n_unsigned_ok++;
    }
    if (rc > 0 && n->verbose) {
        fprintf(stderr, "flock-follower %d: rejected message on %s (reason %d)\n",
                n->core.cfg.self_id, channel, FOLLOWER_REJECT_REASON(rc));
    }
}

static void on_leader(const lcm_recv_buf_t *rbuf, const char *channel, void *user)
{
    on_state((node_t *)user, FOLLOWER_SRC_LEADER, rbuf, channel);
}

static void on_own(const lcm_recv_buf_t *rbuf, const char *channel, void *user)
{
    on_state((node_t *)user, FOLLOWER_SRC_OWN, rbuf, channel);
}

static void on_tick(const lcm_recv_buf_t *rbuf, const char *channel, void *user)
{
    node_t *n = (node_t *)user;
    flock_bench_tick_t t;
    (void)channel;
    if (rbuf->data_size > 0x7fffffff ||
        flock_bench_tick_t_decode(rbuf->data, 0, (int)rbuf->data_size, &t) < 0 || t.utime <= 0 ||
        t.step < 0 || (n->last_tick_us >= 0 && t.utime <= n->last_tick_us)) {
        n->n_bad_ticks++;
        return;
    }
    n->last_tick_us = t.utime;
    n->tick_step = t.step;
    n->have_tick = 1;
    n->last_tick_final = t.last ? 1 : 0;
}

static void publish_decision(node_t *n, int64_t t_us, int64_t step)
{
    flock_roll_command_t cmd;
    flock_security_status_t sec;
    follower_decide(&n->core, t_us, step, &cmd);
    /* the status first: whoever has the command has the status of the same instant */
    follower_auth_status(&n->auth, t_us, step, &sec);
    flock_security_status_t_publish(n->lcm, n->sec_channel, &sec);
    flock_roll_command_t_publish(n->lcm, n->cmd_channel, &cmd);
    if (n->verbose) {
        fprintf(stderr,
                "flock-follower %d: step %lld mode %d cmd %.0f deg g %.1f z=(%.1f, %.1f, %.0f deg) "
                "leader age %.1f s%s rejected %d\n",
                cmd.aircraft_id, (long long)step, cmd.mode,
                (double)(cmd.roll_cmd_rad / FLOCK_DEG_TO_RAD_F), (double)cmd.cost_g,
                (double)cmd.z[0], (double)cmd.z[1], (double)(cmd.z[2] / FLOCK_DEG_TO_RAD_F),
                cmd.leader_age_us >= 0 ? (double)cmd.leader_age_us * 1e-6 : 0.0,
                cmd.leader_age_us >= 0 ? "" : " (never heard)", cmd.n_rejected);
    }
}

static void usage(FILE *out)
{
    fprintf(out,
            "usage: flock-follower --id N --leader M [--table FILE] [options]\n"
            "\n"
            "Follower node: subscribes to FLOCK_STATE_<leader> and FLOCK_STATE_<id>, decides every\n"
            "step (2 s) and publishes flock.roll_command_t on FLOCK_CMD_<id>.\n"
            "\n"
            "  -i, --id N               own aircraft id (required)\n"
            "  -l, --leader M           leader's aircraft id (required)\n"
            "  -t, --table FILE         policy table (.flkt); required for --controller table\n"
            "  -c, --controller NAME    table (default) | pursuit (the baseline law)\n"
            "  -u, --lcm-url URL        LCM provider (default: $LCM_DEFAULT_URL or LCM's default)\n"
            "      --lockstep           decide on FLOCK_TICK messages instead of the wall clock\n"
            "      --tick-channel CH    lock-step clock channel (FLOCK_TICK)\n"
            "      --leader-channel CH  (FLOCK_STATE_<leader>)\n"
            "      --state-channel CH   (FLOCK_STATE_<id>)\n"
            "      --cmd-channel CH     (FLOCK_CMD_<id>)\n"
            "      --step-s S           decision period (2)\n"
            "      --leader-timeout-s S leader data older than this is stale (6)\n"
            "      --own-timeout-s S    own state older than this is missing (3)\n"
            "      --lost-roll-deg D    roll flown while the leader is stale (-10)\n"
            "      --max-speed-mps V    plausibility: fastest believable ground speed (30)\n"
            "      --pursuit-gain K     baseline law: roll per heading error (0.75)\n"
            "      --pursuit-lead-s S   baseline law: aim ahead of the leader, s (12)\n"
            "      --pursuit-blend-m D  baseline law: heading blend distance, m (60)\n"
            "      --drift-lead-s S     drift feedback, both controllers: decide from where the\n"
            "                           estimated relative drift carries the aircraft in S s\n"
            "                           (0 = off, the default; 0..30)\n"
            "      --drift-rho R        the drift feedback's AR(1) estimate: the relative drift\n"
            "                           persists with lag-1 correlation R per step (flock-rollid\n"
            "                           drift); the lead forecasts R + R^2 + ... steps of it\n"
            "                           (0 = the smoothed estimate, the default; 0..1)\n"
            "      --drift-sigma-m S    AR(1): the drift's spread per axis and step, m (3)\n"
            "      --drift-noise-m N    AR(1): the measurement's noise per axis and step, m (0.5)\n"
            "      --max-runtime-s S    exit after this long (0 = run until signalled)\n"
            "      --trust FILE.pub     act only on leader state signed by this key (repeatable);\n"
            "                           without any, unsigned state is accepted (insecure)\n"
            "      --own-trust FILE.pub the same for the own state channel (repeatable)\n"
            "      --replay-state FILE  highest counter seen per key, kept across restarts\n"
            "      --replay-lease-s T   write the replay state about once per T s per key, a\n"
            "                           bound ahead of the counters (5; 0: after every message)\n"
            "      --allow-unsigned     no start-up warning when no key is given (a bench or a\n"
            "                           deliberate unsigned set-up; the status still says so)\n"
            "      --sig-window-s S     signed state must be this close to the node's clock (2)\n"
            "      --lock-memory        lock all memory, now and later, faulted in whole (mlockall):\n"
            "                           no page fault in flight; needs LimitMEMLOCK= (flock@.service)\n"
            "  -v, --verbose            one line per decision on stderr\n"
            "  -h, --help               this text\n"
            "\n"
            "Exit status: 0 normal end (signal, final tick or --max-runtime-s), 1 bad configuration,\n"
            "2 bad usage, 3 the table, a key or the replay state file cannot be used, 4 LCM cannot\n"
            "be set up or the memory cannot be locked (docs/architecture.md).\n");
}

enum {
    OPT_LOCKSTEP = 256,
    OPT_TICK_CH,
    OPT_LEADER_CH,
    OPT_STATE_CH,
    OPT_CMD_CH,
    OPT_STEP,
    OPT_LEADER_TO,
    OPT_OWN_TO,
    OPT_LOST_ROLL,
    OPT_MAX_SPEED,
    OPT_P_GAIN,
    OPT_P_LEAD,
    OPT_P_BLEND,
    OPT_DRIFT_LEAD,
    OPT_DRIFT_RHO,
    OPT_DRIFT_SIGMA,
    OPT_DRIFT_NOISE,
    OPT_MAX_RUNTIME,
    OPT_SIG_WINDOW,
    OPT_TRUST,
    OPT_OWN_TRUST,
    OPT_REPLAY_STATE,
    OPT_REPLAY_LEASE,
    OPT_ALLOW_UNSIGNED,
    OPT_LOCK_MEMORY
};

/* The range of each numeric option (open or closed ends as set_number() checks them). */
static const struct number_range {
    int opt;
    double lo, hi;
} number_ranges[] = {
    {OPT_STEP, 0.0, 3600.0},     {OPT_LEADER_TO, 0.0, 3600.0}, {OPT_OWN_TO, 0.0, 3600.0},
    {OPT_LOST_ROLL, -30.0, 30.0}, {OPT_MAX_SPEED, 0.0, 1000.0}, {OPT_P_GAIN, 0.0, 100.0},
    {OPT_P_LEAD, 0.0, 100.0},    {OPT_P_BLEND, 0.0, 10000.0},  {OPT_MAX_RUNTIME, 0.0, 1e9},
    {OPT_SIG_WINDOW, 0.0, 600.0}, {OPT_DRIFT_LEAD, 0.0, 30.0},  {OPT_DRIFT_RHO, 0.0, 1.0},
    {OPT_DRIFT_SIGMA, 0.0, 1000.0}, {OPT_DRIFT_NOISE, 0.0, 1000.0}, {OPT_REPLAY_LEASE, 0.0, 3600.0}};

static const struct number_range *number_range_of(int opt)
{
    size_t i;
    for (i = 0; i < sizeof number_ranges / sizeof number_ranges[0]; i++) {
        if (number_ranges[i].opt == opt) {
            return &number_ranges[i];
        }
    }
    return NULL;
}

/* Sets the numeric option opt to v. Returns 0, 1 (v out of range) or -1 (no such option). */
static int set_number(options_t *o, int opt, double v)
{
    follower_config_t *cfg = &o->cfg;
    switch (opt) {
    case OPT_STEP:
        if (!(v > 0.0 && v < 3600.0)) return 1;
        cfg->step_s = (float)v;
        return 0;
    case OPT_LEADER_TO:
        if (!(v > 0.0 && v < 3600.0)) return 1;
        return host_seconds_to_us(v, &cfg->leader_timeout_us) == HOST_PARSE_OK ? 0 : 1;
    case OPT_OWN_TO:
        if (!(v > 0.0 && v < 3600.0)) return 1;
        return host_seconds_to_us(v, &cfg->own_timeout_us) == HOST_PARSE_OK ? 0 : 1;
    case OPT_LOST_ROLL:
        if (!(v >= -30.0 && v <= 30.0)) return 1;
        cfg->lost_roll_rad = (float)v * FLOCK_DEG_TO_RAD_F;
        return 0;
    case OPT_MAX_SPEED:
        if (!(v > 0.0 && v < 1000.0)) return 1;
        cfg->max_speed_mps = (float)v;
        return 0;
    case OPT_P_GAIN:
        if (!(v > 0.0 && v < 100.0)) return 1;
        cfg->pursuit_gain = (float)v;
        return 0;
    case OPT_P_LEAD:
        if (!(v >= 0.0 && v < 100.0)) return 1;
        cfg->pursuit_lead_s = (float)v;
        return 0;
    case OPT_P_BLEND:
        if (!(v >= 0.0 && v < 10000.0)) return 1;
        cfg->pursuit_blend_m = (float)v;
        return 0;
    case OPT_DRIFT_LEAD:
        if (!(v >= 0.0 && v <= 30.0)) return 1;
        cfg->drift_lead_s = (float)v;
        return 0;
    case OPT_DRIFT_RHO:
        if (!(v >= 0.0 && v < 1.0)) return 1;
        cfg->drift_rho = (float)v;
        return 0;
    case OPT_DRIFT_SIGMA:
        if (!(v >= 0.0 && v <= 1000.0)) return 1;
        cfg->drift_sigma_m = (float)v;
        return 0;
    case OPT_DRIFT_NOISE:
        if (!(v >= 0.0 && v <= 1000.0)) return 1;
        cfg->drift_noise_m = (float)v;
        return 0;
    case OPT_MAX_RUNTIME:
        if (!(v >= 0.0 && v <= 1e9)) return 1;
        o->max_runtime_s = v;
        return 0;
    case OPT_SIG_WINDOW:
        if (!(v > 0.0 && v <= 600.0)) return 1;
        o->sig_window_s = v;
        return 0;
    case OPT_REPLAY_LEASE:
        if (!(v >= 0.0 && v <= 3600.0)) return 1;
        o->replay_lease_s = v;
        return 0;
    default: return -1;
    }
}

/* A numeric option's text: parsed, range-checked and set. Returns 0, or HOST_EXIT_USAGE after the line. */
static int number_option(options_t *o, int opt, const char *name, const char *text)
{
    const struct number_range *r = number_range_of(opt);
    double v = 0.0;
    host_parse_status_t st = host_parse_double(text, -1e300, 1e300, &v);
    char option[64];
    snprintf(option, sizeof option, "--%s", name);
    if (r == NULL) {
        usage(stderr);
        return HOST_EXIT_USAGE;
    }
    if (st == HOST_PARSE_OK && set_number(o, opt, v) != 0) {
        st = HOST_PARSE_RANGE;
    }
    return st == HOST_PARSE_OK ? 0 : host_option_error(PROGRAM, option, text, st, r->lo, r->hi);
}

/* An aircraft id option (--id, --leader). Returns 0, or HOST_EXIT_USAGE after the line. */
static int set_id(int32_t *id, const char *text, const char *option)
{
    int64_t v = 0;
    const host_parse_status_t st = host_parse_int64(text, 0, INT32_MAX, &v);
    if (st != HOST_PARSE_OK) {
        return host_option_error(PROGRAM, option, text, st, 0.0, (double)INT32_MAX);
    }
    *id = (int32_t)v;
    return 0;
}

/* A --trust or --own-trust key file for channel src. Returns 0, or HOST_EXIT_USAGE after the message. */
static int add_trust(options_t *o, int src, const char *path)
{
    if (o->n_trust[src] >= SIGNING_MAX_KEYS) {
        fprintf(stderr, "flock-follower: at most %d keys per channel\n", SIGNING_MAX_KEYS);
        return HOST_EXIT_USAGE;
    }
    o->trust[src][o->n_trust[src]++] = path;
    return 0;
}

/* Reads the command line into o. Returns -1 to go on, or the exit status (0 after --help). */
static int parse_options(int argc, char **argv, options_t *o)
{
    static const struct option opts[] = {
        {"id", required_argument, NULL, 'i'},
        {"leader", required_argument, NULL, 'l'},
        {"table", required_argument, NULL, 't'},
        {"controller", required_argument, NULL, 'c'},
        {"lcm-url", required_argument, NULL, 'u'},
        {"lockstep", no_argument, NULL, OPT_LOCKSTEP},
        {"tick-channel", required_argument, NULL, OPT_TICK_CH},
        {"leader-channel", required_argument, NULL, OPT_LEADER_CH},
        {"state-channel", required_argument, NULL, OPT_STATE_CH},
        {"cmd-channel", required_argument, NULL, OPT_CMD_CH},
        {"step-s", required_argument, NULL, OPT_STEP},
        {"leader-timeout-s", required_argument, NULL, OPT_LEADER_TO},
        {"own-timeout-s", required_argument, NULL, OPT_OWN_TO},
        {"lost-roll-deg", required_argument, NULL, OPT_LOST_ROLL},
        {"max-speed-mps", required_argument, NULL, OPT_MAX_SPEED},
        {"pursuit-gain", required_argument, NULL, OPT_P_GAIN},
        {"pursuit-lead-s", required_argument, NULL, OPT_P_LEAD},
        {"pursuit-blend-m", required_argument, NULL, OPT_P_BLEND},
        {"drift-lead-s", required_argument, NULL, OPT_DRIFT_LEAD},
        {"drift-rho", required_argument, NULL, OPT_DRIFT_RHO},
        {"drift-sigma-m", required_argument, NULL, OPT_DRIFT_SIGMA},
        {"drift-noise-m", required_argument, NULL, OPT_DRIFT_NOISE},
        {"max-runtime-s", required_argument, NULL, OPT_MAX_RUNTIME},
        {"sig-window-s", required_argument, NULL, OPT_SIG_WINDOW},
        {"trust", required_argument, NULL, OPT_TRUST},
        {"own-trust", required_argument, NULL, OPT_OWN_TRUST},
        {"replay-state", required_argument, NULL, OPT_REPLAY_STATE},
        {"replay-lease-s", required_argument, NULL, OPT_REPLAY_LEASE},
        {"allow-unsigned", no_argument, NULL, OPT_ALLOW_UNSIGNED},
        {"lock-memory", no_argument, NULL, OPT_LOCK_MEMORY},
        {"verbose", no_argument, NULL, 'v'},
        {"help", no_argument, NULL, 'h'},
        {NULL, 0, NULL, 0}};
    int have_id = 0, have_leader = 0;
    int opt, longindex = -1, rc;

    while ((opt = getopt_long(argc, argv, "i:l:t:c:u:vh", opts, &longindex)) != -1) {
        switch (opt) {
        case 'i':
            if ((rc = set_id(&o->cfg.self_id, optarg, "--id")) != 0) return rc;
            have_id = 1;
            break;
        case 'l':
            if ((rc = set_id(&o->cfg.leader_id, optarg, "--leader")) != 0) return rc;
            have_leader = 1;
            break;
        case 't': o->table_path = optarg; break;
        case 'c':
            if (strcmp(optarg, "table") == 0) {
                o->cfg.controller = FLOCK_ROLL_COMMAND_T_CONTROLLER_TABLE;
            } else if (strcmp(optarg, "pursuit") == 0) {
                o->cfg.controller = FLOCK_ROLL_COMMAND_T_CONTROLLER_PURSUIT;
            } else {
                fprintf(stderr, "flock-follower: unknown controller '%s' (table | pursuit)\n", optarg);
                return HOST_EXIT_USAGE;
            }
            break;
        case 'u': o->url = optarg; break;
        case 'v': o->verbose = 1; break;
        case 'h': usage(stdout); return 0;
        case OPT_LOCKSTEP: o->lockstep = 1; break;
        case OPT_TICK_CH: snprintf(o->tick_ch, sizeof o->tick_ch, "%s", optarg); break;
        case OPT_LEADER_CH: snprintf(o->leader_ch, sizeof o->leader_ch, "%s", optarg); break;
        case OPT_STATE_CH: snprintf(o->state_ch, sizeof o->state_ch, "%s", optarg); break;
        case OPT_CMD_CH: snprintf(o->cmd_ch, sizeof o->cmd_ch, "%s", optarg); break;
        case OPT_TRUST:
        case OPT_OWN_TRUST:
            if ((rc = add_trust(o, opt == OPT_TRUST ? FOLLOWER_SRC_LEADER : FOLLOWER_SRC_OWN, optarg)) != 0) return rc;
            break;
        case OPT_REPLAY_STATE: o->replay_state = optarg; break;
        case OPT_ALLOW_UNSIGNED: o->allow_unsigned = 1; break;
        case OPT_LOCK_MEMORY: o->lock_memory = 1; break;
        case '?': usage(stderr); return HOST_EXIT_USAGE;
        default:
            if ((rc = number_option(o, opt, longindex >= 0 ? opts[longindex].name : "?", optarg)) != 0) {
                return rc;
            }
            break;
        }
        longindex = -1;
    }
    if (optind < argc || !have_id || !have_leader) {
        fprintf(stderr, "flock-follower: --id and --leader are required\n");
        usage(stderr);
        return HOST_EXIT_USAGE;
    }
    if (o->cfg.self_id == o->cfg.leader_id) {
        fprintf(stderr, "flock-follower: --id and --leader must differ\n");
        return HOST_EXIT_USAGE;
    }
    if (o->cfg.controller == FLOCK_ROLL_COMMAND_T_CONTROLLER_TABLE && o->table_path == NULL) {
        fprintf(stderr, "flock-follower: --table FILE is required for the table controller\n");
        return HOST_EXIT_USAGE;
    }
    /* Default channels. */
    if (o->leader_ch[0] == '\0') {
        host_channel(o->leader_ch, sizeof o->leader_ch, HOST_CH_STATE, o->cfg.leader_id);
    }
    if (o->state_ch[0] == '\0') {
        host_channel(o->state_ch, sizeof o->state_ch, HOST_CH_STATE, o->cfg.self_id);
    }
    if (o->cmd_ch[0] == '\0') {
        host_channel(o->cmd_ch, sizeof o->cmd_ch, HOST_CH_CMD, o->cfg.self_id);
    }
    return -1;
}

/* Sets up the authentication gate from the options. Returns 0, or HOST_EXIT_BAD_INPUT. */
static int auth_open(follower_auth_t *a, const options_t *o)
{
    int src, i;
    follower_auth_init(a, o->cfg.self_id);
    if (o->sig_window_s > 0.0) {
        host_seconds_to_us(o->sig_window_s, &a->window_us); /* at most 600 s: always fits */
    }
    if (signing_init() != 0) {
        fprintf(stderr, "flock-follower: libsodium cannot be initialised\n");
        return HOST_EXIT_FAILURE;
    }
    for (src = 0; src < 2; src++) {
        for (i = 0; i < o->n_trust[src]; i++) {
            if (follower_auth_trust(a, src, o->trust[src][i]) != 0) return HOST_EXIT_BAD_INPUT;
        }
    }
    if (o->replay_state != NULL && follower_auth_state_file(a, o->replay_state) != 0) {
        return HOST_EXIT_BAD_INPUT;
    }
    if (o->replay_lease_s >= 0.0) {
        a->replay.lease_us = (int64_t)(o->replay_lease_s * 1e6);
    }
    if (!follower_auth_signing(a) && !o->allow_unsigned) {
        fprintf(stderr,
                "flock-follower %d: WARNING: no --trust key: UNSIGNED leader state is accepted; "
                "anyone who can transmit on the link can steer this aircraft (docs/security.md)\n",
                o->cfg.self_id);
    }
    return 0;
}

/* The MODE_STARTING message: once when up, and in lock-step every second until the clock runs. */
static void say_hello(node_t *n, int64_t t_us)
{
    flock_roll_command_t hello;
    follower_starting(&n->core, t_us, &hello);
    hello.step = -1;
    flock_roll_command_t_publish(n->lcm, n->cmd_channel, &hello);
}

/* Opens LCM and subscribes. Returns 0, or HOST_EXIT_IO after the message. */
static int node_open(node_t *n, const options_t *o)
{
    n->lcm = lcm_create(o->url);
    if (n->lcm == NULL) {
        fprintf(stderr, "flock-follower: cannot create LCM (%s)\n", o->url ? o->url : "default URL");
        return HOST_EXIT_IO;
    }
    lcm_subscribe(n->lcm, o->leader_ch, on_leader, n);
    lcm_subscribe(n->lcm, o->state_ch, on_own, n);
    if (n->lockstep) {
        lcm_subscribe(n->lcm, o->tick_ch, on_tick, n);
    }
    return 0;
}

/* Decides every step (real time) or on every tick (lock-step) until a signal, the final
 * tick or max_runtime_s (0: no limit). */
static void run_node(node_t *n, double max_runtime_s)
{
    const int64_t start = host_mono_us();
    int64_t next_decision = start + n->step_us;
    int64_t decision_count = 0;
    int64_t next_hello = start + 1000000;
    while (!host_stop_requested()) {
        int timeout_ms = 100;
        const int64_t now = host_mono_us();
        if (max_runtime_s > 0.0 && (double)(now - start) * 1e-6 > max_runtime_s) {
            break;
        }
        if (!n->lockstep) {
            const int64_t wait = next_decision - now;
            if (wait <= 0) {
                publish_decision(n, host_wall_us(), decision_count++);
                next_decision += n->step_us;
                if (next_decision < now) {
                    next_decision = now + n->step_us; /* fell behind: re-phase */
                }
                continue;
            }
            timeout_ms = wait > 100000 ? 100 : (int)(wait / 1000) + 1;
        }
        if (n->lockstep && n->last_tick_us < 0 && now >= next_hello) {
            /* Until the clock starts, say hello every second: a bench started after
             * this node (hardware in the loop) must hear it too. */
            say_hello(n, 0);
            next_hello = now + 1000000;
        }
        if (lcm_handle_timeout(n->lcm, timeout_ms) < 0) {
            if (!host_stop_requested()) { /* a signal interrupts the wait: not an error */
                fprintf(stderr, "flock-follower: LCM receive failed\n");
            }
            break;
        }
        if (n->lockstep && n->have_tick) {
            n->have_tick = 0;
            publish_decision(n, n->last_tick_us, n->tick_step);
            if (n->last_tick_final) {
                break;
            }
        }
    }
}

int main(int argc, char **argv)
{
    options_t o;
    node_t n;
    host_table_file_t table;
    char err[600];
    int rc;

    memset(&o, 0, sizeof o);
    memset(&table, 0, sizeof table);
    o.replay_lease_s = -1.0;
    follower_config_default(&o.cfg);
    snprintf(o.tick_ch, sizeof o.tick_ch, "%s", HOST_CH_TICK);
    rc = parse_options(argc, argv, &o);
    if (rc >= 0) {
        return rc;
    }
    /* first, so that the table, LCM's buffers and its thread's stack are faulted in as made */
    if (o.lock_memory && host_lock_memory(err, sizeof err) != 0) {
        fprintf(stderr, "flock-follower: %s\n", err);
        return HOST_EXIT_IO;
    }
    if (o.table_path != NULL && (rc = host_table_load(&table, o.table_path, err, sizeof err)) != HOST_EXIT_OK) {
        fprintf(stderr, "flock-follower: %s\n", err);
        return rc;
    }
    memset(&n, 0, sizeof n);
    n.last_tick_us = -1;
    n.lockstep = o.lockstep;
    n.verbose = o.verbose;
    snprintf(n.cmd_channel, sizeof n.cmd_channel, "%s", o.cmd_ch);
    host_channel(n.sec_channel, sizeof n.sec_channel, HOST_CH_SECURITY, o.cfg.self_id);
    if ((rc = auth_open(&n.auth, &o)) != 0) {
        host_table_free(&table);
        return rc;
    }
    if (follower_init(&n.core, &o.cfg, o.table_path ? &table.table : NULL) != FLOCK_OK) {
        fprintf(stderr, "flock-follower: bad configuration\n");
        host_table_free(&table);
        return HOST_EXIT_FAILURE;
    }
    n.step_us = (int64_t)((double)o.cfg.step_s * 1e6);
    if ((rc = node_open(&n, &o)) != 0) {
        host_table_free(&table);
        return rc;
    }
    host_stop_on_signals();
    say_hello(&n, n.lockstep ? 0 : host_wall_us());
    if (n.verbose) {
        fprintf(stderr, "flock-follower %d: up, leader %d, %s controller, %s mode\n", o.cfg.self_id,
                o.cfg.leader_id,
                o.cfg.controller == FLOCK_ROLL_COMMAND_T_CONTROLLER_TABLE ? "table" : "pursuit",
                n.lockstep ? "lock-step" : "real-time");
    }
    run_node(&n, o.max_runtime_s);
    if (o.replay_state != NULL) {
        fprintf(stderr,
                "flock-follower %d: replay state %s: %lld writes, %d failed, %.3f s writing, %lld signed "
                "states accepted\n",
                o.cfg.self_id, o.replay_state, (long long)n.auth.replay.n_writes, n.auth.replay.save_errors,
                (double)n.auth.replay.write_us * 1e-6, (long long)n.auth.n_signed_ok);
    }
    lcm_destroy(n.lcm);
    host_table_free(&table);
    return HOST_EXIT_OK;
}
