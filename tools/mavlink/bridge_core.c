/*
 * bridge_core.c - the MAVLink bridge's rules, conversions and input checks, free of I/O.
 * The rules, one by one, are in docs/mavlink.md ("Safety rules"); ArduPlane's side of them
 * ("What ArduPlane does") is cited there from ArduPilot's source.
 */
#define _POSIX_C_SOURCE 200809L
#include "bridge_core.h"
#include "flock/host/angle.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define FRESH_US 1000000      /* telemetry older than this is not valid in FLOCK_STATE */
#define REBOOT_BACK_MS 1000u  /* time_boot_ms back by more than this: the autopilot rebooted */
#define RATE_REQ_US 5000000   /* re-request message rates this often while one is missing */
#define QUIET_RATE_REQ_US 1000000 /* ... and this often while the telemetry is quiet */
#define ENGAGE_WAIT_US 3000000 /* GUIDED must appear this soon after the request */
#define PF_RETRY_US 1000000   /* pre-flight: re-ask for what did not come this often */
#define PF_TRIES 3            /* ... this many times */
#define NAV_WINDOW_US 1000000 /* nav_roll may match any roll sent this recently */
#define NAV_GRACE_US 1500000  /* no match for this long while forcing roll: MISMATCH */
#define FW_MASK 0xffff0000u   /* flight_sw_version: major and minor */
#define REFUSAL_TEXT_US 1000000 /* the same refusal of a ground-station command said this often */

typedef flock_bridge_status_t st_t;

void bridge_config_default(bridge_config_t *cfg)
{
    memset(cfg, 0, sizeof *cfg);
    cfg->aircraft_id = 1;
    cfg->sysid = 1;
    cfg->compid = MAV_COMP_ID_ONBOARD_COMPUTER;
    cfg->ap_sysid = 1;
    cfg->ap_compid = MAV_COMP_ID_AUTOPILOT1;
    geo_origin_init(&cfg->origin, 0.0, 0.0, 0.0);
    cfg->engage = 0;
    cfg->engage_from = 1u << BRIDGE_PLANE_LOITER;
    cfg->cmd_timeout_us = 5000000;
    cfg->link_timeout_us = 3000000;
    cfg->attitude_period_us = 250000;
    cfg->roll_limit_rad = (float)host_deg_to_rad(50.0);
    cfg->max_roll_cmd_rad = (float)host_deg_to_rad(30.0);
    cfg->accept_risk = 0;
}

const char *bridge_state_name(int state)
{
    static const char *const names[] = {"NO_LINK", "STANDBY", "RELEASED", "COMMANDING",
                                        "ENGAGING", "CHECKING", "HELD", "MISMATCH"};
    return state >= 0 && state <= 7 ? names[state] : "?";
}

const char *bridge_reason_name(int reason)
{
    static const char *const names[] = {"none", "no heartbeat", "not armed", "not GUIDED",
                                        "pilot changed mode", "no command", "commands stopped",
                                        "leader stale", "no own state", "follower ok",
                                        "engage", "engage failed", "pre-flight check running",
                                        "pre-flight check failed", "fence breach", "avoidance",
                                        "hold cleared, select GUIDED to resume", "no fence status yet",
                                        "nav_roll differs", "no nav_roll", "breach over, awaiting pilot",
                                        "telemetry quiet"};
    return reason >= 0 && reason <= 21 ? names[reason] : "?";
}

const char *bridge_resume_name(int code)
{
    static const char *const names[] = {"accepted", "not the ground station", "unsupported", "nothing held",
                                        "breach not over", "not GUIDED", "not armed", "no link"};
    return code >= 0 && code <= 7 ? names[code] : "?";
}

int bridge_parse_mode(const char *name)
{
    static const struct { const char *n; int m; } modes[] = {
        {"MANUAL", 0}, {"CIRCLE", 1}, {"STABILIZE", 2}, {"TRAINING", 3}, {"ACRO", 4}, {"FBWA", 5},
        {"FBWB", 6}, {"CRUISE", 7}, {"AUTOTUNE", 8}, {"AUTO", 10}, {"RTL", 11}, {"LOITER", 12},
        {"TAKEOFF", 13}, {"GUIDED", 15}};
    size_t i;
    char *end = NULL;
    long v;
    for (i = 0; i < sizeof modes / sizeof modes[0]; i++) {
        if (strcmp(name, modes[i].n) == 0) {
            return modes[i].m;
        }
    }
    v = strtol(name, &end, 10);
    return (end != name && *end == '\0' && v >= 0 && v < 32) ? (int)v : -1;
}

float bridge_heading_from_yaw(float yaw_rad, double gamma_rad)
{
    /* MAVLink yaw: clockwise from true north. flock: counter-clockwise from the frame's east;
     * true north at the aircraft is gamma counter-clockwise of the frame's north. */
    return (float)host_wrap_pi(HOST_PI / 2.0 - (double)yaw_rad + gamma_rad);
}

int bridge_init(bridge_t *b, const bridge_config_t *cfg, int64_t now_us)
{
    memset(b, 0, sizeof *b);
    b->cfg = *cfg;
    if (cfg->attitude_period_us <= 0 || cfg->attitude_period_us > 500000 || cfg->cmd_timeout_us <= 0 ||
        cfg->link_timeout_us <= 0 || !(cfg->roll_limit_rad > 0.0f && cfg->roll_limit_rad < 1.6f) ||
        !(cfg->max_roll_cmd_rad > 0.0f && cfg->max_roll_cmd_rad < 1.6f)) {
        return -1;
    }
    b->tm.hb_us = b->tm.att_us = b->tm.pos_us = b->tm.hud_us = b->tm.nav_us = -1;
    b->tm.hud_seen_us = b->tm.sys_us = b->tm.stamp_us = -1;
    b->tm.mode = -1;
    b->tm.armed = -1;
    b->tm.autopilot = -1;
    b->st.fence_breach = -1;
    b->st.accepted = cfg->accept_risk;
    b->st.nav_roll_tol_rad = (float)host_deg_to_rad(BRIDGE_NAV_ROLL_TOL_DEG);
    b->cmd.mode = -1;
    b->st.aircraft_id = cfg->aircraft_id;
    b->st.state = FLOCK_BRIDGE_STATUS_T_STATE_NO_LINK;
    b->st.prev_state = b->st.state;
    b->st.reason = FLOCK_BRIDGE_STATUS_T_REASON_NO_HEARTBEAT;
    b->st.ap_mode = -1;
    b->st.ap_armed = -1;
    b->st.follower_mode = -1;
    b->st.last_resume = -1;
    b->last_refusal_code = -1;
    b->st.text = b->text;
    snprintf(b->text, sizeof b->text, "flock: NO_LINK (start)");
    b->status_pending = 1;
    b->last_hb_tx_us = b->last_att_tx_us = b->last_nv_tx_us = b->last_rate_req_us = INT64_MIN / 2;
    b->last_status_us = now_us;
    return 0;
}

/* ---- output ------------------------------------------------------------------------------ */

static void emit(bridge_t *b, const mavlink_message_t *msg)
{
    uint8_t buf[MAVLINK_MAX_PACKET_LEN];
    const uint16_t n = mavlink_msg_to_send_buffer(buf, msg);
    if (b->out_len + n <= sizeof b->out) {
        memcpy(b->out + b->out_len, buf, n);
        b->out_len += n;
    }
}

static void send_statustext(bridge_t *b, uint8_t severity, const char *text)
{
    mavlink_message_t m;
    mavlink_statustext_t s;
    memset(&s, 0, sizeof s);
    s.severity = severity;
    memcpy(s.text, text, strnlen(text, sizeof s.text)); /* 50 chars, no NUL when full */
    mavlink_msg_statustext_encode_status(b->cfg.sysid, b->cfg.compid, &b->tx_status, &m, &s);
    emit(b, &m);
}

static void send_command_long(bridge_t *b, uint16_t command, float p1, float p2, float p3)
{
    mavlink_message_t m;
    mavlink_command_long_t c;
    memset(&c, 0, sizeof c);
    c.target_system = b->cfg.ap_sysid;
    c.target_component = b->cfg.ap_compid;
    c.command = command;
    c.param1 = p1;
    c.param2 = p2;
    c.param3 = p3;
    mavlink_msg_command_long_encode_status(b->cfg.sysid, b->cfg.compid, &b->tx_status, &m, &c);
    emit(b, &m);
}

