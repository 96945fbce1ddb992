/*
 * bridge_core.c - the MAVLink bridge's rules, conversions and input checks, free of I/O.
 * The rules, one by one, are in docs/mavlink.md ("Safety rules"); ArduPlane's side of them
 * ("What ArduPlane does") is cited there from ArduPilot's source.
 */
#define _POSIX_C_SOURCE 200809L
#include "bridge_core.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define PI_D 3.14159265358979323846
#define FRESH_US 1000000      /* telemetry older than this is not valid in FLOCK_STATE */
#define RATE_REQ_US 5000000   /* re-request message rates this often while one is missing */
#define ENGAGE_WAIT_US 3000000 /* GUIDED must appear this soon after the request */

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
    cfg->roll_limit_rad = (float)(50.0 * PI_D / 180.0);
}

const char *bridge_state_name(int state)
{
    static const char *const names[] = {"NO_LINK", "STANDBY", "RELEASED", "COMMANDING", "ENGAGING"};
    return state >= 0 && state <= 4 ? names[state] : "?";
}

const char *bridge_reason_name(int reason)
{
    static const char *const names[] = {"none", "no heartbeat", "not armed", "not GUIDED",
                                        "pilot changed mode", "no command", "commands stopped",
                                        "leader stale", "no own state", "follower ok",
                                        "engage", "engage failed"};
    return reason >= 0 && reason <= 11 ? names[reason] : "?";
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
    double h = PI_D / 2.0 - (double)yaw_rad + gamma_rad;
    h = fmod(h + PI_D, 2.0 * PI_D);
    if (h < 0.0) {
        h += 2.0 * PI_D;
    }
    return (float)(h - PI_D);
}

