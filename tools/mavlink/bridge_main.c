/*
 * flock-mavlink - the MAVLink bridge between flock-follower (LCM) and an ArduPlane autopilot
 * (MAVLink 2 over a serial port or UDP). The rules live in bridge_core.c; this file does the
 * I/O. See docs/mavlink.md.
 */
#define _DEFAULT_SOURCE 1

#include <arpa/inet.h>
#include <errno.h>
#include <fcntl.h>
#include <getopt.h>
#include <lcm/lcm.h>
#include <math.h>
#include <netinet/in.h>
#include <poll.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <termios.h>
#include <unistd.h>

#include "bridge_core.h"
#include "flock/flock_bench_info_t.h"
#include "flock/flock_bench_tick_t.h"
#include "flock/host/angle.h"
#include "flock/host/channels.h"
#include "flock/host/clock.h"
#include "flock/host/exit.h"
#include "flock/host/memory.h"
#include "flock/host/parse.h"
#include "flock/host/stop.h"
#include "flock/host/table_file.h"
#include "signing.h"

typedef struct options {
    bridge_config_t cfg;
    const char *url;
    const char *serial;
    int baud;
    const char *udp_listen;
    const char *udp_connect;
    double max_runtime_s;
    const char *key_path;
    int clock_autopilot;        /* --clock autopilot: the bridge's time is the autopilot's */
    int bench_lockstep;         /* --bench-lockstep: ... and it waits for the bench's ticks */
    int lock_memory;            /* --lock-memory: mlockall at start */
    int verbose;
    int check;                  /* --check: print the pre-flight report and exit */
    const char *table_path;     /* --table: the largest roll command from the table's command set */
    int have_max_roll;          /* --max-roll-cmd-deg given */
    double check_timeout_s;
} options_t;

/* Exit status, the project's convention (host/exit.h; docs/man/flock-mavlink.1): 0 done or
 * --check passed (every finding accepted), 1 --check found unsafe values, 2 bad options, 3 a key
 * file refused, 4 LCM or the link cannot be used (--check: no autopilot answered in time). */

/*
 * The bridge's clock (docs/mavlink.md, "Time"). wall: the system's UNIX time, read at every
 * event (aircraft; the default). autopilot: the time of the autopilot's latest SYSTEM_TIME,
 * never going back; the rules run once per TIMESYNC request, which ends one of the
 * autopilot's steps, and the answer lets it take the next (a simulated autopilot in
 * lock-step). Link and command timeouts are then measured in the autopilot's time, so a
 * busy machine slows the flight down instead of breaking the link.
 */
typedef struct bridge_clock {
    int autopilot;
    int64_t now_us;             /* autopilot: the time now */
} bridge_clock_t;

/*
 * --bench-lockstep (with --clock autopilot; docs/mavlink.md, "Time"): the autopilot's steps
 * also wait for flock-bench's lock-step, so that bench, follower, bridge and autopilot fly one
 * simulated clock. The bridge holds the autopilot (leaves its step unanswered) until the
 * follower's first message shows the bench is up, then from the first state it publishes;
 * each answer of the follower to a tick at t lets the autopilot fly on until it has published
 * a state stamped t + step (the bench's step, from FLOCK_BENCH_INFO) or later: the bench
 * waits for that state before its next tick. The answer to the run's last tick releases
 * nothing: the flight ends there, whenever the processes are stopped.
 */
typedef struct bench_gate {
    int on;
    int bench_up;               /* a message of the follower seen */
    int64_t step_us;            /* the bench's step; 0: no FLOCK_BENCH_INFO yet */
    int64_t until_us;           /* hold once a state stamped this late is published */
    int64_t last_state_us;      /* the latest published state's time; INT64_MIN: none */
    int last_tick;              /* the run's last tick seen */
    int told_no_step;
} bench_gate_t;

typedef struct node {
    bridge_t core;
    bridge_clock_t clock;
    bench_gate_t gate;
    lcm_t *lcm;
    int fd;
    int is_udp;
    struct sockaddr_in peer;
    int have_peer;
    int fixed_peer;             /* --udp-connect: the address given, never changed */
    char state_ch[HOST_CHANNEL_BYTES], cmd_ch[HOST_CHANNEL_BYTES], status_ch[HOST_CHANNEL_BYTES];
    int64_t n_tx_errors;
    int sign;                   /* --key: publish signed_state_t (docs/security.md) */
    signing_keypair_t key;
    int64_t last_counter;       /* the last counter sealed */
    int64_t n_seal_errors;
    int64_t n_states, n_states_no_airspeed; /* FLOCK_STATE published, of them without AIRSPEED */
    int64_t n_gcs_logged;          /* commands to the bridge seen by log_gcs_command() */
    int logged_foreign;            /* a command of another ground station was logged once */
    int64_t reboots_said;       /* autopilot reboots written to stderr */
} node_t;