static void send_attitude(bridge_t *b, float roll_rad, int64_t now_us)
{
    mavlink_message_t m;
    mavlink_set_attitude_target_t a;
    memset(&a, 0, sizeof a);
    a.time_boot_ms = (uint32_t)(now_us / 1000);
    a.target_system = b->cfg.ap_sysid;
    a.target_component = b->cfg.ap_compid;
    a.type_mask = BRIDGE_ROLL_ONLY_MASK;
    /* roll only: q = (cos(phi/2), sin(phi/2), 0, 0); ArduPlane takes the Euler roll of q */
    a.q[0] = (float)cos(0.5 * (double)roll_rad);
    a.q[1] = (float)sin(0.5 * (double)roll_rad);
    a.q[2] = 0.0f;
    a.q[3] = 0.0f;
    mavlink_msg_set_attitude_target_encode_status(b->cfg.sysid, b->cfg.compid, &b->tx_status, &m, &a);
    emit(b, &m);
    b->st.roll_cmd_rad = roll_rad;
    b->st.n_attitude_sent++;
    b->last_att_tx_us = now_us;
    b->sent_roll[b->sent_n % 8u] = roll_rad;
    b->sent_us[b->sent_n % 8u] = now_us;
    b->sent_n++;
}

static void send_named_float(bridge_t *b, const char *name, float value, int64_t now_us)
{
    mavlink_message_t m;
    mavlink_named_value_float_t v;
    memset(&v, 0, sizeof v);
    v.time_boot_ms = (uint32_t)(now_us / 1000);
    memcpy(v.name, name, strnlen(name, sizeof v.name));
    v.value = value;
    mavlink_msg_named_value_float_encode_status(b->cfg.sysid, b->cfg.compid, &b->tx_status, &m, &v);
    emit(b, &m);
}

/* MAVLink's time synchronisation: tc1 our time (ns), ts1 the request's, mirrored. A simulated
 * autopilot stepping in lock-step (docs/mavlink.md, "Time") waits for this answer. */
static void answer_timesync(bridge_t *b, int64_t now_us)
{
    mavlink_message_t m;
    mavlink_timesync_t t;
    t.tc1 = now_us > 0 ? now_us * 1000 : 1;
    t.ts1 = b->sync_ts1;
    mavlink_msg_timesync_encode_status(b->cfg.sysid, b->cfg.compid, &b->tx_status, &m, &t);
    emit(b, &m);
    b->sync_pending = 0;
}

/* ---- input ------------------------------------------------------------------------------- */

static void count_bad(bridge_t *b, int reason)
{
    b->st.bad[reason]++;
    b->st.n_rx_bad++;
}

static int finite_f(float v) { return isfinite(v) != 0; }

/* autopilot time (ms since boot) -> UNIX microseconds: the smallest offset seen, allowed to
 * rise by 100 ppm (clock drift); reset on a reboot (time going back) or a jump over 0.5 s. */
static int64_t map_time(bridge_t *b, uint32_t boot_ms, int64_t now_us)
{
    const int64_t measured = now_us - (int64_t)boot_ms * 1000;
    if (!b->have_offset || boot_ms < b->last_boot_ms || measured > b->time_offset_us + 500000) {
        b->time_offset_us = measured;
        b->have_offset = 1;
    } else {
        const int64_t rise = (now_us - b->time_offset_at_us) / 10000;
        b->time_offset_us += rise;
        if (measured < b->time_offset_us) {
            b->time_offset_us = measured;
        }
    }
    b->time_offset_at_us = now_us;
    b->last_boot_ms = boot_ms;
    return (int64_t)boot_ms * 1000 + b->time_offset_us;
}

static void preflight_restart(bridge_t *b);

/* time_boot_ms of any message: going back by more than REBOOT_BACK_MS (more than the jitter
 * between two streams' stamps) is a reboot (docs/mavlink.md, "Autopilot reboot"): it forgot the
 * message rates asked for and its parameters may have changed, so ask for the rates again at
 * once and check again before forcing roll. */
static void note_boot_ms(bridge_t *b, uint32_t boot_ms, int64_t now_us)
{
    b->tm.stamp_us = now_us; /* the telemetry speaks again, and what it says is judged below first */
    if (b->have_boot && boot_ms + REBOOT_BACK_MS < b->max_boot_ms) {
        b->n_reboots++;
        b->reboot_from_ms = b->max_boot_ms;
        b->reboot_to_ms = boot_ms;
        b->max_boot_ms = boot_ms;
        b->last_rate_req_us = INT64_MIN / 2;
        /* what came before is the old boot's: nothing counts as fresh until it comes again */
        b->tm.att_us = b->tm.pos_us = b->tm.hud_us = b->tm.nav_us = b->tm.hud_seen_us = b->tm.sys_us = -1;
        send_statustext(b, MAV_SEVERITY_WARNING, "flock: autopilot rebooted, checking it again");
        if (b->pf_phase != 0) {
            preflight_restart(b);
        }
        return;
    }
    if (!b->have_boot || boot_ms > b->max_boot_ms) {
        b->max_boot_ms = boot_ms;
    }
    b->have_boot = 1;
}

static int fresh(int64_t t_us, int64_t now_us) { return t_us >= 0 && now_us - t_us <= FRESH_US; }

int bridge_telemetry_quiet(const bridge_t *b, int64_t now_us)
{
    return b->tm.stamp_us < 0 || now_us - b->tm.stamp_us > BRIDGE_TELEMETRY_GAP_US;
}

static void make_state(bridge_t *b, const mavlink_global_position_int_t *p, int64_t now_us)
{
    const double lat = p->lat * 1e-7, lon = p->lon * 1e-7, h = p->alt * 1e-3;
    double e, n, u;
    flock_aircraft_state_t *s = &b->state;
    geo_to_enu(&b->cfg.origin, lat, lon, h, &e, &n, &u);
    memset(s, 0, sizeof *s);
    s->utime = map_time(b, p->time_boot_ms, now_us);
    s->aircraft_id = b->cfg.aircraft_id;
    s->seq = ++b->state_seq;
    s->x_m = e;
    s->y_m = n;
    s->altitude_m = (float)(h - b->cfg.origin.alt_m); /* above the origin's height, not ENU up */
    s->valid = FLOCK_AIRCRAFT_STATE_T_VALID_POSITION;
    if (fresh(b->tm.att_us, now_us)) {
        s->heading_rad = bridge_heading_from_yaw(b->tm.heading_rad, geo_north_rotation(&b->cfg.origin, lat, lon));
        s->roll_rad = b->tm.roll_rad;
        s->valid |= FLOCK_AIRCRAFT_STATE_T_VALID_HEADING | FLOCK_AIRCRAFT_STATE_T_VALID_ROLL;
    }
    if (fresh(b->tm.hud_us, now_us) && !b->tm.airspeed_unhealthy) {
        s->airspeed_mps = b->tm.airspeed_mps;
        s->valid |= FLOCK_AIRCRAFT_STATE_T_VALID_AIRSPEED;
    }
    if (fresh(b->tm.nav_us, now_us)) {
        s->roll_cmd_rad = b->tm.nav_roll_rad;
        s->valid |= FLOCK_AIRCRAFT_STATE_T_VALID_ROLL_CMD;
    }
    b->tm.x_m = e;
    b->tm.y_m = n;
    b->tm.altitude_m = s->altitude_m;
    b->tm.pos_us = now_us;
    /* from start-up until attitude and airspeed have arrived once, no state: the follower needs
     * them; afterwards every position is published with its honest valid bits */
    b->state_pending = b->tm.att_us >= 0 && b->tm.hud_seen_us >= 0;
}

/* ---- pre-flight check (docs/mavlink.md, "Pre-flight check") ------------------------------ */

/* The parameters read, by firmware release: from (inclusive) and until (exclusive) are
 * BRIDGE_FW versions, 0 = no bound; required: its absence is a finding of its check. */
enum { P_FENCE_ACTION, P_STALL_PREVENTION, P_STICK_MIXING, P_THROTTLE_NUDGE, P_GUIDED_TIMEOUT,
       P_ROLL_LIMIT_DEG, P_LIM_ROLL_CD, P_AIRSPEED_MIN, P_ARSPD_FBW_MIN, P_AIRSPEED_CRUISE, P_TRIM_ARSPD_CM,
       P_FLTMODE_GCSBLOCK, P_AVD_ENABLE, P_AVD_F_RCVRY, P_SYSID_THISMAV, P_MAV_SYSID, P_AIRSPEED_STALL };