int bridge_init(bridge_t *b, const bridge_config_t *cfg, int64_t now_us)
{
    memset(b, 0, sizeof *b);
    b->cfg = *cfg;
    if (cfg->attitude_period_us <= 0 || cfg->attitude_period_us > 500000 || cfg->cmd_timeout_us <= 0 ||
        cfg->link_timeout_us <= 0 || !(cfg->roll_limit_rad > 0.0f && cfg->roll_limit_rad < 1.6f)) {
        return -1;
    }
    b->tm.hb_us = b->tm.att_us = b->tm.pos_us = b->tm.hud_us = b->tm.nav_us = -1;
    b->tm.mode = -1;
    b->tm.armed = -1;
    b->cmd.mode = -1;
    b->st.aircraft_id = cfg->aircraft_id;
    b->st.state = FLOCK_BRIDGE_STATUS_T_STATE_NO_LINK;
    b->st.prev_state = b->st.state;
    b->st.reason = FLOCK_BRIDGE_STATUS_T_REASON_NO_HEARTBEAT;
    b->st.ap_mode = -1;
    b->st.ap_armed = -1;
    b->st.follower_mode = -1;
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

static int fresh(int64_t t_us, int64_t now_us) { return t_us >= 0 && now_us - t_us <= FRESH_US; }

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
    if (fresh(b->tm.hud_us, now_us)) {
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
    b->state_pending = b->tm.att_us >= 0 && b->tm.hud_us >= 0;
}

/* One frame from the link: checked, then used. Returns 1 accepted, 0 rejected. */
static int on_message(bridge_t *b, const mavlink_message_t *msg, int64_t now_us)
{
    if (msg->sysid != b->cfg.ap_sysid || msg->compid != b->cfg.ap_compid) {
        count_bad(b, FLOCK_BRIDGE_STATUS_T_BAD_SYSID);
        return 0;
    }
    switch (msg->msgid) {
    case MAVLINK_MSG_ID_HEARTBEAT: {
        mavlink_heartbeat_t h;
        mavlink_msg_heartbeat_decode(msg, &h);
        if (h.autopilot == MAV_AUTOPILOT_INVALID || h.custom_mode > 255u) {
            count_bad(b, FLOCK_BRIDGE_STATUS_T_BAD_RANGE);
            return 0;
        }
        b->tm.mode = (int32_t)h.custom_mode;
        b->tm.armed = (h.base_mode & MAV_MODE_FLAG_SAFETY_ARMED) ? 1 : 0;
        b->tm.hb_us = now_us;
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
        b->tm.airspeed_mps = v.airspeed;
        b->tm.hud_us = now_us;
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
        b->tm.nav_roll_rad = (float)((double)n.nav_roll * PI_D / 180.0);
        b->st.ap_nav_roll_rad = b->tm.nav_roll_rad;
        b->tm.nav_us = now_us;
        break;
    }
    case MAVLINK_MSG_ID_SYSTEM_TIME: {
        mavlink_system_time_t t;
        mavlink_msg_system_time_decode(msg, &t);
        if (t.time_unix_usec > (uint64_t)INT64_MAX / 2) {
            count_bad(b, FLOCK_BRIDGE_STATUS_T_BAD_RANGE);
            return 0;
        }
        b->ap_unix_us = (int64_t)t.time_unix_usec; /* 0: the autopilot has no time yet */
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
        break; /* other messages (COMMAND_ACK, SYS_STATUS, ...) are not used */
    }
    b->st.n_rx_ok++;
    return 1;
}

int bridge_feed(bridge_t *b, const uint8_t *data, size_t len, int64_t now_us, int end_of_datagram)
{
    int accepted = 0;
    size_t i;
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

/* The state the rules ask for now; *reason says why. May ask for GUIDED (--engage). */
static int decide(bridge_t *b, int64_t now_us, int *reason)
{
    const int cur = b->st.state;
    const int fr = follower_reason(b, now_us);
    const int in_guided_states = cur == FLOCK_BRIDGE_STATUS_T_STATE_COMMANDING ||
                                 cur == FLOCK_BRIDGE_STATUS_T_STATE_RELEASED;
    if (b->tm.hb_us < 0 || now_us - b->tm.hb_us > b->cfg.link_timeout_us) {
        *reason = FLOCK_BRIDGE_STATUS_T_REASON_NO_HEARTBEAT;
        return FLOCK_BRIDGE_STATUS_T_STATE_NO_LINK;
    }
    if (b->tm.armed != 1) {
        *reason = FLOCK_BRIDGE_STATUS_T_REASON_NOT_ARMED;
        return FLOCK_BRIDGE_STATUS_T_STATE_STANDBY;
    }
    if (b->tm.mode != BRIDGE_PLANE_GUIDED) {
        if (in_guided_states) { /* the pilot left GUIDED: that wins, and engaging is over */
            b->engage_spent = 1;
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
        if (b->cfg.engage && !b->engage_spent && b->tm.mode >= 0 && b->tm.mode < 32 &&
            (b->cfg.engage_from & (1u << b->tm.mode)) && fr == FLOCK_BRIDGE_STATUS_T_REASON_FOLLOWER_OK) {
            b->engage_spent = 1;
            b->engage_us = now_us;
            b->st.n_mode_requests++;
            send_command_long(b, MAV_CMD_DO_SET_MODE, (float)MAV_MODE_FLAG_CUSTOM_MODE_ENABLED,
                              (float)BRIDGE_PLANE_GUIDED, 0.0f);
            *reason = FLOCK_BRIDGE_STATUS_T_REASON_ENGAGE;
            return FLOCK_BRIDGE_STATUS_T_STATE_ENGAGING;
        }
        *reason = (cur == FLOCK_BRIDGE_STATUS_T_STATE_STANDBY &&
                   (b->st.reason == FLOCK_BRIDGE_STATUS_T_REASON_PILOT_MODE ||
                    b->st.reason == FLOCK_BRIDGE_STATUS_T_REASON_ENGAGE_FAILED))
                      ? b->st.reason
                      : FLOCK_BRIDGE_STATUS_T_REASON_NOT_GUIDED;
        return FLOCK_BRIDGE_STATUS_T_STATE_STANDBY;
    }
    *reason = fr;
    return fr == FLOCK_BRIDGE_STATUS_T_REASON_FOLLOWER_OK ? FLOCK_BRIDGE_STATUS_T_STATE_COMMANDING
                                                           : FLOCK_BRIDGE_STATUS_T_STATE_RELEASED;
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
    /* Released while still in GUIDED: one wings-level command, so the aircraft does not hold the
     * follower's last bank for GUIDED_TIMEOUT before ArduPlane's loiter takes over. */
    if (prev == FLOCK_BRIDGE_STATUS_T_STATE_COMMANDING && state == FLOCK_BRIDGE_STATUS_T_STATE_RELEASED) {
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
    mavlink_message_t m;
    if (now_us - b->last_hb_tx_us >= 1000000) {
        mavlink_msg_heartbeat_pack_status(b->cfg.sysid, b->cfg.compid, &b->tx_status, &m, MAV_TYPE_ONBOARD_CONTROLLER,
                                          MAV_AUTOPILOT_INVALID, 0, 0, MAV_STATE_ACTIVE);
        emit(b, &m);
        b->last_hb_tx_us = now_us;
    }
    if (b->st.state != FLOCK_BRIDGE_STATUS_T_STATE_NO_LINK && now_us - b->last_rate_req_us >= RATE_REQ_US &&
        !(fresh(b->tm.att_us, now_us) && fresh(b->tm.pos_us, now_us) && fresh(b->tm.hud_us, now_us) &&
          fresh(b->tm.nav_us, now_us))) {
        static const struct { uint16_t id; float us; } rates[] = {
            {MAVLINK_MSG_ID_ATTITUDE, 100000.0f}, {MAVLINK_MSG_ID_GLOBAL_POSITION_INT, 100000.0f},
            {MAVLINK_MSG_ID_VFR_HUD, 250000.0f}, {MAVLINK_MSG_ID_NAV_CONTROLLER_OUTPUT, 250000.0f}};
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
    const int state = decide(b, now_us, &reason);
    if (state != b->st.state || reason != b->st.reason) {
        transition(b, state, reason, now_us);
    }
    b->st.ap_mode = b->tm.mode;
    b->st.ap_armed = (int8_t)b->tm.armed;
    b->st.commanding = b->st.state == FLOCK_BRIDGE_STATUS_T_STATE_COMMANDING;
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