static int64_t clock_now(const bridge_clock_t *c) { return c->autopilot ? c->now_us : host_wall_us(); }

/* autopilot clock: follows the autopilot's SYSTEM_TIME, never back */
static void clock_follow(bridge_clock_t *c, const bridge_t *core)
{
    const int64_t t = bridge_autopilot_time_us(core);
    if (c->autopilot && t > c->now_us) {
        c->now_us = t;
    }
}

/* autopilot clock: LCM (the follower's commands) waits until the autopilot's time has begun, so
 * that no command is stamped with a time from before it */
static int clock_started(const bridge_clock_t *c, const bridge_t *core)
{
    return !c->autopilot || bridge_autopilot_time_us(core) > 0;
}

static int gate_holds(const bench_gate_t *g)
{
    return g->on && (!g->bench_up || (g->last_state_us != INT64_MIN && g->last_state_us >= g->until_us));
}

/* a follower's message: the bench is up; an answer to a tick releases the autopilot one step */
static void gate_on_command(bench_gate_t *g, const flock_roll_command_t *c, int aircraft_id)
{
    if (!g->on) {
        return;
    }
    g->bench_up = 1;
    if (c->mode == FLOCK_ROLL_COMMAND_T_MODE_STARTING || g->last_tick) {
        return;
    }
    if (g->step_us <= 0) {
        if (!g->told_no_step) {
            fprintf(stderr, "flock-mavlink[%d]: --bench-lockstep: a command before the bench's FLOCK_BENCH_INFO "
                    "(its step): the autopilot stays held\n", aircraft_id);
            g->told_no_step = 1;
        }
        return;
    }
    if (c->utime + g->step_us > g->until_us) {
        g->until_us = c->utime + g->step_us;
    }
}

static void on_bench_info(const lcm_recv_buf_t *rbuf, const char *channel, void *user)
{
    bench_gate_t *g = (bench_gate_t *)user;
    flock_bench_info_t info;
    (void)channel;
    if (rbuf->data_size > 0x7fffffff || flock_bench_info_t_decode(rbuf->data, 0, (int)rbuf->data_size, &info) < 0) {
        return;
    }
    if (info.step_s > 0.0f && info.step_s < 3600.0f) {
        g->step_us = (int64_t)llround((double)info.step_s * 1e6);
    }
    flock_bench_info_t_decode_cleanup(&info);
}

static void on_bench_tick(const lcm_recv_buf_t *rbuf, const char *channel, void *user)
{
    bench_gate_t *g = (bench_gate_t *)user;
    flock_bench_tick_t t;
    (void)channel;
    if (rbuf->data_size <= 0x7fffffff && flock_bench_tick_t_decode(rbuf->data, 0, (int)rbuf->data_size, &t) >= 0 &&
        t.last) {
        g->last_tick = 1;
    }
}

/* the rules run: at every loop turn on the wall clock, at each TIMESYNC request on the
 * autopilot's (not while --bench-lockstep holds it) */
static int clock_tick_due(const bridge_clock_t *c, const bench_gate_t *g, const bridge_t *core)
{
    return !c->autopilot || (bridge_sync_pending(core) && !gate_holds(g));
}

/*
 * Every FLOCK_STATE_<id> this bridge publishes goes through here. With --key it goes out as
 * the signed envelope (docs/security.md): the counter is the state's utime (GPS-derived
 * UNIX time, microseconds), never below the last counter + 1, so it does not repeat across
 * restarts without any storage.
 */
static void publish_state(node_t *n, const flock_aircraft_state_t *s)
{
    uint8_t state[SIGNING_MAX_STATE], env[SIGNING_MAX_ENVELOPE];
    int len;
    size_t elen;
    int64_t counter;
    if (!n->sign) {
        flock_aircraft_state_t_publish(n->lcm, n->state_ch, s);
        return;
    }
    len = flock_aircraft_state_t_encode(state, 0, (int)sizeof state, s);
    counter = s->utime > n->last_counter ? s->utime : n->last_counter + 1;
    elen = len > 0 ? signing_seal(&n->key, s->aircraft_id, counter, s->utime, state, (size_t)len, env, sizeof env)
                   : 0;
    if (elen == 0) {
        n->n_seal_errors++;
        return;
    }
    n->last_counter = counter;
    lcm_publish(n->lcm, n->state_ch, env, (unsigned int)elen);
}