static const struct param_def {
    const char *name;
    uint32_t from, until;
    int required, check;
} params[BRIDGE_N_PARAMS] = {
    {"FENCE_ACTION", 0, 0, 1, FLOCK_BRIDGE_STATUS_T_CHECK_FENCE},
    {"STALL_PREVENTION", 0, 0, 1, FLOCK_BRIDGE_STATUS_T_CHECK_STALL},
    {"STICK_MIXING", 0, 0, 1, FLOCK_BRIDGE_STATUS_T_CHECK_STICK_MIXING},
    {"THROTTLE_NUDGE", 0, 0, 1, FLOCK_BRIDGE_STATUS_T_CHECK_THROTTLE_NUDGE},
    {"GUIDED_TIMEOUT", BRIDGE_FW(4, 7), 0, 1, FLOCK_BRIDGE_STATUS_T_CHECK_GUIDED_TIMEOUT},
    {"ROLL_LIMIT_DEG", BRIDGE_FW(4, 5), 0, 1, FLOCK_BRIDGE_STATUS_T_CHECK_ROLL_LIMIT},
    {"LIM_ROLL_CD", 0, BRIDGE_FW(4, 5), 1, FLOCK_BRIDGE_STATUS_T_CHECK_ROLL_LIMIT},
    {"AIRSPEED_MIN", BRIDGE_FW(4, 5), 0, 1, FLOCK_BRIDGE_STATUS_T_CHECK_STALL},
    {"ARSPD_FBW_MIN", 0, BRIDGE_FW(4, 5), 1, FLOCK_BRIDGE_STATUS_T_CHECK_STALL},
    {"AIRSPEED_CRUISE", BRIDGE_FW(4, 5), 0, 1, FLOCK_BRIDGE_STATUS_T_CHECK_STALL},
    {"TRIM_ARSPD_CM", 0, BRIDGE_FW(4, 5), 1, FLOCK_BRIDGE_STATUS_T_CHECK_STALL},
    {"FLTMODE_GCSBLOCK", 0, 0, 0, FLOCK_BRIDGE_STATUS_T_CHECK_GCSBLOCK},
    {"AVD_ENABLE", 0, 0, 0, FLOCK_BRIDGE_STATUS_T_CHECK_AVOID_RECOVERY},
    {"AVD_F_RCVRY", 0, 0, 0, FLOCK_BRIDGE_STATUS_T_CHECK_AVOID_RECOVERY},
    {"SYSID_THISMAV", 0, BRIDGE_FW(4, 7), 1, FLOCK_BRIDGE_STATUS_T_CHECK_SYSID},
    {"MAV_SYSID", BRIDGE_FW(4, 7), 0, 1, FLOCK_BRIDGE_STATUS_T_CHECK_SYSID},
    {"AIRSPEED_STALL", BRIDGE_FW(4, 7), 0, 0, FLOCK_BRIDGE_STATUS_T_CHECK_STALL},
};

static const char *const risk_names[BRIDGE_N_CHECKS] = {
    "version", "fence", "stall", "stick-mixing", "throttle-nudge", "guided-timeout", "roll-limit",
    "gcsblock", "avoid-recovery", "sysid"};

const char *bridge_risk_name(int i) { return i >= 0 && i < BRIDGE_N_CHECKS ? risk_names[i] : "?"; }

int bridge_parse_risks(const char *list, int32_t *mask)
{
    const char *p = list;
    *mask = 0;
    while (*p) {
        const char *e = strchr(p, ',');
        const size_t n = e ? (size_t)(e - p) : strlen(p);
        int i, found = 0;
        for (i = 0; i < BRIDGE_N_CHECKS; i++) {
            if (strlen(risk_names[i]) == n && strncmp(p, risk_names[i], n) == 0) {
                *mask |= (int32_t)(1 << i);
                found = 1;
            }
        }
        if (!found) {
            return -1;
        }
        p += n + (e != NULL);
    }
    return 0;
}

/* Does the firmware (0: unknown, then every name is asked) have parameter i? */
static int param_applies(const bridge_t *b, int i)
{
    const uint32_t v = (uint32_t)b->st.fw_version & FW_MASK;
    if (v == 0) {
        return 1;
    }
    return (params[i].from == 0 || v >= params[i].from) && (params[i].until == 0 || v < params[i].until);
}

/* The value of whichever of two names (new, old) the firmware has; 0 if neither came. */
static int param_either(const bridge_t *b, int i_new, int i_old, float *v, int *old)
{
    if (b->param_have[i_new]) {
        *v = b->param_val[i_new];
        *old = 0;
        return 1;
    }
    if (b->param_have[i_old]) {
        *v = b->param_val[i_old];
        *old = 1;
        return 1;
    }
    return 0;
}

#if defined(__GNUC__)
__attribute__((format(printf, 4, 5)))
#endif
static void finding(bridge_t *b, int32_t *found, int32_t check, const char *fmt, ...)
{
    int i = 0;
    va_list ap;
    while ((1 << i) != check) {
        i++;
    }
    *found |= check;
    va_start(ap, fmt);
    vsnprintf(b->finding[i], sizeof b->finding[i], fmt, ap);
    va_end(ap);
}

/* Parameters read, each check's verdict. The names and limits: docs/mavlink.md. */
static int32_t evaluate_params(bridge_t *b)
{
    int32_t f = 0;
    float v, vmin, vcruise;
    int old, i;
    const double maxcmd = host_rad_to_deg((double)b->cfg.max_roll_cmd_rad);
    for (i = 0; i < BRIDGE_N_PARAMS; i++) {
        if (params[i].required && param_applies(b, i) && !b->param_have[i] &&
            (((uint32_t)b->st.fw_version & FW_MASK) != 0 || i == P_FENCE_ACTION || i == P_STALL_PREVENTION ||
             i == P_STICK_MIXING || i == P_THROTTLE_NUDGE)) {
            finding(b, &f, params[i].check, "flock: %s not read", params[i].name);
        }
    }
    if (((uint32_t)b->st.fw_version & FW_MASK) == 0 || b->tm.autopilot != MAV_AUTOPILOT_ARDUPILOTMEGA) {
        finding(b, &f, FLOCK_BRIDGE_STATUS_T_CHECK_VERSION, "flock: firmware version unknown or not ArduPilot");
    }
    if (b->param_have[P_FENCE_ACTION] && (b->param_val[P_FENCE_ACTION] == 6.0f || b->param_val[P_FENCE_ACTION] == 7.0f)) {
        finding(b, &f, FLOCK_BRIDGE_STATUS_T_CHECK_FENCE, "flock: FENCE_ACTION=%.0f: a breach flies GUIDED",
                b->param_val[P_FENCE_ACTION]);
    }
    if (b->param_have[P_STALL_PREVENTION] && b->param_val[P_STALL_PREVENTION] != 0.0f &&
        param_either(b, P_AIRSPEED_MIN, P_ARSPD_FBW_MIN, &vmin, &old) &&
        param_either(b, P_AIRSPEED_CRUISE, P_TRIM_ARSPD_CM, &vcruise, &old)) {
        /* ArduPlane's update_load_factor(): bank <= acos((v1g/airspeed)^2), v1g = AIRSPEED_MIN, never
         * below 25 deg; from 4.7 v1g = AIRSPEED_STALL when set, and FLIGHT_OPTIONS bit 16 with an
         * airspeed sensor lowers the floor to LEVEL_ROLL_LIMIT, so no floor is assumed there
         * (docs/mavlink.md, "What ArduPlane does") */
        const int v47 = ((uint32_t)b->st.fw_version & FW_MASK) >= BRIDGE_FW(4, 7);
        const double v1g = v47 && b->param_have[P_AIRSPEED_STALL] && b->param_val[P_AIRSPEED_STALL] > 0.0f
                               ? (double)b->param_val[P_AIRSPEED_STALL]
                               : (double)vmin;
        const double cruise = old ? vcruise * 0.01 : vcruise;
        const double ratio = cruise > 0.0 ? (v1g / cruise) * (v1g / cruise) : 1.0;
        double bank = ratio >= 1.0 ? 0.0 : host_rad_to_deg(acos(ratio));
        bank = bank < 25.0 && !v47 ? 25.0 : bank;
        if (bank < maxcmd) {
            finding(b, &f, FLOCK_BRIDGE_STATUS_T_CHECK_STALL, "flock: STALL_PREVENTION bank %.1f < %.0f deg", bank, maxcmd);
        }
    }
    if (b->param_have[P_STICK_MIXING] && b->param_val[P_STICK_MIXING] != 0.0f) {
        finding(b, &f, FLOCK_BRIDGE_STATUS_T_CHECK_STICK_MIXING, "flock: STICK_MIXING=%.0f adds stick roll",
                b->param_val[P_STICK_MIXING]);
    }
    if (b->param_have[P_THROTTLE_NUDGE] && b->param_val[P_THROTTLE_NUDGE] != 0.0f) {
        finding(b, &f, FLOCK_BRIDGE_STATUS_T_CHECK_THROTTLE_NUDGE, "flock: THROTTLE_NUDGE=%.0f: stick sets speed",
                b->param_val[P_THROTTLE_NUDGE]);
    }
    if (b->param_have[P_GUIDED_TIMEOUT] && !(b->param_val[P_GUIDED_TIMEOUT] >= 1.0f && b->param_val[P_GUIDED_TIMEOUT] <= 5.0f)) {
        finding(b, &f, FLOCK_BRIDGE_STATUS_T_CHECK_GUIDED_TIMEOUT, "flock: GUIDED_TIMEOUT=%.1f not in 1..5 s",
                b->param_val[P_GUIDED_TIMEOUT]);
    }
    if (param_either(b, P_ROLL_LIMIT_DEG, P_LIM_ROLL_CD, &v, &old) && (old ? v * 0.01 : v) < maxcmd - 1e-3) {
        finding(b, &f, FLOCK_BRIDGE_STATUS_T_CHECK_ROLL_LIMIT, "flock: roll limit %.1f < %.0f deg", old ? v * 0.01 : v, maxcmd);
    }
    if (b->cfg.engage && b->param_have[P_FLTMODE_GCSBLOCK] && ((long)b->param_val[P_FLTMODE_GCSBLOCK] & (1L << 13))) {
        /* bit 13 of FLTMODE_GCSBLOCK is GUIDED (ArduPlane/system.cpp, gcs_mode_enabled()) */
        finding(b, &f, FLOCK_BRIDGE_STATUS_T_CHECK_GCSBLOCK, "flock: FLTMODE_GCSBLOCK=%.0f blocks --engage",
                b->param_val[P_FLTMODE_GCSBLOCK]);
    }
    if (b->param_have[P_AVD_ENABLE] && b->param_val[P_AVD_ENABLE] != 0.0f && b->param_have[P_AVD_F_RCVRY] &&
        b->param_val[P_AVD_F_RCVRY] == 1.0f) {
        finding(b, &f, FLOCK_BRIDGE_STATUS_T_CHECK_AVOID_RECOVERY, "flock: AVD_F_RCVRY=1 resumes GUIDED");
    }
    if (param_either(b, P_MAV_SYSID, P_SYSID_THISMAV, &v, &old) && v != (float)b->cfg.ap_sysid) {
        finding(b, &f, FLOCK_BRIDGE_STATUS_T_CHECK_SYSID, "flock: sysid param %.0f != --ap-sysid %d", v, b->cfg.ap_sysid);
    }
    return f;
}