static void publish_status(node_t *n, const flock_bridge_status_t *s, int transition)
{
    flock_bridge_status_t_publish(n->lcm, n->status_ch, s);
    if (transition && s->n_transitions == 0) {
        fprintf(stderr, "flock-mavlink[%d]: %s\n", s->aircraft_id, s->text);
    } else if (transition) {
        fprintf(stderr, "flock-mavlink[%d]: %s -> %s: %s (mode %d, armed %d, follower mode %d)\n",
                s->aircraft_id, bridge_state_name(s->prev_state), bridge_state_name(s->state), s->text,
                s->ap_mode, s->ap_armed, s->follower_mode);
    }
}

/* Each command of the configured ground station to the bridge, accepted or refused with why; of
 * other senders only the first (they are counted, n_gcs_refused, and could flood the journal). */
static void log_gcs_command(node_t *n)
{
    const flock_bridge_status_t *st = &n->core.st;
    const int64_t seen = st->n_gcs_resumes + st->n_gcs_refused;
    const int foreign = st->last_resume == FLOCK_BRIDGE_STATUS_T_RESUME_NOT_GCS;
    if (seen == n->n_gcs_logged) {
        return;
    }
    n->n_gcs_logged = seen;
    if (!foreign || !n->logged_foreign) {
        fprintf(stderr, "flock-mavlink[%d]: command to the bridge from system %u: %s%s\n", st->aircraft_id,
                n->core.last_cmd_sysid, bridge_resume_name(st->last_resume),
                foreign ? " (further ones only counted)" : "");
    }
    n->logged_foreign |= foreign;
}

/* The pre-flight verdict, each time it changes: the report on stderr, one line a finding. */
static void log_preflight(node_t *n)
{
    static int last = -1;
    static int32_t last_findings = -1;
    const flock_bridge_status_t *st = &n->core.st;
    char report[2048], *line, *save = NULL;
    if (n->core.pf_phase != 3 || (st->preflight == last && st->findings == last_findings)) {
        return;
    }
    last = st->preflight;
    last_findings = st->findings;
    bridge_preflight_report(&n->core, report, sizeof report);
    for (line = strtok_r(report, "\n", &save); line; line = strtok_r(NULL, "\n", &save)) {
        if (line[0] != ' ') { /* the parameter values go to --check's report only */
            fprintf(stderr, "flock-mavlink[%d]: %s\n", st->aircraft_id, line);
        }
    }
}

static void on_cmd(const lcm_recv_buf_t *rbuf, const char *channel, void *user)
{
    node_t *n = (node_t *)user;
    (void)channel;
    if (bridge_on_command(&n->core, rbuf->data, rbuf->data_size, clock_now(&n->clock))) {
        gate_on_command(&n->gate, &n->core.cmd, n->core.cfg.aircraft_id);
    }
}

static int parse_hostport(const char *text, struct sockaddr_in *sa)
{
    char host[64];
    const char *colon = strrchr(text, ':');
    char *end = NULL;
    long port;
    if (!colon || (size_t)(colon - text) >= sizeof host) {
        return -1;
    }
    memcpy(host, text, (size_t)(colon - text));
    host[colon - text] = '\0';
    port = strtol(colon + 1, &end, 10);
    if (end == colon + 1 || *end != '\0' || port <= 0 || port > 65535) {
        return -1;
    }
    memset(sa, 0, sizeof *sa);
    sa->sin_family = AF_INET;
    sa->sin_port = htons((uint16_t)port);
    return inet_pton(AF_INET, host[0] ? host : "0.0.0.0", &sa->sin_addr) == 1 ? 0 : -1;
}

static speed_t baud_constant(int baud)
{
    switch (baud) {
    case 57600: return B57600;
    case 115200: return B115200;
    case 230400: return B230400;
    case 460800: return B460800;
    case 921600: return B921600;
    default: return B0;
    }
}

static int open_link(node_t *n, const options_t *o)
{
    if (o->serial) {
        struct termios t;
        const speed_t sp = baud_constant(o->baud);
        n->fd = open(o->serial, O_RDWR | O_NOCTTY | O_NONBLOCK);
        if (n->fd < 0 || sp == B0 || tcgetattr(n->fd, &t) != 0) {
            fprintf(stderr, "flock-mavlink: cannot open %s at %d baud: %s\n", o->serial, o->baud,
                    sp == B0 ? "unsupported baud" : strerror(errno));
            return -1;
        }
        cfmakeraw(&t);
        cfsetispeed(&t, sp);
        cfsetospeed(&t, sp);
        t.c_cflag |= CLOCAL | CREAD;
        return tcsetattr(n->fd, TCSANOW, &t);
    }
    n->is_udp = 1;
    n->fd = socket(AF_INET, SOCK_DGRAM, 0);
    if (n->fd < 0) {
        return -1;
    }
    if (o->udp_listen) {
        struct sockaddr_in sa;
        if (parse_hostport(o->udp_listen, &sa) != 0 || bind(n->fd, (struct sockaddr *)&sa, sizeof sa) != 0) {
            fprintf(stderr, "flock-mavlink: cannot listen on %s: %s\n", o->udp_listen, strerror(errno));
            return -1;
        }
        return 0;
    }
    if (parse_hostport(o->udp_connect, &n->peer) != 0) {
        fprintf(stderr, "flock-mavlink: bad --udp-connect %s\n", o->udp_connect);
        return -1;
    }
    n->have_peer = 1;
    n->fixed_peer = 1;
    return 0;
}

static void flush_link(node_t *n)
{
    size_t len = 0;
    const uint8_t *p = bridge_out(&n->core, &len);
    if (len > 0) {
        ssize_t w = -1;
        if (!n->is_udp) {
            w = write(n->fd, p, len);
        } else if (n->have_peer) {
            w = sendto(n->fd, p, len, 0, (const struct sockaddr *)&n->peer, sizeof n->peer);
        } else {
            w = (ssize_t)len; /* listening, no autopilot HEARTBEAT yet: nobody to send to */
        }
        if (w != (ssize_t)len) {
            n->n_tx_errors++;
        }
    }
    bridge_out_clear(&n->core);
}

/* UDP: replies go where the autopilot's own HEARTBEATs come from (not to a ground station or
 * router endpoint that spoke first), and follow it when it moves (a restart on a new port). */
static void follow_autopilot(node_t *n, const struct sockaddr_in *from)
{
    if (!bridge_feed_from_autopilot(&n->core) || n->fixed_peer) {
        return;
    }
    if (n->have_peer && n->peer.sin_addr.s_addr == from->sin_addr.s_addr && n->peer.sin_port == from->sin_port) {
        return;
    }
    if (n->have_peer) {
        char a[INET_ADDRSTRLEN];
        inet_ntop(AF_INET, &from->sin_addr, a, sizeof a);
        fprintf(stderr, "flock-mavlink[%d]: the autopilot moved to %s:%u: replies follow it\n", n->core.cfg.aircraft_id,
                a, (unsigned)ntohs(from->sin_port));
        bridge_note_peer_change(&n->core);
    }
    n->peer = *from;
    n->have_peer = 1;
}

static void say_reboot(node_t *n)
{
    if (n->core.n_reboots != n->reboots_said) {
        n->reboots_said = n->core.n_reboots;
        fprintf(stderr, "flock-mavlink[%d]: the autopilot rebooted (time_boot_ms %u -> %u): its message rates "
                "asked again, the pre-flight check again\n", n->core.cfg.aircraft_id,
                (unsigned)n->core.reboot_from_ms, (unsigned)n->core.reboot_to_ms);
    }
}

static void read_link(node_t *n)
{
    uint8_t buf[2048];
    ssize_t r;
    if (n->is_udp) {
        struct sockaddr_in from;
        socklen_t fl = sizeof from;
        r = recvfrom(n->fd, buf, sizeof buf, MSG_DONTWAIT, (struct sockaddr *)&from, &fl);
        if (r > 0) {
            bridge_feed(&n->core, buf, (size_t)r, clock_now(&n->clock), 1);
            clock_follow(&n->clock, &n->core);
            follow_autopilot(n, &from);
            say_reboot(n);
        }
        return;
    }
    r = read(n->fd, buf, sizeof buf);
    if (r > 0) {
        bridge_feed(&n->core, buf, (size_t)r, clock_now(&n->clock), 0);
        clock_follow(&n->clock, &n->core);
        say_reboot(n);
    }
}

static void publish_pending(node_t *n)
{
    flock_aircraft_state_t s;
    flock_bridge_status_t st;
    static int64_t last_transitions = -1;
    if (bridge_take_state(&n->core, &s) && n->lcm) {
        publish_state(n, &s);
        n->gate.last_state_us = s.utime;
        n->n_states++;
        n->n_states_no_airspeed += !(s.valid & FLOCK_AIRCRAFT_STATE_T_VALID_AIRSPEED);
    }
    if (bridge_take_status(&n->core, &st) && n->lcm) {
        publish_status(n, &st, st.n_transitions != last_transitions);
        last_transitions = st.n_transitions;
    }
    log_preflight(n);
    log_gcs_command(n);
}