static void send_param_request(bridge_t *b, const char *name)
{
    mavlink_message_t m;
    mavlink_param_request_read_t r;
    memset(&r, 0, sizeof r);
    r.target_system = b->cfg.ap_sysid;
    r.target_component = b->cfg.ap_compid;
    r.param_index = -1; /* by name */
    memcpy(r.param_id, name, strnlen(name, sizeof r.param_id));
    mavlink_msg_param_request_read_encode_status(b->cfg.sysid, b->cfg.compid, &b->tx_status, &m, &r);
    emit(b, &m);
}

/* The check's verdict into the status; a STATUSTEXT for each finding that is new, and for each
 * that went away (the pilot fixed the parameter: ArduPilot broadcasts PARAM_VALUE on a set). */
static void preflight_verdict(bridge_t *b, int32_t found)
{
    const int32_t before = b->pf_phase == 3 ? b->st.findings : 0;
    int i;
    for (i = 0; i < BRIDGE_N_CHECKS; i++) {
        const int32_t bit = (int32_t)(1 << i);
        if ((found & bit) && !(before & bit)) {
            send_statustext(b, (b->cfg.accept_risk & bit) ? MAV_SEVERITY_WARNING : MAV_SEVERITY_CRITICAL, b->finding[i]);
        } else if (!(found & bit) && (before & bit)) {
            char text[51];
            snprintf(text, sizeof text, "flock: pre-flight %s fixed", risk_names[i]);
            send_statustext(b, MAV_SEVERITY_NOTICE, text);
        }
    }
    if ((found & ~b->cfg.accept_risk) == 0 && (b->pf_phase != 3 || (before & ~b->cfg.accept_risk) != 0)) {
        send_statustext(b, MAV_SEVERITY_NOTICE, found ? "flock: pre-flight check passed, risks accepted"
                                                       : "flock: pre-flight check passed");
    }
    b->st.findings = found;
    b->st.preflight = found == 0 ? FLOCK_BRIDGE_STATUS_T_PREFLIGHT_PASSED
                      : (found & ~b->cfg.accept_risk) ? FLOCK_BRIDGE_STATUS_T_PREFLIGHT_REFUSED
                                                      : FLOCK_BRIDGE_STATUS_T_PREFLIGHT_ACCEPTED;
    b->pf_phase = 3;
    b->status_pending = 1;
}

/* The check starts over at the next link-up (or at once while the link is up). */
static void preflight_restart(bridge_t *b)
{
    b->pf_phase = 0;
    b->st.preflight = FLOCK_BRIDGE_STATUS_T_PREFLIGHT_PENDING;
    b->st.findings = 0;
    b->st.fw_version = 0;
    memset(b->param_have, 0, sizeof b->param_have);
    b->status_pending = 1;
}

/* At link-up: AUTOPILOT_VERSION (MAV_CMD_REQUEST_MESSAGE), then the parameters of that
 * release (PARAM_REQUEST_READ by name), each asked again up to PF_TRIES times. */
static void preflight_step(bridge_t *b, int64_t now_us)
{
    int i, missing = 0;
    if (b->tm.hb_us < 0 || now_us - b->tm.hb_us > b->cfg.link_timeout_us) {
        if (b->pf_phase != 0) { /* link lost: the autopilot may come back rebooted, check again */
            preflight_restart(b);
        }
        return;
    }
    for (i = 0; i < BRIDGE_N_PARAMS; i++) {
        missing += param_applies(b, i) && !b->param_have[i];
    }
    if (b->pf_phase == 2 && b->pf_tries > 0 && missing == 0) { /* all answered: judge at once */
        preflight_verdict(b, evaluate_params(b));
        return;
    }
    if (b->pf_phase == 3 || (b->pf_phase != 0 && now_us - b->pf_last_us < PF_RETRY_US)) {
        return;
    }
    if (b->pf_phase == 0) {
        b->pf_phase = b->st.fw_version != 0 ? 2 : 1; /* the version may have come already */
        b->pf_tries = 0;
    }
    if (b->pf_phase == 1 && b->pf_tries < PF_TRIES) {
        b->pf_tries++;
        b->pf_last_us = now_us;
        send_command_long(b, MAV_CMD_REQUEST_MESSAGE, (float)MAVLINK_MSG_ID_AUTOPILOT_VERSION, 0.0f, 0.0f);
        return;
    }
    if (b->pf_phase == 1) { /* no AUTOPILOT_VERSION: ask every name, a finding of its own */
        b->pf_phase = 2;
        b->pf_tries = 0;
    }
    if (missing == 0 || b->pf_tries >= PF_TRIES) {
        preflight_verdict(b, evaluate_params(b));
        return;
    }
    for (i = 0; i < BRIDGE_N_PARAMS; i++) {
        if (param_applies(b, i) && !b->param_have[i]) {
            send_param_request(b, params[i].name);
        }
    }
    b->pf_tries++;
    b->pf_last_us = now_us;
}

static void on_autopilot_version(bridge_t *b, const mavlink_message_t *msg, int64_t now_us)
{
    mavlink_autopilot_version_t v;
    mavlink_msg_autopilot_version_decode(msg, &v);
    b->st.fw_version = (int32_t)v.flight_sw_version;
    if (b->pf_phase == 1 && b->st.fw_version != 0) {
        b->pf_phase = 2;
        b->pf_tries = 0;
        b->pf_last_us = now_us - PF_RETRY_US; /* ask for the parameters on this tick */
    }
}

static void on_param_value(bridge_t *b, const mavlink_message_t *msg)
{
    mavlink_param_value_t v;
    char name[17];
    int i;
    mavlink_msg_param_value_decode(msg, &v);
    memcpy(name, v.param_id, 16);
    name[16] = '\0';
    for (i = 0; i < BRIDGE_N_PARAMS; i++) {
        if (strcmp(name, params[i].name) == 0 && isfinite(v.param_value)) {
            b->param_val[i] = v.param_value;
            b->param_have[i] = 1;
            if (b->pf_phase == 3) { /* changed after the check: judged again */
                preflight_verdict(b, evaluate_params(b));
            }
        }
    }
}

void bridge_preflight_report(const bridge_t *b, char *buf, size_t n)
{
    static const char *const verdicts[] = {"not finished", "passed", "REFUSED", "passed with accepted risks"};
    const uint32_t v = (uint32_t)b->st.fw_version;
    size_t len;
    int i;
    len = (size_t)snprintf(buf, n, "pre-flight check: %s; firmware %u.%u.%u\n",
                           verdicts[b->st.preflight >= 0 && b->st.preflight <= 3 ? b->st.preflight : 0],
                           v >> 24, (v >> 16) & 0xffu, (v >> 8) & 0xffu);
    for (i = 0; i < BRIDGE_N_PARAMS && len < n; i++) {
        if (b->param_have[i]) {
            len += (size_t)snprintf(buf + len, n - len, "  %-16s = %g\n", params[i].name, (double)b->param_val[i]);
        }
    }
    for (i = 0; i < BRIDGE_N_CHECKS && len < n; i++) {
        if (b->st.findings & (1 << i)) {
            len += (size_t)snprintf(buf + len, n - len, "%s: %s (--accept-risk %s)\n",
                                    (b->cfg.accept_risk & (1 << i)) ? "ACCEPTED" : "UNSAFE", b->finding[i] + 7,
                                    risk_names[i]);
        }
    }
}

void bridge_note_peer_change(bridge_t *b)
{
    b->st.n_peer_changes++;
    b->status_pending = 1;
}

/* ---- telemetry --------------------------------------------------------------------------- */

static void on_heartbeat(bridge_t *b, const mavlink_heartbeat_t *h, int64_t now_us)
{
    const int mode = (int)h->custom_mode;
    const int relinked = b->tm.hb_us < 0 || now_us - b->tm.hb_us > b->cfg.link_timeout_us;
    if (mode == BRIDGE_PLANE_GUIDED && (b->tm.mode != BRIDGE_PLANE_GUIDED || relinked)) {
        b->guided_seq = b->rx_seq; /* GUIDED entered (or seen anew): a fence report after this one
                                    * rules out a breach */
    }
    b->tm.mode = (int32_t)mode;
    b->tm.armed = (h->base_mode & MAV_MODE_FLAG_SAFETY_ARMED) ? 1 : 0;
    b->tm.autopilot = h->autopilot;
    b->tm.hb_us = now_us;
    b->ap_heartbeat_in_feed = 1;
}

static void on_sys_status(bridge_t *b, const mavlink_message_t *msg, int64_t now_us)
{
    mavlink_sys_status_t s;
    const uint32_t fence = MAV_SYS_STATUS_GEOFENCE, pitot = MAV_SYS_STATUS_SENSOR_DIFFERENTIAL_PRESSURE;
    mavlink_msg_sys_status_decode(msg, &s);
    /* ArduPilot (AC_Fence::sys_status_*()): the geofence bit is present with a fence, enabled
     * unless the action is report-only, and unhealthy while breached -- enabled or not; a breach
     * of a report-only fence stops flock too. The airspeed sensor: enabled and unhealthy. */
    if (s.onboard_control_sensors_present & fence) {
        b->st.fence_breach = (s.onboard_control_sensors_health & fence) ? 0 : 1;
    } else {
        b->st.fence_breach = 0;
    }
    b->tm.airspeed_unhealthy = (s.onboard_control_sensors_present & pitot) && (s.onboard_control_sensors_enabled & pitot) &&
                               !(s.onboard_control_sensors_health & pitot);
    b->fence_seq = b->rx_seq;
    b->tm.sys_us = now_us;
}

static void on_nav_roll(bridge_t *b, float nav_roll_rad, int64_t now_us)
{
    unsigned k;
    b->tm.nav_roll_rad = nav_roll_rad;
    b->st.ap_nav_roll_rad = nav_roll_rad;
    b->tm.nav_us = now_us;
    for (k = 0; k < 8 && k < b->sent_n; k++) {
        const unsigned j = (b->sent_n - 1u - k) % 8u;
        if ((k == 0 || now_us - b->sent_us[j] <= NAV_WINDOW_US) &&
            fabsf(nav_roll_rad - b->sent_roll[j]) <= b->st.nav_roll_tol_rad) {
            b->nav_match_us = now_us;
            break;
        }
    }
}

/* Why a resume now is refused (RESUME_*, ACCEPTED when it may end the hold). */
static int resume_refusal(const bridge_t *b, int64_t now_us)
{
    if (b->tm.hb_us < 0 || now_us - b->tm.hb_us > b->cfg.link_timeout_us) {
        return FLOCK_BRIDGE_STATUS_T_RESUME_NO_LINK;
    }
    if (b->st.hold == FLOCK_BRIDGE_STATUS_T_HOLD_NONE) {
        return FLOCK_BRIDGE_STATUS_T_RESUME_NOT_HELD;
    }
    if (b->st.fence_breach == 1 || b->tm.mode == BRIDGE_PLANE_AVOID_ADSB) {
        return FLOCK_BRIDGE_STATUS_T_RESUME_BREACH;
    }
    if (b->tm.mode != BRIDGE_PLANE_GUIDED) {
        return FLOCK_BRIDGE_STATUS_T_RESUME_NOT_GUIDED;
    }
    if (b->tm.armed != 1) {
        return FLOCK_BRIDGE_STATUS_T_RESUME_NOT_ARMED;
    }
    return FLOCK_BRIDGE_STATUS_T_RESUME_ACCEPTED;
}

/* A COMMAND_LONG or COMMAND_INT to the bridge (docs/mavlink.md, "Safety rules"): only
 * MAV_CMD_DO_PAUSE_CONTINUE with param1 = 1 from the configured ground station, and only while
 * resume_refusal() finds nothing, ends a hold; the next tick then commands again. Every command
 * is answered with COMMAND_ACK (result_param2: RESUME_*) and counted; the configured ground
 * station's also with a STATUSTEXT (others' are not echoed: they could flood the link). */
static void on_bridge_command(bridge_t *b, const mavlink_message_t *msg, int64_t now_us)
{
    const int is_long = msg->msgid == MAVLINK_MSG_ID_COMMAND_LONG;
    const uint16_t command = is_long ? mavlink_msg_command_long_get_command(msg) : mavlink_msg_command_int_get_command(msg);
    const float param1 = is_long ? mavlink_msg_command_long_get_param1(msg) : mavlink_msg_command_int_get_param1(msg);
    mavlink_message_t m;
    int code;
    uint8_t result;
    char text[51];
    if (b->cfg.gcs_sysid == 0 || msg->sysid != b->cfg.gcs_sysid) {
        code = FLOCK_BRIDGE_STATUS_T_RESUME_NOT_GCS;
    } else if (command != MAV_CMD_DO_PAUSE_CONTINUE || param1 != 1.0f) {
        code = FLOCK_BRIDGE_STATUS_T_RESUME_BAD_CMD;
    } else {
        code = resume_refusal(b, now_us);
    }
    result = code == FLOCK_BRIDGE_STATUS_T_RESUME_ACCEPTED ? MAV_RESULT_ACCEPTED
             : code == FLOCK_BRIDGE_STATUS_T_RESUME_NOT_GCS ? MAV_RESULT_DENIED
             : code == FLOCK_BRIDGE_STATUS_T_RESUME_BAD_CMD ? MAV_RESULT_UNSUPPORTED
                                                             : MAV_RESULT_TEMPORARILY_REJECTED;
    mavlink_msg_command_ack_pack_status(b->cfg.sysid, b->cfg.compid, &b->tx_status, &m, command, result, 0, code,
                                        msg->sysid, msg->compid);
    emit(b, &m);
    b->st.last_resume = (int8_t)code;
    b->last_cmd_sysid = msg->sysid;
    b->status_pending = 1;
    if (code == FLOCK_BRIDGE_STATUS_T_RESUME_ACCEPTED) {
        b->st.hold = FLOCK_BRIDGE_STATUS_T_HOLD_NONE;
        b->engage_spent = 1;
        b->st.n_gcs_resumes++;
        snprintf(text, sizeof text, "flock: resume by ground station %d accepted", msg->sysid);
        send_statustext(b, MAV_SEVERITY_NOTICE, text);
        return;
    }
    b->st.n_gcs_refused++;
    /* a repeated refusal is said once a second at most: a burst of commands must not fill the
     * output that the roll targets and the TIMESYNC answer share */
    if (code != FLOCK_BRIDGE_STATUS_T_RESUME_NOT_GCS &&
        (code != b->last_refusal_code || now_us - b->last_refusal_us >= REFUSAL_TEXT_US)) {
        snprintf(text, sizeof text, "flock: resume refused (%s)", bridge_resume_name(code));
        send_statustext(b, MAV_SEVERITY_WARNING, text);
        b->last_refusal_code = code;
        b->last_refusal_us = now_us;
    }
}