static int run(node_t *n, const options_t *o)
{
    const int64_t t0 = host_mono_us();
    while (!host_stop_requested()) {
        struct pollfd p[2];
        const double elapsed_s = (double)(host_mono_us() - t0) * 1e-6;
        p[0].fd = n->fd;
        p[0].events = POLLIN;
        p[1].fd = n->lcm && clock_started(&n->clock, &n->core) ? lcm_get_fileno(n->lcm) : -1; /* -1: not polled */
        p[1].events = POLLIN;
        p[1].revents = 0;
        if (poll(p, 2, 20) < 0 && errno != EINTR) {
            return HOST_EXIT_IO;
        }
        if (p[0].revents & POLLIN) {
            read_link(n);
        }
        if (n->lcm && (p[1].revents & POLLIN)) {
            lcm_handle(n->lcm);
        }
        if (clock_tick_due(&n->clock, &n->gate, &n->core)) {
            bridge_tick(&n->core, clock_now(&n->clock));
        }
        flush_link(n);
        publish_pending(n);
        if ((o->check && n->core.pf_phase == 3) || (o->check && elapsed_s > o->check_timeout_s) ||
            (o->max_runtime_s > 0 && elapsed_s > o->max_runtime_s)) {
            break;
        }
    }
    return HOST_EXIT_OK;
}

/* --check: the report on stdout; the exit status says the verdict. */
static int check_report(node_t *n)
{
    char report[2048];
    if (n->core.pf_phase != 3) {
        printf("pre-flight check: no answer from autopilot %d/%d (no HEARTBEAT, AUTOPILOT_VERSION or "
               "parameters in time)\n", n->core.cfg.ap_sysid, n->core.cfg.ap_compid);
        return HOST_EXIT_IO;
    }
    bridge_preflight_report(&n->core, report, sizeof report);
    fputs(report, stdout);
    return n->core.st.preflight == FLOCK_BRIDGE_STATUS_T_PREFLIGHT_REFUSED ? HOST_EXIT_FAILURE : HOST_EXIT_OK;
}

static void usage(FILE *f)
{
    fprintf(f,
            "usage: flock-mavlink --id N --origin LAT,LON,ALT (--serial DEV [--baud B] |\n"
            "         --udp-listen HOST:PORT | --udp-connect HOST:PORT) [options]\n"
            "  --sysid S --compid C        our MAVLink ids (default 1, 191)\n"
            "  --ap-sysid S --ap-compid C  the autopilot's (default 1, 1)\n"
            "  --lcm-url URL               LCM provider (default: LCM's)\n"
            "  --key FILE                  sign every FLOCK_STATE_<id> with this aircraft's secret key\n"
            "                              (flock-keygen; see docs/mavlink.md, \"Signed state\")\n"
            "  --engage                    may ask the autopilot for GUIDED, once (see docs/mavlink.md)\n"
            "  --engage-from MODES         modes the pilot allows engaging from (default LOITER)\n"
            "  --cmd-timeout-s S           follower silence before roll is released (default 5)\n"
            "  --roll-limit-deg D          clamp on the roll sent (default 50)\n"
            "  --table FILE                the policy table: its largest roll command is checked\n"
            "                              against the autopilot's roll and stall-prevention limits\n"
            "  --max-roll-cmd-deg D        that command without a table (default 30)\n"
            "  --accept-risk LIST          command despite these pre-flight findings: version, fence,\n"
            "                              stall, stick-mixing, throttle-nudge, guided-timeout,\n"
            "                              roll-limit, gcsblock, avoid-recovery, sysid\n"
            "  --gcs-sysid S               the ground station whose resume command (MAV_CMD_DO_PAUSE_CONTINUE\n"
            "                              to our ids) ends a fence or avoidance hold (default: none)\n"
            "  --check                     read the autopilot, print the pre-flight report, exit\n"
            "                              (0 passed, 1 unsafe values, 4 no answer)\n"
            "  --check-timeout-s S         --check: wait this long for the autopilot (default 15)\n"
            "  --clock wall|autopilot      the bridge's time: the system's (default; aircraft) or the\n"
            "                              autopilot's SYSTEM_TIME, one step per TIMESYNC (simulation)\n"
            "  --bench-lockstep            with --clock autopilot: the autopilot's steps also wait for\n"
            "                              flock-bench's lock-step ticks (this aircraft --external)\n"
            "  --lock-memory               lock all memory, now and later, faulted in whole (mlockall):\n"
            "                              no page fault in flight; needs LimitMEMLOCK= (flock@.service)\n"
            "  --max-runtime-s S  --verbose  --help\n");
}