/* A frame of another system or component. Heartbeats of ground stations and other aircraft
 * (forwarded by the autopilot or a router) are counted apart, not refused; anything else from
 * them is not used and counted as BAD_SYSID. */
static int on_foreign(bridge_t *b, const mavlink_message_t *msg, int64_t now_us)
{
    if ((msg->msgid == MAVLINK_MSG_ID_COMMAND_LONG && mavlink_msg_command_long_get_target_system(msg) == b->cfg.sysid &&
         mavlink_msg_command_long_get_target_component(msg) == b->cfg.compid) ||
        (msg->msgid == MAVLINK_MSG_ID_COMMAND_INT && mavlink_msg_command_int_get_target_system(msg) == b->cfg.sysid &&
         mavlink_msg_command_int_get_target_component(msg) == b->cfg.compid)) {
        on_bridge_command(b, msg, now_us);
        return 0;
    }
    if (msg->msgid == MAVLINK_MSG_ID_HEARTBEAT) {
        if (mavlink_msg_heartbeat_get_type(msg) == MAV_TYPE_GCS) {
            b->st.n_gcs_heartbeats++;
        } else {
            b->st.n_other_heartbeats++;
        }
        return 0;
    }
    count_bad(b, FLOCK_BRIDGE_STATUS_T_BAD_SYSID);
    return 0;
}

/* One frame from the link: checked, then used. Returns 1 accepted, 0 rejected. */
static int on_message(bridge_t *b, const mavlink_message_t *msg, int64_t now_us)
{
    if (msg->sysid != b->cfg.ap_sysid || msg->compid != b->cfg.ap_compid) {
        return on_foreign(b, msg, now_us);
    }
    b->rx_seq++;
    switch (msg->msgid) {
    case MAVLINK_MSG_ID_HEARTBEAT: {
        mavlink_heartbeat_t h;
        mavlink_msg_heartbeat_decode(msg, &h);
        if (h.autopilot == MAV_AUTOPILOT_INVALID || h.custom_mode > 255u) {
            count_bad(b, FLOCK_BRIDGE_STATUS_T_BAD_RANGE);
            return 0;
        }
        on_heartbeat(b, &h, now_us);
        break;
    }
    case MAVLINK_MSG_ID_ATTITUDE: {
        mavlink_attitude_t a;
        mavlink_msg_attitude_decode(msg, &a);
        if (!finite_f(a.roll) || !finite_f(a.yaw) || !finite_f(a.pitch)) {
            count_bad(b, FLOCK_BRIDGE_STATUS_T_BAD_NONFINITE);
            return 0;
        }
        if (fabsf(a.roll) > 3.2f || fabsf(a.yaw) > 6.3f || fabsf(a.pitch) > 1.6f) {
            count_bad(b, FLOCK_BRIDGE_STATUS_T_BAD_RANGE);
            return 0;
        }
        b->tm.roll_rad = a.roll;
        b->tm.heading_rad = a.yaw; /* MAVLink yaw; converted when the state is made */
        b->tm.att_boot_ms = a.time_boot_ms;
        note_boot_ms(b, a.time_boot_ms, now_us);
        b->tm.att_us = now_us;
        break;
    }
    case MAVLINK_MSG_ID_GLOBAL_POSITION_INT: {
        mavlink_global_position_int_t p;
        mavlink_msg_global_position_int_decode(msg, &p);
        if (p.lat < -900000000 || p.lat > 900000000 || p.lon < -1800000000 || p.lon > 1800000000 ||
            p.alt < -1000000 || p.alt > 50000000 || (p.lat == 0 && p.lon == 0)) {
            count_bad(b, FLOCK_BRIDGE_STATUS_T_BAD_RANGE);
            return 0;
        }
        note_boot_ms(b, p.time_boot_ms, now_us);
        make_state(b, &p, now_us);
        break;
    }
    case MAVLINK_MSG_ID_VFR_HUD: {
        mavlink_vfr_hud_t v;
        mavlink_msg_vfr_hud_decode(msg, &v);
        if (!finite_f(v.airspeed)) {
            count_bad(b, FLOCK_BRIDGE_STATUS_T_BAD_NONFINITE);
            return 0;
        }
        if (v.airspeed < 0.0f || v.airspeed > 150.0f) {
            count_bad(b, FLOCK_BRIDGE_STATUS_T_BAD_RANGE);
            return 0;
        }
        b->tm.hud_seen_us = now_us;
        if (v.airspeed > 0.0f) { /* 0: ArduPlane has neither a sensor nor an estimate */
            b->tm.airspeed_mps = v.airspeed;
            b->tm.hud_us = now_us;
        }
        break;
    }
    case MAVLINK_MSG_ID_NAV_CONTROLLER_OUTPUT: {
        mavlink_nav_controller_output_t n;
        mavlink_msg_nav_controller_output_decode(msg, &n);
        if (!finite_f(n.nav_roll)) {
            count_bad(b, FLOCK_BRIDGE_STATUS_T_BAD_NONFINITE);
            return 0;
        }
        if (fabsf(n.nav_roll) > 90.0f) {
            count_bad(b, FLOCK_BRIDGE_STATUS_T_BAD_RANGE);
            return 0;
        }
        on_nav_roll(b, (float)host_deg_to_rad((double)n.nav_roll), now_us);
        break;
    }
    case MAVLINK_MSG_ID_SYS_STATUS:
        on_sys_status(b, msg, now_us);
        break;
    case MAVLINK_MSG_ID_FENCE_STATUS:
        b->st.fence_breach = mavlink_msg_fence_status_get_breach_status(msg) ? 1 : 0;
        b->fence_seq = b->rx_seq;
        break;
    case MAVLINK_MSG_ID_AUTOPILOT_VERSION:
        on_autopilot_version(b, msg, now_us);
        break;
    case MAVLINK_MSG_ID_PARAM_VALUE:
        on_param_value(b, msg);
        break;
    case MAVLINK_MSG_ID_SYSTEM_TIME: {
        mavlink_system_time_t t;
        mavlink_msg_system_time_decode(msg, &t);
        if (t.time_unix_usec > (uint64_t)INT64_MAX / 2) {
            count_bad(b, FLOCK_BRIDGE_STATUS_T_BAD_RANGE);
            return 0;
        }
        b->ap_unix_us = (int64_t)t.time_unix_usec; /* 0: the autopilot has no time yet */
        note_boot_ms(b, t.time_boot_ms, now_us);
        break;
    }
    case MAVLINK_MSG_ID_TIMESYNC: {
        mavlink_timesync_t t;
        mavlink_msg_timesync_decode(msg, &t);
        if (t.tc1 == 0) { /* a request (an answer has tc1 set): answered at the next tick */
            b->sync_ts1 = t.ts1;
            b->sync_pending = 1;
        }
        break;
    }
    default:
        break; /* other messages (COMMAND_ACK, ...) are not used */
    }
    b->st.n_rx_ok++;
    return 1;
}

int bridge_feed(bridge_t *b, const uint8_t *data, size_t len, int64_t now_us, int end_of_datagram)
{
    int accepted = 0;
    size_t i;
    b->ap_heartbeat_in_feed = 0;
    for (i = 0; i < len; i++) {
        mavlink_message_t msg;
        mavlink_status_t status;
        uint8_t r;
        const int idle = b->rx_status.parse_state <= MAVLINK_PARSE_STATE_IDLE;
        if (idle && data[i] != MAVLINK_STX && data[i] != MAVLINK_STX_MAVLINK1) {
            count_bad(b, FLOCK_BRIDGE_STATUS_T_BAD_GARBAGE);
            continue;
        }
        r = mavlink_frame_char_buffer(&b->rx_msg, &b->rx_status, data[i], &msg, &status);
        if (r == MAVLINK_FRAMING_OK) {
            accepted += on_message(b, &msg, now_us);
        } else if (r == MAVLINK_FRAMING_BAD_CRC || r == MAVLINK_FRAMING_BAD_SIGNATURE) {
            count_bad(b, FLOCK_BRIDGE_STATUS_T_BAD_CRC);
        }
    }
    if (end_of_datagram && b->rx_status.parse_state > MAVLINK_PARSE_STATE_IDLE) {
        count_bad(b, FLOCK_BRIDGE_STATUS_T_BAD_TRUNCATED);
        b->rx_status.parse_state = MAVLINK_PARSE_STATE_IDLE;
    }
    return accepted;
}

int bridge_on_command(bridge_t *b, const void *data, size_t len, int64_t now_us)
{
    flock_roll_command_t c;
    if (len > 0x7fffffff || flock_roll_command_t_decode(data, 0, (int)len, &c) < 0) {
        count_bad(b, FLOCK_BRIDGE_STATUS_T_BAD_COMMAND);
        return 0;
    }
    if (c.aircraft_id != b->cfg.aircraft_id || !finite_f(c.roll_cmd_rad) || c.mode < 0 || c.mode > 4) {
        count_bad(b, FLOCK_BRIDGE_STATUS_T_BAD_COMMAND);
        return 0;
    }
    b->cmd = c;
    b->have_cmd = 1;
    b->cmd_rx_us = now_us;
    b->st.follower_mode = c.mode;
    return 1;
}

/* ---- the rules --------------------------------------------------------------------------- */

/* What the follower says now: REASON_FOLLOWER_OK when its command is an instruction. */
static int follower_reason(const bridge_t *b, int64_t now_us)
{
    if (!b->have_cmd || b->cmd.mode == FLOCK_ROLL_COMMAND_T_MODE_STARTING) {
        return FLOCK_BRIDGE_STATUS_T_REASON_NO_COMMAND;
    }
    if (now_us - b->cmd_rx_us > b->cfg.cmd_timeout_us) {
        return FLOCK_BRIDGE_STATUS_T_REASON_CMD_TIMEOUT;
    }
    if (b->cmd.mode == FLOCK_ROLL_COMMAND_T_MODE_LEADER_STALE) {
        return FLOCK_BRIDGE_STATUS_T_REASON_LEADER_STALE;
    }
    if (b->cmd.mode == FLOCK_ROLL_COMMAND_T_MODE_NO_OWN_STATE) {
        return FLOCK_BRIDGE_STATUS_T_REASON_NO_OWN_STATE;
    }
    return FLOCK_BRIDGE_STATUS_T_REASON_FOLLOWER_OK;
}

static int preflight_ok(const bridge_t *b)
{
    return b->st.preflight == FLOCK_BRIDGE_STATUS_T_PREFLIGHT_PASSED ||
           b->st.preflight == FLOCK_BRIDGE_STATUS_T_PREFLIGHT_ACCEPTED;
}

static int forcing_state(int state)
{
    return state == FLOCK_BRIDGE_STATUS_T_STATE_COMMANDING || state == FLOCK_BRIDGE_STATUS_T_STATE_MISMATCH;
}

/* Stops flock did not ask for (docs/mavlink.md, "Fence and avoidance"): a geofence breach or the
 * autopilot's avoidance latches a hold; it ends only once the breach is over and the pilot has
 * left GUIDED (then selecting GUIDED again resumes), or by the ground station's resume command
 * (on_bridge_command()). Returns the state, or -1 when not held. */
static int hold_rule(bridge_t *b, int *reason)
{
    const int avoiding = b->tm.mode == BRIDGE_PLANE_AVOID_ADSB;
    if (b->st.hold == FLOCK_BRIDGE_STATUS_T_HOLD_NONE && (b->st.fence_breach == 1 || avoiding)) {
        b->st.hold = b->st.fence_breach == 1 ? FLOCK_BRIDGE_STATUS_T_HOLD_FENCE : FLOCK_BRIDGE_STATUS_T_HOLD_AVOIDANCE;
    }
    if (b->st.hold == FLOCK_BRIDGE_STATUS_T_HOLD_NONE) {
        return -1;
    }
    if (b->st.fence_breach != 1 && !avoiding && b->tm.mode >= 0 && b->tm.mode != BRIDGE_PLANE_GUIDED) {
        b->st.hold = FLOCK_BRIDGE_STATUS_T_HOLD_NONE;
        b->engage_spent = 1; /* engaging now would be resuming by itself */
        *reason = FLOCK_BRIDGE_STATUS_T_REASON_HOLD_CLEARED;
        return FLOCK_BRIDGE_STATUS_T_STATE_STANDBY;
    }
    if (b->st.fence_breach != 1 && !avoiding) { /* still GUIDED: the pilot's action (or the GCS's) resumes */
        *reason = FLOCK_BRIDGE_STATUS_T_REASON_BREACH_OVER;
    } else {
        *reason = b->st.hold == FLOCK_BRIDGE_STATUS_T_HOLD_FENCE ? FLOCK_BRIDGE_STATUS_T_REASON_FENCE_BREACH
                                                                 : FLOCK_BRIDGE_STATUS_T_REASON_AVOIDANCE;
    }
    return FLOCK_BRIDGE_STATUS_T_STATE_HELD;
}

/* Outside GUIDED: STANDBY, or --engage asks for GUIDED once. */
static int not_guided_rule(bridge_t *b, int64_t now_us, int fr, int *reason)
{
    const int cur = b->st.state;
    if (forcing_state(cur) || cur == FLOCK_BRIDGE_STATUS_T_STATE_RELEASED || cur == FLOCK_BRIDGE_STATUS_T_STATE_CHECKING) {
        b->engage_spent = 1; /* the pilot left GUIDED: that wins, and engaging is over */
        *reason = FLOCK_BRIDGE_STATUS_T_REASON_PILOT_MODE;
        return FLOCK_BRIDGE_STATUS_T_STATE_STANDBY;
    }
    if (cur == FLOCK_BRIDGE_STATUS_T_STATE_ENGAGING) {
        if (now_us - b->engage_us <= ENGAGE_WAIT_US) {
            *reason = FLOCK_BRIDGE_STATUS_T_REASON_ENGAGE;
            return cur;
        }
        *reason = FLOCK_BRIDGE_STATUS_T_REASON_ENGAGE_FAILED;
        return FLOCK_BRIDGE_STATUS_T_STATE_STANDBY;
    }
    if (b->cfg.engage && !b->engage_spent && preflight_ok(b) && !bridge_telemetry_quiet(b, now_us) &&
        b->tm.mode >= 0 && b->tm.mode < 32 &&
        (b->cfg.engage_from & (1u << b->tm.mode)) && fr == FLOCK_BRIDGE_STATUS_T_REASON_FOLLOWER_OK) {
        b->engage_spent = 1;
        b->engage_us = now_us;
        b->st.n_mode_requests++;
        send_command_long(b, MAV_CMD_DO_SET_MODE, (float)MAV_MODE_FLAG_CUSTOM_MODE_ENABLED, (float)BRIDGE_PLANE_GUIDED,
                          0.0f);
        *reason = FLOCK_BRIDGE_STATUS_T_REASON_ENGAGE;
        return FLOCK_BRIDGE_STATUS_T_STATE_ENGAGING;
    }
    *reason = (cur == FLOCK_BRIDGE_STATUS_T_STATE_STANDBY && (b->st.reason == FLOCK_BRIDGE_STATUS_T_REASON_PILOT_MODE ||
                                                              b->st.reason == FLOCK_BRIDGE_STATUS_T_REASON_ENGAGE_FAILED ||
                                                              b->st.reason == FLOCK_BRIDGE_STATUS_T_REASON_HOLD_CLEARED))
                  ? b->st.reason
                  : FLOCK_BRIDGE_STATUS_T_REASON_NOT_GUIDED;
    return FLOCK_BRIDGE_STATUS_T_STATE_STANDBY;
}

/* In GUIDED, armed, not held: a fence report after GUIDED came (a breach may be what put the
 * aircraft into GUIDED), the follower's instruction, the pre-flight check; then COMMANDING
 * while nav_roll follows the roll sent, MISMATCH when it has not for NAV_GRACE_US. */