static int parse_engage_from(const char *text, uint32_t *mask)
{
    char buf[128];
    char *tok, *save = NULL;
    *mask = 0;
    if (strlen(text) >= sizeof buf) {
        return -1;
    }
    strcpy(buf, text);
    for (tok = strtok_r(buf, ",", &save); tok; tok = strtok_r(NULL, ",", &save)) {
        const int m = bridge_parse_mode(tok);
        if (m < 0 || m == BRIDGE_PLANE_GUIDED) {
            return -1;
        }
        *mask |= 1u << m;
    }
    return *mask ? 0 : -1;
}

/* Checked numbers (host/parse.h): the whole text a number in [lo, hi], else one line naming the
 * option and -1 (never a silent 0, as atof gave). */
static int num_opt(const char *opt, const char *text, double lo, double hi, double *v)
{
    const host_parse_status_t st = host_parse_double(text, lo, hi, v);
    if (st != HOST_PARSE_OK) {
        host_option_error("flock-mavlink", opt, text, st, lo, hi);
        return -1;
    }
    return 0;
}

static int int_opt(const char *opt, const char *text, long lo, long hi, long *v)
{
    int64_t x = 0;
    const host_parse_status_t st = host_parse_int64(text, lo, hi, &x);
    if (st != HOST_PARSE_OK) {
        host_option_error("flock-mavlink", opt, text, st, (double)lo, (double)hi);
        return -1;
    }
    *v = (long)x;
    return 0;
}

static int parse_options(int argc, char **argv, options_t *o)
{
    static const struct option lo[] = {
        {"id", 1, 0, 'i'}, {"origin", 1, 0, 'o'}, {"serial", 1, 0, 's'}, {"baud", 1, 0, 'b'},
        {"udp-listen", 1, 0, 'l'}, {"udp-connect", 1, 0, 'c'}, {"sysid", 1, 0, 'S'}, {"compid", 1, 0, 'C'},
        {"ap-sysid", 1, 0, 'A'}, {"ap-compid", 1, 0, 'P'}, {"lcm-url", 1, 0, 'u'}, {"engage", 0, 0, 'e'},
        {"engage-from", 1, 0, 'f'}, {"cmd-timeout-s", 1, 0, 't'}, {"roll-limit-deg", 1, 0, 'r'},
        {"max-runtime-s", 1, 0, 'm'}, {"key", 1, 0, 'k'}, {"verbose", 0, 0, 'v'}, {"help", 0, 0, 'h'},
        {"max-roll-cmd-deg", 1, 0, 'M'}, {"accept-risk", 1, 0, 'a'}, {"check", 0, 0, 'K'},
        {"check-timeout-s", 1, 0, 'T'}, {"table", 1, 0, 'L'}, {"clock", 1, 0, 'W'},
        {"gcs-sysid", 1, 0, 'G'}, {"bench-lockstep", 0, 0, 'B'}, {"lock-memory", 0, 0, 'X'}, {0, 0, 0, 0}};
    int c, have_origin = 0, links, li = -1;
    long v;
    double d;
    memset(o, 0, sizeof *o);
    bridge_config_default(&o->cfg);
    o->baud = 57600;
    o->check_timeout_s = 15.0;
    while ((c = getopt_long(argc, argv, "", lo, &li)) != -1) {
        int bad = 0; /* -1: refused with its own line; 1: the generic line below */
        char opt[40];
        snprintf(opt, sizeof opt, "--%s", li >= 0 ? lo[li].name : "?");
        switch (c) {
        case 'i': bad = int_opt(opt, optarg, 0, 1000000, &v); o->cfg.aircraft_id = (int)v; break;
        case 'o': bad = geo_origin_parse(&o->cfg.origin, optarg) != 0; have_origin = !bad; break;
        case 's': o->serial = optarg; break;
        case 'b': bad = int_opt(opt, optarg, 1, 4000000, &v); o->baud = (int)v; break;
        case 'l': o->udp_listen = optarg; break;
        case 'c': o->udp_connect = optarg; break;
        case 'S': bad = int_opt(opt, optarg, 1, 255, &v); o->cfg.sysid = (uint8_t)v; break;
        case 'C': bad = int_opt(opt, optarg, 1, 255, &v); o->cfg.compid = (uint8_t)v; break;
        case 'A': bad = int_opt(opt, optarg, 1, 255, &v); o->cfg.ap_sysid = (uint8_t)v; break;
        case 'P': bad = int_opt(opt, optarg, 1, 255, &v); o->cfg.ap_compid = (uint8_t)v; break;
        case 'G': bad = int_opt(opt, optarg, 1, 255, &v); o->cfg.gcs_sysid = (uint8_t)v; break;
        case 'u': o->url = optarg; break;
        case 'e': o->cfg.engage = 1; break;
        case 'f': bad = parse_engage_from(optarg, &o->cfg.engage_from) != 0; break;
        case 't': bad = num_opt(opt, optarg, 0.1, 3600.0, &d); o->cfg.cmd_timeout_us = (int64_t)(d * 1e6); break;
        case 'r': bad = num_opt(opt, optarg, 1.0, 89.0, &d); o->cfg.roll_limit_rad = (float)host_deg_to_rad(d); break;
        case 'M':
            bad = num_opt(opt, optarg, 1.0, 89.0, &d);
            o->cfg.max_roll_cmd_rad = (float)host_deg_to_rad(d);
            o->have_max_roll = 1;
            break;
        case 'L': o->table_path = optarg; break;
        case 'm': bad = num_opt(opt, optarg, 0.0, 1e7, &o->max_runtime_s); break;
        case 'T': bad = num_opt(opt, optarg, 0.1, 3600.0, &o->check_timeout_s); break;
        case 'a': bad = bridge_parse_risks(optarg, &o->cfg.accept_risk) != 0; break;
        case 'K': o->check = 1; break;
        case 'k': o->key_path = optarg; break;
        case 'W':
            o->clock_autopilot = strcmp(optarg, "autopilot") == 0;
            bad = !o->clock_autopilot && strcmp(optarg, "wall") != 0;
            break;
        case 'B': o->bench_lockstep = 1; break;
        case 'X': o->lock_memory = 1; break;
        case 'v': o->verbose = 1; break;
        case 'h': usage(stdout); exit(HOST_EXIT_OK);
        default: return -1; /* getopt said why */
        }
        if (bad > 0) {
            fprintf(stderr, "flock-mavlink: %s: bad value '%s'\n", opt, optarg);
        }
        if (bad) {
            return -1;
        }
    }
    links = (o->serial != NULL) + (o->udp_listen != NULL) + (o->udp_connect != NULL);
    if (o->bench_lockstep && (!o->clock_autopilot || o->check)) {
        fprintf(stderr, "flock-mavlink: --bench-lockstep needs --clock autopilot (a simulated autopilot) and no --check\n");
        return -1;
    }
    if (o->table_path && o->have_max_roll) {
        fprintf(stderr, "flock-mavlink: --table and --max-roll-cmd-deg: give one (the table's command set says it)\n");
        return -1;
    }
    if ((!have_origin && !o->check) || links != 1 || optind != argc) {
        fprintf(stderr, "flock-mavlink: need --origin (except with --check) and exactly one of --serial, --udp-listen, "
                "--udp-connect\n");
        usage(stderr);
        return -1;
    }
    return 0;
}

/* --table: the pre-flight check's bar is the largest roll of the table's command set (axis 4). */
static int max_roll_from_table(options_t *o)
{
    host_table_file_t tf;
    char err[512];
    const flock_axis_t *c;
    double lo, hi;
    if (host_table_load(&tf, o->table_path, err, sizeof err) != HOST_EXIT_OK) {
        fprintf(stderr, "flock-mavlink: --table: %s\n", err);
        return HOST_EXIT_BAD_INPUT;
    }
    c = &tf.table.grid.axis[3];
    lo = fabs((double)c->first);
    hi = fabs((double)c->first + (double)c->step * (double)(c->count - 1u));
    o->cfg.max_roll_cmd_rad = (float)(lo > hi ? lo : hi);
    host_table_free(&tf);
    return HOST_EXIT_OK;
}

static void print_exit_summary(const node_t *n)
{
    const flock_bridge_status_t *st = &n->core.st;
    fprintf(stderr, "flock-mavlink[%d]: exit: %lld attitude targets sent, %lld messages in, %lld rejected "
            "(garbage %lld, crc %lld, truncated %lld, sysid %lld, nonfinite %lld, range %lld, command %lld); "
            "heartbeats of ground stations %lld, of other systems %lld; autopilot moved %lld times; "
            "ground-station resumes %lld, refused %lld; %lld states published, %lld without airspeed; "
            "autopilot reboots %lld\n",
            st->aircraft_id, (long long)st->n_attitude_sent, (long long)st->n_rx_ok, (long long)st->n_rx_bad,
            (long long)st->bad[0], (long long)st->bad[1], (long long)st->bad[2], (long long)st->bad[3],
            (long long)st->bad[4], (long long)st->bad[5], (long long)st->bad[6], (long long)st->n_gcs_heartbeats,
            (long long)st->n_other_heartbeats, (long long)st->n_peer_changes, (long long)st->n_gcs_resumes,
            (long long)st->n_gcs_refused, (long long)n->n_states,
            (long long)n->n_states_no_airspeed, (long long)n->core.n_reboots);
}