static int guided_rule(bridge_t *b, int64_t now_us, int fr, int *reason)
{
    int64_t ref;
    if (b->fence_seq <= b->guided_seq) {
        *reason = FLOCK_BRIDGE_STATUS_T_REASON_FENCE_UNKNOWN;
        return FLOCK_BRIDGE_STATUS_T_STATE_RELEASED;
    }
    if (fr != FLOCK_BRIDGE_STATUS_T_REASON_FOLLOWER_OK) {
        *reason = fr;
        return FLOCK_BRIDGE_STATUS_T_STATE_RELEASED;
    }
    if (!preflight_ok(b)) {
        *reason = b->st.preflight == FLOCK_BRIDGE_STATUS_T_PREFLIGHT_PENDING ? FLOCK_BRIDGE_STATUS_T_REASON_PREFLIGHT_PENDING
                                                                             : FLOCK_BRIDGE_STATUS_T_REASON_PREFLIGHT_FAILED;
        return FLOCK_BRIDGE_STATUS_T_STATE_CHECKING;
    }
    /* A reboot shorter than the link timeout keeps the HEARTBEATs coming but stops the streams
     * (docs/mavlink.md, "Autopilot reboot"): no forced roll until a stamped message shows which
     * boot is talking. */
    if (bridge_telemetry_quiet(b, now_us)) {
        *reason = FLOCK_BRIDGE_STATUS_T_REASON_TELEMETRY_QUIET;
        return FLOCK_BRIDGE_STATUS_T_STATE_RELEASED;
    }
    if (!forcing_state(b->st.state)) {
        b->forcing_since_us = now_us;
    }
    ref = b->nav_match_us > b->forcing_since_us ? b->nav_match_us : b->forcing_since_us;
    if (now_us - ref <= NAV_GRACE_US) {
        *reason = FLOCK_BRIDGE_STATUS_T_REASON_FOLLOWER_OK;
        return FLOCK_BRIDGE_STATUS_T_STATE_COMMANDING;
    }
    *reason = fresh(b->tm.nav_us, now_us) ? FLOCK_BRIDGE_STATUS_T_REASON_NAV_ROLL_MISMATCH
                                          : FLOCK_BRIDGE_STATUS_T_REASON_NO_NAV_ROLL;
    return FLOCK_BRIDGE_STATUS_T_STATE_MISMATCH;
}

/* The state the rules ask for now; *reason says why. May ask for GUIDED (--engage). */
static int decide(bridge_t *b, int64_t now_us, int *reason)
{
    const int fr = follower_reason(b, now_us);
    int held;
    if (b->tm.hb_us < 0 || now_us - b->tm.hb_us > b->cfg.link_timeout_us) {
        *reason = FLOCK_BRIDGE_STATUS_T_REASON_NO_HEARTBEAT;
        return FLOCK_BRIDGE_STATUS_T_STATE_NO_LINK;
    }
    held = hold_rule(b, reason);
    if (held >= 0) {
        return held;
    }
    if (b->tm.armed != 1) {
        *reason = FLOCK_BRIDGE_STATUS_T_REASON_NOT_ARMED;
        return FLOCK_BRIDGE_STATUS_T_STATE_STANDBY;
    }
    if (b->tm.mode != BRIDGE_PLANE_GUIDED) {
        return not_guided_rule(b, now_us, fr, reason);
    }
    return guided_rule(b, now_us, fr, reason);
}

static void transition(bridge_t *b, int state, int reason, int64_t now_us)
{
    const int prev = b->st.state;
    b->st.prev_state = (int8_t)prev;
    b->st.state = (int8_t)state;
    b->st.reason = (int8_t)reason;
    b->st.n_transitions++;
    snprintf(b->text, sizeof b->text, "flock: %s (%s)", bridge_state_name(state), bridge_reason_name(reason));
    send_statustext(b, state == FLOCK_BRIDGE_STATUS_T_STATE_COMMANDING ? MAV_SEVERITY_NOTICE : MAV_SEVERITY_WARNING,
                    b->text);
    /* Held (a breach or avoidance): nothing more, not even wings level, so the autopilot's own
     * return or avoidance flies; the last forced roll lapses within GUIDED_TIMEOUT. */
    /* Released while still in GUIDED: one wings-level command, so the aircraft does not hold the
     * follower's last bank for GUIDED_TIMEOUT before ArduPlane's loiter takes over. */
    /* Not after an autopilot reboot (the check restarted, PENDING): the new boot holds no forced
     * roll to release, and nothing goes to an autopilot the check has not passed again. Nor
     * while the telemetry is quiet: the autopilot may be rebooting, and which boot would take
     * it is not known until its time_boot_ms has been seen. */
    if (forcing_state(prev) && b->st.preflight != FLOCK_BRIDGE_STATUS_T_PREFLIGHT_PENDING &&
        !bridge_telemetry_quiet(b, now_us) &&
        (state == FLOCK_BRIDGE_STATUS_T_STATE_RELEASED || state == FLOCK_BRIDGE_STATUS_T_STATE_CHECKING)) {
        send_attitude(b, 0.0f, now_us);
    }
    b->status_pending = 1;
}

static float clamp_roll(const bridge_t *b, float r)
{
    const float lim = b->cfg.roll_limit_rad;
    return r > lim ? lim : (r < -lim ? -lim : r);
}

static void periodic(bridge_t *b, int64_t now_us)
{
    const int quiet = bridge_telemetry_quiet(b, now_us);
    mavlink_message_t m;
    if (now_us - b->last_hb_tx_us >= 1000000) {
        mavlink_msg_heartbeat_pack_status(b->cfg.sysid, b->cfg.compid, &b->tx_status, &m, MAV_TYPE_ONBOARD_CONTROLLER,
                                          MAV_AUTOPILOT_INVALID, 0, 0, MAV_STATE_ACTIVE);
        emit(b, &m);
        b->last_hb_tx_us = now_us;
    }
    /* ArduPlane sends no NAV_CONTROLLER_OUTPUT in MANUAL: not missing there. Quiet telemetry:
     * asked every second, so that an autopilot back from a reboot streams (and shows it) soon. */
    if (b->st.state != FLOCK_BRIDGE_STATUS_T_STATE_NO_LINK &&
        now_us - b->last_rate_req_us >= (quiet ? QUIET_RATE_REQ_US : RATE_REQ_US) &&
        (quiet || !(fresh(b->tm.att_us, now_us) && fresh(b->tm.pos_us, now_us) && fresh(b->tm.hud_seen_us, now_us) &&
                    fresh(b->tm.sys_us, now_us) && (b->tm.mode == BRIDGE_PLANE_MANUAL || fresh(b->tm.nav_us, now_us))))) {
        static const struct { uint16_t id; float us; } rates[] = {
            {MAVLINK_MSG_ID_ATTITUDE, (float)BRIDGE_STAMPED_PERIOD_US},
            {MAVLINK_MSG_ID_GLOBAL_POSITION_INT, (float)BRIDGE_STAMPED_PERIOD_US},
            {MAVLINK_MSG_ID_VFR_HUD, 250000.0f}, {MAVLINK_MSG_ID_NAV_CONTROLLER_OUTPUT, 250000.0f},
            {MAVLINK_MSG_ID_SYS_STATUS, 500000.0f}, {MAVLINK_MSG_ID_FENCE_STATUS, 500000.0f}};
        size_t i;
        for (i = 0; i < sizeof rates / sizeof rates[0]; i++) {
            send_command_long(b, MAV_CMD_SET_MESSAGE_INTERVAL, (float)rates[i].id, rates[i].us, 0.0f);
        }
        b->last_rate_req_us = now_us;
    }
    if (now_us - b->last_nv_tx_us >= 1000000) {
        send_named_float(b, "flk_mode", (float)b->st.follower_mode, now_us);
        send_named_float(b, "flk_g", b->have_cmd ? b->cmd.cost_g : -1.0f, now_us);
        send_named_float(b, "flk_state", (float)b->st.state, now_us);
        b->last_nv_tx_us = now_us;
    }
    if (now_us - b->last_status_us >= 1000000) {
        b->status_pending = 1;
        b->last_status_us = now_us;
    }
}

void bridge_tick(bridge_t *b, int64_t now_us)
{
    int reason = FLOCK_BRIDGE_STATUS_T_REASON_NONE;
    int state;
    preflight_step(b, now_us);
    state = decide(b, now_us, &reason);
    if (state != b->st.state || reason != b->st.reason) {
        transition(b, state, reason, now_us);
    }
    b->st.ap_mode = b->tm.mode;
    b->st.ap_armed = (int8_t)b->tm.armed;
    b->st.commanding = (int8_t)forcing_state(b->st.state);
    if (b->st.commanding && (!b->was_commanding || now_us - b->last_att_tx_us >= b->cfg.attitude_period_us)) {
        send_attitude(b, clamp_roll(b, b->cmd.roll_cmd_rad), now_us);
    }
    b->was_commanding = b->st.commanding;
    periodic(b, now_us);
    if (b->sync_pending) {
        answer_timesync(b, now_us);
    }
}

int bridge_take_state(bridge_t *b, flock_aircraft_state_t *out)
{
    if (!b->state_pending) {
        return 0;
    }
    *out = b->state;
    b->state_pending = 0;
    return 1;
}

int bridge_take_status(bridge_t *b, flock_bridge_status_t *out)
{
    if (!b->status_pending) {
        return 0;
    }
    b->st.seq++;
    *out = b->st;
    out->text = b->text;
    b->status_pending = 0;
    return 1;
}