/* LCM and the channels of this aircraft; --check uses no LCM. */
static int open_lcm(node_t *n, const options_t *o)
{
    host_channel(n->state_ch, sizeof n->state_ch, HOST_CH_STATE, o->cfg.aircraft_id);
    host_channel(n->cmd_ch, sizeof n->cmd_ch, HOST_CH_CMD, o->cfg.aircraft_id);
    host_channel(n->status_ch, sizeof n->status_ch, HOST_CH_BRIDGE, o->cfg.aircraft_id);
    if (o->check) {
        return 0;
    }
    n->lcm = lcm_create(o->url);
    if (!n->lcm) {
        fprintf(stderr, "flock-mavlink: cannot open LCM %s\n", o->url ? o->url : "(default)");
        return -1;
    }
    lcm_subscribe(n->lcm, n->cmd_ch, on_cmd, n);
    if (n->gate.on) {
        lcm_subscribe(n->lcm, HOST_CH_BENCH_INFO, on_bench_info, &n->gate);
        lcm_subscribe(n->lcm, HOST_CH_TICK, on_bench_tick, &n->gate);
    }
    return 0;
}

int main(int argc, char **argv)
{
    static node_t n;
    options_t o;
    int rc;
    if (parse_options(argc, argv, &o) != 0) {
        return HOST_EXIT_USAGE;
    }
    if (o.lock_memory) { /* first, so that LCM's buffers and its thread's stack are faulted in as made */
        char why[200];
        if (host_lock_memory(why, sizeof why) != 0) {
            fprintf(stderr, "flock-mavlink: %s\n", why);
            return HOST_EXIT_IO;
        }
    }
    memset(&n, 0, sizeof n);
    n.fd = -1;
    if (o.table_path && (rc = max_roll_from_table(&o)) != HOST_EXIT_OK) {
        return rc;
    }
    n.clock.autopilot = o.clock_autopilot;
    n.clock.now_us = host_wall_us(); /* until the autopilot's first SYSTEM_TIME */
    n.gate.on = o.bench_lockstep;
    n.gate.until_us = INT64_MIN;
    n.gate.last_state_us = INT64_MIN;
    if (bridge_init(&n.core, &o.cfg, clock_now(&n.clock)) != 0) {
        fprintf(stderr, "flock-mavlink: invalid configuration\n");
        return HOST_EXIT_USAGE;
    }
    if (o.key_path) {
        char err[600] = "";
        if (signing_init() != 0 || signing_read_secret(o.key_path, &n.key, err, sizeof err) != 0) {
            fprintf(stderr, "flock-mavlink: --key: %s\n", err[0] ? err : "libsodium cannot be initialised");
            return HOST_EXIT_BAD_INPUT;
        }
        n.sign = 1;
    }
    if (open_lcm(&n, &o) != 0) {
        return HOST_EXIT_IO;
    }
    if (open_link(&n, &o) != 0) {
        if (n.lcm) {
            lcm_destroy(n.lcm);
        }
        return HOST_EXIT_IO;
    }
    host_stop_on_signals();
    fprintf(stderr, "flock-mavlink[%d]: up, autopilot %d/%d, origin %.7f,%.7f,%.1f%s%s%s\n", o.cfg.aircraft_id,
            o.cfg.ap_sysid, o.cfg.ap_compid, o.cfg.origin.lat_deg, o.cfg.origin.lon_deg, o.cfg.origin.alt_m,
            o.cfg.engage ? ", --engage" : "", o.check ? ", --check" : "",
            o.bench_lockstep ? ", autopilot's clock held at the bench's ticks"
                             : o.clock_autopilot ? ", autopilot's clock" : "");
    rc = run(&n, &o);
    if (o.check && rc == HOST_EXIT_OK) {
        rc = check_report(&n);
    } else {
        print_exit_summary(&n);
    }
    close(n.fd);
    if (n.lcm) {
        lcm_destroy(n.lcm);
    }
    return rc;
}
