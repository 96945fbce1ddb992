/*
 * test_bridge_core.c - the MAVLink bridge's rules (docs/mavlink.md, "Safety rules"), each on its
 * own, its frames and conversions, and bad link input: all through bridge_core's I/O-free API.
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "bridge_core.h"
#include "flock/host/angle.h"

#define T0 1700000000000000LL
#define S 1000000LL
#define PI_F ((float)HOST_PI)

typedef struct outmsgs {
    int n_att, n_hb, n_text, n_nvf, n_set_mode, n_interval, n_other, n_param_req, n_version_req, n_ack;
    mavlink_set_attitude_target_t att;
    mavlink_command_ack_t ack;
    mavlink_heartbeat_t hb;
    char last_text[51];
    char texts[512];      /* every STATUSTEXT, ';'-separated */
    char param_names[512]; /* every PARAM_REQUEST_READ's name, ' '-separated */
    int interval_ids[8];
} outmsgs_t;

static mavlink_status_t g_ap_tx; /* the "autopilot"'s sender */

/* Parses what the bridge wants to send, then clears it. */
static outmsgs_t drain(bridge_t *b)
{
    outmsgs_t o;
    mavlink_message_t rx, msg;
    mavlink_status_t rs, st;
    size_t len = 0, i;
    const uint8_t *p = bridge_out(b, &len);
    memset(&o, 0, sizeof o);
    memset(&rx, 0, sizeof rx);
    memset(&rs, 0, sizeof rs);
    for (i = 0; i < len; i++) {
        if (mavlink_frame_char_buffer(&rx, &rs, p[i], &msg, &st) != MAVLINK_FRAMING_OK) {
            continue;
        }
        assert_int_equal(msg.sysid, b->cfg.sysid);
        assert_int_equal(msg.compid, b->cfg.compid);
        switch (msg.msgid) {
        case MAVLINK_MSG_ID_SET_ATTITUDE_TARGET: o.n_att++; mavlink_msg_set_attitude_target_decode(&msg, &o.att); break;
        case MAVLINK_MSG_ID_HEARTBEAT: o.n_hb++; mavlink_msg_heartbeat_decode(&msg, &o.hb); break;
        case MAVLINK_MSG_ID_STATUSTEXT: {
            mavlink_statustext_t t;
            mavlink_msg_statustext_decode(&msg, &t);
            memcpy(o.last_text, t.text, 50);
            o.last_text[50] = '\0';
            o.n_text++;
            strncat(o.texts, o.last_text, sizeof o.texts - strlen(o.texts) - 2);
            strcat(o.texts, ";");
            break;
        }
        case MAVLINK_MSG_ID_PARAM_REQUEST_READ: {
            mavlink_param_request_read_t r;
            char name[17];
            mavlink_msg_param_request_read_decode(&msg, &r);
            memcpy(name, r.param_id, 16);
            name[16] = '\0';
            assert_int_equal(r.param_index, -1);
            strncat(o.param_names, name, sizeof o.param_names - strlen(o.param_names) - 2);
            strcat(o.param_names, " ");
            o.n_param_req++;
            break;
        }
        case MAVLINK_MSG_ID_NAMED_VALUE_FLOAT: o.n_nvf++; break;
        case MAVLINK_MSG_ID_COMMAND_ACK: o.n_ack++; mavlink_msg_command_ack_decode(&msg, &o.ack); break;
        case MAVLINK_MSG_ID_COMMAND_LONG: {
            mavlink_command_long_t c;
            mavlink_msg_command_long_decode(&msg, &c);
            if (c.command == MAV_CMD_DO_SET_MODE) {
                o.n_set_mode++;
                assert_int_equal((int)c.param2, BRIDGE_PLANE_GUIDED);
            } else if (c.command == MAV_CMD_SET_MESSAGE_INTERVAL && o.n_interval < 8) {
                o.interval_ids[o.n_interval++] = (int)c.param1;
            } else if (c.command == MAV_CMD_REQUEST_MESSAGE) {
                assert_int_equal((int)c.param1, MAVLINK_MSG_ID_AUTOPILOT_VERSION);
                o.n_version_req++;
            }
            break;
        }
        default: o.n_other++; break;
        }
    }
    bridge_out_clear(b);
    return o;
}

static size_t frame(const mavlink_message_t *m, uint8_t *buf) { return mavlink_msg_to_send_buffer(buf, m); }

static int feed_msg(bridge_t *b, const mavlink_message_t *m, int64_t now)
{
    uint8_t buf[MAVLINK_MAX_PACKET_LEN];
    const size_t n = frame(m, buf);
    return bridge_feed(b, buf, n, now, 1);
}

static void hb_only(bridge_t *b, int mode, int armed, int64_t now)
{
    mavlink_message_t m;
    mavlink_msg_heartbeat_pack_status(1, 1, &g_ap_tx, &m, MAV_TYPE_FIXED_WING, MAV_AUTOPILOT_ARDUPILOTMEGA,
                                      MAV_MODE_FLAG_CUSTOM_MODE_ENABLED | (armed ? MAV_MODE_FLAG_SAFETY_ARMED : 0),
                                      (uint32_t)mode, MAV_STATE_ACTIVE);
    feed_msg(b, &m, now);
}

/* SYS_STATUS with a fence (enabled unless breached is given) and an airspeed sensor. */
static void sys_status(bridge_t *b, int breached, int pitot_healthy, int64_t now)
{
    mavlink_message_t m;
    const uint32_t present = MAV_SYS_STATUS_GEOFENCE | MAV_SYS_STATUS_SENSOR_DIFFERENTIAL_PRESSURE;
    const uint32_t health = (breached ? 0u : MAV_SYS_STATUS_GEOFENCE) |
                            (pitot_healthy ? MAV_SYS_STATUS_SENSOR_DIFFERENTIAL_PRESSURE : 0u);
    mavlink_msg_sys_status_pack_status(1, 1, &g_ap_tx, &m, present, present, health, 500, 12000, -1, -1, 0, 0, 0, 0, 0,
                                       0, 0, 0, 0);
    feed_msg(b, &m, now);
}

static void nav_roll(bridge_t *b, float roll_rad, int64_t now)
{
    mavlink_message_t m;
    mavlink_msg_nav_controller_output_pack_status(1, 1, &g_ap_tx, &m, roll_rad * 180.0f / PI_F, 0, 0, 0, 0, 0, 0, 0);
    feed_msg(b, &m, now);
}

static int64_t g_boot_us = T0; /* when the "autopilot" booted: its time_boot_ms counts from it */

static void system_time(bridge_t *b, uint32_t boot_ms, int64_t now)
{
    mavlink_message_t m;
    mavlink_msg_system_time_pack_status(1, 1, &g_ap_tx, &m, (uint64_t)now, boot_ms);
    feed_msg(b, &m, now);
}

/* A time-stamped message as the 10 Hz streams bring them between heartbeats */
static void stamp(bridge_t *b, int64_t now) { system_time(b, (uint32_t)((now - g_boot_us) / 1000), now); }

/* The autopilot's streams as ArduPlane sends them: HEARTBEAT, SYSTEM_TIME (time-stamped
 * telemetry: without it the bridge takes the autopilot for rebooting), SYS_STATUS (fence not
 * breached) and NAV_CONTROLLER_OUTPUT with nav_roll = the roll last forced (ArduPlane follows it). */
static void hb(bridge_t *b, int mode, int armed, int64_t now)
{
    hb_only(b, mode, armed, now);
    stamp(b, now);
    sys_status(b, 0, 1, now);
    if (mode == BRIDGE_PLANE_GUIDED && b->sent_n > 0) {
        nav_roll(b, b->st.roll_cmd_rad, now);
    }
}

static void param(bridge_t *b, const char *name, float value, int64_t now)
{
    mavlink_message_t m;
    char id[16] = {0}; /* the packer copies all 16 bytes */
    memcpy(id, name, strnlen(name, sizeof id));
    mavlink_msg_param_value_pack_status(1, 1, &g_ap_tx, &m, id, value, MAV_PARAM_TYPE_REAL32, 300, 0);
    feed_msg(b, &m, now);
}

static void version(bridge_t *b, int major, int minor, int patch, int64_t now)
{
    mavlink_message_t m;
    static const uint8_t z8[8] = {0};
    static const uint8_t z18[18] = {0};
    const uint32_t v = ((uint32_t)major << 24) | ((uint32_t)minor << 16) | ((uint32_t)patch << 8) | 255u;
    mavlink_msg_autopilot_version_pack_status(1, 1, &g_ap_tx, &m, 0, v, 0, 0, 0, z8, z8, z8, 0, 0, 0, z18);
    feed_msg(b, &m, now);
}

/* Parameters of ArduPlane 4.6 set as docs/mavlink.md's checklist asks. */
static void safe_params(bridge_t *b, int64_t now)
{
    param(b, "FENCE_ACTION", 1, now);
    param(b, "STALL_PREVENTION", 1, now);
    param(b, "STICK_MIXING", 0, now);
    param(b, "THROTTLE_NUDGE", 0, now);
    param(b, "ROLL_LIMIT_DEG", 45, now);
    param(b, "AIRSPEED_MIN", 12, now);
    param(b, "AIRSPEED_CRUISE", 18, now);
    param(b, "FLTMODE_GCSBLOCK", 0, now);
    param(b, "AVD_ENABLE", 0, now);
    param(b, "AVD_F_RCVRY", 1, now);
    param(b, "SYSID_THISMAV", 1, now);
}

static void attitude_at(bridge_t *b, float roll, float yaw, uint32_t boot_ms, int64_t now)
{
    mavlink_message_t m;
    mavlink_msg_attitude_pack_status(1, 1, &g_ap_tx, &m, boot_ms, roll, 0.02f, yaw, 0, 0, 0);
    feed_msg(b, &m, now);
}

static void attitude(bridge_t *b, float roll, float yaw, int64_t now)
{
    attitude_at(b, roll, yaw, (uint32_t)((now - T0) / 1000), now);
}

static int position(bridge_t *b, int32_t lat, int32_t lon, int32_t alt_mm, uint32_t boot_ms, int64_t now)
{
    mavlink_message_t m;
    mavlink_msg_global_position_int_pack_status(1, 1, &g_ap_tx, &m, boot_ms, lat, lon, alt_mm, 200000, 0, 0, 0, 0);
    return feed_msg(b, &m, now);
}

static void command(bridge_t *b, int8_t mode, float roll, int64_t now)
{
    flock_roll_command_t c;
    uint8_t buf[512];
    int n;
    memset(&c, 0, sizeof c);
    c.utime = now;
    c.aircraft_id = b->cfg.aircraft_id;
    c.mode = mode;
    c.roll_cmd_rad = roll;
    c.cost_g = 12.5f;
    n = flock_roll_command_t_encode(buf, 0, (int)sizeof buf, &c);
    assert_true(n > 0);
    assert_int_equal(bridge_on_command(b, buf, (size_t)n, now), 1);
}

static void setup_bridge(bridge_t *b, int engage)
{
    bridge_config_t cfg;
    bridge_config_default(&cfg);
    cfg.aircraft_id = 3;
    cfg.engage = engage;
    geo_origin_init(&cfg.origin, 46.5, 6.6, 400.0);
    memset(&g_ap_tx, 0, sizeof g_ap_tx);
    g_boot_us = T0;
    assert_int_equal(bridge_init(b, &cfg, T0), 0);
    /* the pre-flight check's answers, before the link: it passes at the first heartbeat */
    version(b, 4, 6, 2, T0);
    safe_params(b, T0);
}

/* A bridge whose pre-flight check has not run: it asks and is answered by the test. */
static void setup_unchecked(bridge_t *b, int engage, int32_t accept)
{
    bridge_config_t cfg;
    bridge_config_default(&cfg);
    cfg.engage = engage;
    cfg.accept_risk = accept;
    memset(&g_ap_tx, 0, sizeof g_ap_tx);
    g_boot_us = T0;
    assert_int_equal(bridge_init(b, &cfg, T0), 0);
}

/* GUIDED, armed, a fresh FLOCK instruction: commanding. */
static void to_commanding(bridge_t *b, int64_t *now, float roll)
{
    hb(b, BRIDGE_PLANE_GUIDED, 1, *now);
    command(b, FLOCK_ROLL_COMMAND_T_MODE_FLOCK, roll, *now);
    bridge_tick(b, *now);
    assert_int_equal(b->st.state, FLOCK_BRIDGE_STATUS_T_STATE_COMMANDING);
}

static void test_roll_only_mask_and_quaternion(void **state)
{
    bridge_t b;
    int64_t now = T0;
    outmsgs_t o;
    double r;
    (void)state;
    setup_bridge(&b, 0);
    to_commanding(&b, &now, 0.35f);
    o = drain(&b);
    assert_int_equal(o.n_att, 1);
    assert_int_equal(o.att.type_mask, 198); /* attitude, throttle, pitch and yaw rate ignored */
    assert_int_equal(o.att.type_mask & 1, 0); /* body roll rate bit clear: ArduPlane forces roll */
    assert_int_equal(o.att.target_system, 1);
    assert_int_equal(o.att.target_component, 1);
    r = atan2(2.0 * (o.att.q[0] * o.att.q[1] + o.att.q[2] * o.att.q[3]),
              1.0 - 2.0 * (o.att.q[1] * o.att.q[1] + o.att.q[2] * o.att.q[2]));
    assert_true(fabs(r - 0.35) < 1e-5);
    assert_true(fabs(asin(2.0 * (o.att.q[0] * o.att.q[2] - o.att.q[3] * o.att.q[1]))) < 1e-6); /* pitch 0 */
    assert_int_equal(o.n_text, 2); /* the pre-flight verdict, then the transition */
    assert_string_equal(o.texts, "flock: pre-flight check passed;flock: COMMANDING (follower ok);");
    /* a roll beyond the limit is clamped */
    command(&b, FLOCK_ROLL_COMMAND_T_MODE_FLOCK, 1.5f, now + 300000);
    bridge_tick(&b, now + 300000);
    o = drain(&b);
    assert_int_equal(o.n_att, 1);
    assert_true(fabsf(b.st.roll_cmd_rad - b.cfg.roll_limit_rad) < 1e-6f);
}

static void test_resent_at_4_hz(void **state)
{
    bridge_t b;
    int64_t now = T0, last = -1;
    int i, n = 0;
    (void)state;
    setup_bridge(&b, 0);
    to_commanding(&b, &now, 0.1f);
    drain(&b);
    for (i = 1; i <= 200; i++) { /* 2 s in 10 ms ticks; heartbeats keep coming */
        now = T0 + i * 10000;
        if (i % 50 == 0) {
            hb(&b, BRIDGE_PLANE_GUIDED, 1, now);
        }
        bridge_tick(&b, now);
        if (drain(&b).n_att) {
            assert_true(last < 0 || now - last <= 260000);
            last = now;
            n++;
        }
    }
    assert_true(n >= 7 && n <= 9); /* >= 2 Hz, as GUIDED_TIMEOUT needs */
}

static void test_only_in_guided_and_armed(void **state)
{
    bridge_t b;
    static const int modes[] = {BRIDGE_PLANE_MANUAL, BRIDGE_PLANE_FBWA, BRIDGE_PLANE_LOITER, BRIDGE_PLANE_AUTO,
                                BRIDGE_PLANE_RTL, BRIDGE_PLANE_CIRCLE};
    size_t i;
    outmsgs_t o;
    (void)state;
    for (i = 0; i < sizeof modes / sizeof modes[0]; i++) {
        setup_bridge(&b, 0);
        hb(&b, modes[i], 1, T0);
        command(&b, FLOCK_ROLL_COMMAND_T_MODE_FLOCK, 0.2f, T0);
        bridge_tick(&b, T0);
        bridge_tick(&b, T0 + 500000);
        o = drain(&b);
        assert_int_equal(o.n_att, 0);
        assert_int_equal(o.n_set_mode, 0); /* never changes mode without --engage */
        assert_int_equal(b.st.state, FLOCK_BRIDGE_STATUS_T_STATE_STANDBY);
        assert_int_equal(b.st.reason, FLOCK_BRIDGE_STATUS_T_REASON_NOT_GUIDED);
    }
    setup_bridge(&b, 0);
    hb(&b, BRIDGE_PLANE_GUIDED, 0, T0); /* GUIDED but disarmed */
    command(&b, FLOCK_ROLL_COMMAND_T_MODE_FLOCK, 0.2f, T0);
    bridge_tick(&b, T0);
    o = drain(&b);
    assert_int_equal(o.n_att, 0);
    assert_int_equal(b.st.reason, FLOCK_BRIDGE_STATUS_T_REASON_NOT_ARMED);
}

static void test_pilot_mode_change_wins_at_once(void **state)
{
    bridge_t b;
    int64_t now = T0;
    outmsgs_t o;
    (void)state;
    setup_bridge(&b, 0);
    to_commanding(&b, &now, 0.2f);
    drain(&b);
    now += 100000;
    hb(&b, BRIDGE_PLANE_FBWA, 1, now); /* the pilot's switch */
    bridge_tick(&b, now);
    o = drain(&b);
    assert_int_equal(o.n_att, 0); /* not one more roll target, not even wings level */
    assert_int_equal(b.st.state, FLOCK_BRIDGE_STATUS_T_STATE_STANDBY);
    assert_int_equal(b.st.reason, FLOCK_BRIDGE_STATUS_T_REASON_PILOT_MODE);
    assert_int_equal(o.n_text, 1);
    assert_string_equal(o.last_text, "flock: STANDBY (pilot changed mode)");
    command(&b, FLOCK_ROLL_COMMAND_T_MODE_FLOCK, 0.2f, now + 400000);
    bridge_tick(&b, now + 400000);
    assert_int_equal(drain(&b).n_att, 0);
    assert_int_equal(b.st.reason, FLOCK_BRIDGE_STATUS_T_REASON_PILOT_MODE); /* the reason stays */
    /* the pilot gives GUIDED back: commanding again */
    now += 1000000;
    hb(&b, BRIDGE_PLANE_GUIDED, 1, now);
    command(&b, FLOCK_ROLL_COMMAND_T_MODE_FLOCK, 0.2f, now);
    bridge_tick(&b, now);
    assert_int_equal(drain(&b).n_att, 1);
    assert_int_equal(b.st.state, FLOCK_BRIDGE_STATUS_T_STATE_COMMANDING);
}

static void test_engage_once_from_allowed_modes(void **state)
{
    bridge_t b;
    int64_t now = T0;
    outmsgs_t o;
    int i;
    (void)state;
    setup_bridge(&b, 1); /* --engage, from LOITER only (default) */
    hb(&b, BRIDGE_PLANE_FBWA, 1, now);
    command(&b, FLOCK_ROLL_COMMAND_T_MODE_FLOCK, 0.2f, now);
    bridge_tick(&b, now);
    assert_int_equal(drain(&b).n_set_mode, 0); /* FBWA is not allowed */
    now += 500000;
    hb(&b, BRIDGE_PLANE_LOITER, 1, now);
    command(&b, FLOCK_ROLL_COMMAND_T_MODE_LEADER_STALE, 0.0f, now);
    bridge_tick(&b, now);
    assert_int_equal(drain(&b).n_set_mode, 0); /* no instruction from the follower: no engage */
    command(&b, FLOCK_ROLL_COMMAND_T_MODE_FLOCK, 0.2f, now);
    bridge_tick(&b, now);
    o = drain(&b);
    assert_int_equal(o.n_set_mode, 1);
    assert_int_equal(o.n_att, 0);
    assert_int_equal(b.st.state, FLOCK_BRIDGE_STATUS_T_STATE_ENGAGING);
    now += 500000;
    to_commanding(&b, &now, 0.2f);
    drain(&b);
    now += 500000;
    hb(&b, BRIDGE_PLANE_LOITER, 1, now); /* the pilot takes it back to an allowed mode */
    command(&b, FLOCK_ROLL_COMMAND_T_MODE_FLOCK, 0.2f, now);
    bridge_tick(&b, now);
    o = drain(&b);
    for (i = 1; i <= 5; i++) { /* 5 s more in LOITER with fresh instructions */
        hb(&b, BRIDGE_PLANE_LOITER, 1, now + i * S);
        command(&b, FLOCK_ROLL_COMMAND_T_MODE_FLOCK, 0.2f, now + i * S);
        bridge_tick(&b, now + i * S);
        o.n_set_mode += drain(&b).n_set_mode;
    }
    assert_int_equal(o.n_set_mode, 0); /* never asks again */
    assert_int_equal(b.st.reason, FLOCK_BRIDGE_STATUS_T_REASON_PILOT_MODE);
    assert_int_equal(b.st.n_mode_requests, 1);
}

static void test_engage_fails_if_refused(void **state)
{
    bridge_t b;
    int64_t now = T0;
    (void)state;
    setup_bridge(&b, 1);
    hb(&b, BRIDGE_PLANE_LOITER, 1, now);
    command(&b, FLOCK_ROLL_COMMAND_T_MODE_FLOCK, 0.2f, now);
    bridge_tick(&b, now);
    assert_int_equal(drain(&b).n_set_mode, 1);
    now += 3500000;
    hb(&b, BRIDGE_PLANE_LOITER, 1, now);
    command(&b, FLOCK_ROLL_COMMAND_T_MODE_FLOCK, 0.2f, now);
    bridge_tick(&b, now);
    assert_int_equal(drain(&b).n_set_mode, 0);
    assert_int_equal(b.st.state, FLOCK_BRIDGE_STATUS_T_STATE_STANDBY);
    assert_int_equal(b.st.reason, FLOCK_BRIDGE_STATUS_T_REASON_ENGAGE_FAILED);
}

/* commands stop, or the follower says it has no leader / no own state: roll released. */
static void released(int8_t mode, int stop, int reason)
{
    bridge_t b;
    int64_t now = T0;
    outmsgs_t o;
    int i;
    setup_bridge(&b, 0);
    to_commanding(&b, &now, 0.3f);
    drain(&b);
    if (!stop) {
        command(&b, mode, 0.3f, now + 100000);
    }
    for (i = 1; i <= 60; i++) { /* 6 s */
        now = T0 + i * 100000;
        stamp(&b, now);
        if (i % 10 == 0) {
            hb(&b, BRIDGE_PLANE_GUIDED, 1, now);
        }
        bridge_tick(&b, now);
        o = drain(&b);
        if (b.st.state == FLOCK_BRIDGE_STATUS_T_STATE_RELEASED) {
            break;
        }
    }
    assert_int_equal(b.st.state, FLOCK_BRIDGE_STATUS_T_STATE_RELEASED);
    assert_int_equal(b.st.reason, reason);
    assert_true(stop ? now - T0 > b.cfg.cmd_timeout_us && now - T0 <= b.cfg.cmd_timeout_us + 200000 : now - T0 <= 200000);
    assert_int_equal(o.n_att, 1); /* one wings-level target on release */
    assert_true(fabsf(b.st.roll_cmd_rad) < 1e-6f);
    assert_int_equal(o.n_text, 1);
    for (i = 1; i <= 30; i++) {
        stamp(&b, now + i * 100000);
        bridge_tick(&b, now + i * 100000);
        assert_int_equal(drain(&b).n_att, 0); /* then nothing: ArduPlane's loiter flies */
    }
}

static void test_cmd_timeout(void **state) { (void)state; released(0, 1, FLOCK_BRIDGE_STATUS_T_REASON_CMD_TIMEOUT); }
static void test_leader_stale(void **state)
{
    (void)state;
    released(FLOCK_ROLL_COMMAND_T_MODE_LEADER_STALE, 0, FLOCK_BRIDGE_STATUS_T_REASON_LEADER_STALE);
}
static void test_no_own_state(void **state)
{
    (void)state;
    released(FLOCK_ROLL_COMMAND_T_MODE_NO_OWN_STATE, 0, FLOCK_BRIDGE_STATUS_T_REASON_NO_OWN_STATE);
}

static void test_link_lost(void **state)
{
    bridge_t b;
    int64_t now = T0;
    (void)state;
    setup_bridge(&b, 0);
    to_commanding(&b, &now, 0.3f);
    command(&b, FLOCK_ROLL_COMMAND_T_MODE_FLOCK, 0.3f, now + 2 * S);
    nav_roll(&b, 0.3f, now + 2 * S); /* telemetry without heartbeats */
    stamp(&b, now + 3 * S);
    bridge_tick(&b, now + 3 * S);
    assert_int_equal(b.st.state, FLOCK_BRIDGE_STATUS_T_STATE_COMMANDING);
    drain(&b);
    bridge_tick(&b, now + 3 * S + 100000);
    assert_int_equal(b.st.state, FLOCK_BRIDGE_STATUS_T_STATE_NO_LINK);
    assert_int_equal(drain(&b).n_att, 0);
    /* back in GUIDED: what happened meanwhile (a breach?) is not known until a fence report */
    hb_only(&b, BRIDGE_PLANE_GUIDED, 1, now + 4 * S);
    command(&b, FLOCK_ROLL_COMMAND_T_MODE_FLOCK, 0.3f, now + 4 * S);
    bridge_tick(&b, now + 4 * S);
    assert_int_equal(drain(&b).n_att, 0);
    assert_int_equal(b.st.reason, FLOCK_BRIDGE_STATUS_T_REASON_FENCE_UNKNOWN);
}

static void test_heartbeat_rates_and_requests(void **state)
{
    bridge_t b;
    int i, nhb = 0, nnvf = 0, nint = 0;
    outmsgs_t o;
    (void)state;
    setup_bridge(&b, 0);
    for (i = 0; i < 100; i++) { /* 10 s */
        const int64_t now = T0 + i * 100000;
        stamp(&b, now);
        if (i % 10 == 0) {
            hb(&b, BRIDGE_PLANE_LOITER, 1, now);
        }
        bridge_tick(&b, now);
        o = drain(&b);
        nhb += o.n_hb;
        nnvf += o.n_nvf;
        if (o.n_hb) {
            assert_int_equal(o.hb.type, MAV_TYPE_ONBOARD_CONTROLLER);
            assert_int_equal(o.hb.autopilot, MAV_AUTOPILOT_INVALID);
        }
        if (o.n_interval == 6) {
            assert_int_equal(o.interval_ids[0], MAVLINK_MSG_ID_ATTITUDE);
            assert_int_equal(o.interval_ids[1], MAVLINK_MSG_ID_GLOBAL_POSITION_INT);
            assert_int_equal(o.interval_ids[2], MAVLINK_MSG_ID_VFR_HUD);
            assert_int_equal(o.interval_ids[3], MAVLINK_MSG_ID_NAV_CONTROLLER_OUTPUT);
            assert_int_equal(o.interval_ids[4], MAVLINK_MSG_ID_SYS_STATUS);
            assert_int_equal(o.interval_ids[5], MAVLINK_MSG_ID_FENCE_STATUS);
            nint++;
        }
    }
    assert_int_equal(nhb, 10);
    assert_int_equal(nnvf, 30); /* flk_mode, flk_g, flk_state at 1 Hz */
    assert_int_equal(nint, 2);  /* at link-up and 5 s later (the messages never came) */
}

static void test_heading_every_quadrant(void **state)
{
    static const float yaw_deg[] = {0, 45, 90, 135, 180, -135, -90, -45, 30, 120, -150, -60};
    static const float head_deg[] = {90, 45, 0, -45, -90, -135, 180, 135, 60, -30, -120, 150};
    size_t i;
    (void)state;
    for (i = 0; i < sizeof yaw_deg / sizeof yaw_deg[0]; i++) {
        float h = bridge_heading_from_yaw(yaw_deg[i] * PI_F / 180.0f, 0.0) * 180.0f / PI_F;
        float d = fmodf(h - head_deg[i] + 540.0f, 360.0f) - 180.0f;
        assert_true(fabsf(d) < 1e-3f);
        assert_true(h >= -180.0f && h <= 180.0f);
    }
    /* meridian convergence: true north east of the origin leans west */
    assert_true(fabsf(bridge_heading_from_yaw(0.0f, 0.01) * 180.0f / PI_F - (90.0f + 0.573f)) < 1e-2f);
}

static void test_state_frames_valid_and_time(void **state)
{
    bridge_t b;
    flock_aircraft_state_t s;
    mavlink_message_t m;
    const int64_t now = T0 + 5 * S;
    (void)state;
    setup_bridge(&b, 0);
    hb(&b, BRIDGE_PLANE_GUIDED, 1, now);
    assert_int_equal(position(&b, 465000000, 66000000, 450000, 5000, now), 1);
    assert_int_equal(bridge_take_state(&b, &s), 0); /* no attitude, airspeed yet: not published */
    attitude(&b, 0.3f, 90.0f * PI_F / 180.0f, now + 10000); /* right wing down, nose east */
    mavlink_msg_vfr_hud_pack_status(1, 1, &g_ap_tx, &m, 17.5f, 18, 90, 50, 450, 0);
    feed_msg(&b, &m, now + 20000);
    position(&b, 465000000 + 900, 66000000 + 1300, 450000, 5100, now + 100000 + 7000); /* late by 7 ms */
    assert_int_equal(bridge_take_state(&b, &s), 1);
    assert_int_equal(bridge_take_state(&b, &s), 0); /* once */
    assert_int_equal(s.aircraft_id, 3);
    assert_int_equal(s.valid, FLOCK_AIRCRAFT_STATE_T_VALID_POSITION | FLOCK_AIRCRAFT_STATE_T_VALID_HEADING |
                                  FLOCK_AIRCRAFT_STATE_T_VALID_ROLL | FLOCK_AIRCRAFT_STATE_T_VALID_AIRSPEED);
    assert_true(fabsf(s.airspeed_mps - 17.5f) < 1e-6f);
    assert_true(fabsf(s.roll_rad - 0.3f) < 1e-6f);  /* roll signs agree */
    assert_true(fabsf(s.heading_rad) < 2e-3f);      /* east: 0 in flock's frame */
    assert_true(fabs(s.x_m - 9.96) < 0.05 && fabs(s.y_m - 10.0) < 0.05); /* 1300e-7 deg lon, 900e-7 lat */
    assert_true(fabsf(s.altitude_m - 50.0f) < 1e-3f);
    /* autopilot time mapped: the smallest delay seen (the first) sets the offset */
    assert_true(llabs(s.utime - (now + 100000)) <= 20); /* + 100 ppm drift allowance */
    /* stale attitude and airspeed: no longer valid, the position still published */
    position(&b, 465000000, 66000000, 450000, 7000, now + 2 * S);
    assert_int_equal(bridge_take_state(&b, &s), 1);
    assert_int_equal(s.valid, FLOCK_AIRCRAFT_STATE_T_VALID_POSITION);
    /* reboot of the autopilot: time goes back, the offset is taken anew, and the state waits
     * for this boot's attitude and airspeed */
    position(&b, 465000000, 66000000, 450000, 100, now + 3 * S);
    assert_int_equal(bridge_take_state(&b, &s), 0);
    attitude_at(&b, 0.3f, 90.0f * PI_F / 180.0f, 110, now + 3 * S + 10000);
    mavlink_msg_vfr_hud_pack_status(1, 1, &g_ap_tx, &m, 17.5f, 18, 90, 50, 450, 0);
    feed_msg(&b, &m, now + 3 * S + 20000);
    position(&b, 465000000, 66000000, 450000, 200, now + 3 * S + 100000);
    assert_int_equal(bridge_take_state(&b, &s), 1);
    assert_int_equal(s.utime, now + 3 * S + 100000);
}

/* An autopilot reboot (docs/mavlink.md, "Autopilot reboot"): time_boot_ms back by more than
 * 1 s. The bridge says so, stops forcing roll until the pre-flight check has passed again,
 * asks for the message rates again at once, and publishes states whose time never goes back. */
static void test_autopilot_reboot(void **state)
{
    bridge_t b;
    outmsgs_t o;
    flock_aircraft_state_t s;
    mavlink_message_t m;
    int64_t now = T0 + 600 * S, before;
    (void)state;
    setup_bridge(&b, 0);
    to_commanding(&b, &now, 0.3f);
    attitude_at(&b, 0.3f, 0.0f, 600000, now);
    mavlink_msg_vfr_hud_pack_status(1, 1, &g_ap_tx, &m, 17.5f, 18, 90, 50, 450, 0);
    feed_msg(&b, &m, now);
    sys_status(&b, 0, 1, now);
    nav_roll(&b, 0.3f, now);
    system_time(&b, 600000, now);
    assert_int_equal(position(&b, 465000000, 66000000, 450000, 600000, now), 1);
    assert_int_equal(bridge_take_state(&b, &s), 1);
    before = s.utime;
    bridge_tick(&b, now);
    drain(&b);
    /* jitter between two streams' stamps is no reboot */
    system_time(&b, 599500, now + 10000);
    assert_int_equal(b.n_reboots, 0);
    /* 1.5 s later the autopilot is back from a reboot, still GUIDED and armed */
    now += 1500000;
    g_boot_us = now - 300000;
    hb(&b, BRIDGE_PLANE_GUIDED, 1, now);
    assert_int_equal(b.n_reboots, 1);
    assert_int_equal(b.reboot_from_ms, 600000);
    assert_int_equal(b.reboot_to_ms, 300);
    command(&b, FLOCK_ROLL_COMMAND_T_MODE_FLOCK, 0.3f, now);
    bridge_tick(&b, now);
    o = drain(&b);
    assert_non_null(strstr(o.texts, "flock: autopilot rebooted, checking it again"));
    /* nothing to the rebooted autopilot, not even a release's wings level: the new boot holds no
     * forced roll, and the check has not passed again */
    assert_int_equal(o.n_att, 0);
    assert_int_equal(b.st.state, FLOCK_BRIDGE_STATUS_T_STATE_CHECKING);
    assert_int_equal(b.st.reason, FLOCK_BRIDGE_STATUS_T_REASON_PREFLIGHT_PENDING);
    assert_int_equal(o.n_interval, 6); /* the rates asked again at once */
    assert_int_equal(o.n_version_req, 1);
    /* the check passes again, this boot's telemetry comes: commanding again */
    version(&b, 4, 6, 2, now + 100000);
    safe_params(&b, now + 100000);
    sys_status(&b, 0, 1, now + 100000);
    nav_roll(&b, 0.3f, now + 100000);
    command(&b, FLOCK_ROLL_COMMAND_T_MODE_FLOCK, 0.3f, now + 200000);
    bridge_tick(&b, now + 200000);
    o = drain(&b);
    assert_int_equal(b.st.state, FLOCK_BRIDGE_STATUS_T_STATE_COMMANDING);
    assert_int_equal(o.n_att, 1);
    /* this boot's first state: later than the last one of the old boot */
    attitude_at(&b, 0.3f, 0.0f, 540, now + 250000);
    feed_msg(&b, &m, now + 250000);
    assert_int_equal(position(&b, 465000000, 66000000, 450000, 550, now + 250000), 1);
    assert_int_equal(bridge_take_state(&b, &s), 1);
    assert_true(s.utime > before);
    assert_int_equal(s.utime, now + 250000);
    assert_int_equal(b.n_reboots, 1);
}

/* Flies the 10 Hz streams (a stamp every 100 ms tick, the rest at 1 Hz) from *now for n ticks,
 * commanding; returns the roll targets sent. */
static int fly_streams(bridge_t *b, int64_t *now, int n)
{
    int i, n_att = 0;
    for (i = 0; i < n; i++) {
        *now += 100000;
        stamp(b, *now);
        if (i % 10 == 0) {
            hb(b, BRIDGE_PLANE_GUIDED, 1, *now);
        }
        command(b, FLOCK_ROLL_COMMAND_T_MODE_FLOCK, 0.3f, *now);
        bridge_tick(b, *now);
        n_att += drain(b).n_att;
    }
    return n_att;
}

/* A reboot shorter than the link timeout (docs/mavlink.md, "Autopilot reboot"): 1 s silent, then
 * HEARTBEATs only (its message rates forgotten). Nothing setting the roll goes out once the
 * stamped telemetry has been quiet for BRIDGE_TELEMETRY_GAP_US -- no target, no wings level --
 * so the rebooted autopilot receives none before its check has passed again; its rates are
 * asked every second meanwhile. A gap that ends with time going on is no reboot. */
static void test_short_reboot_quiet_telemetry(void **state)
{
    bridge_t b;
    outmsgs_t o;
    int64_t now = T0 + 600 * S, last_stamp, up; /* 10 min after the boot */
    int n_after_gap = 0, n_to_rebooted = 0, n_rate_req = 0, i;
    (void)state;
    setup_bridge(&b, 0);
    to_commanding(&b, &now, 0.3f);
    assert_true(fly_streams(&b, &now, 30) >= 10);
    last_stamp = now;
    for (i = 0; i < 10; i++) { /* rebooting: silent for 1 s, the follower still commanding */
        now += 100000;
        command(&b, FLOCK_ROLL_COMMAND_T_MODE_FLOCK, 0.3f, now);
        bridge_tick(&b, now);
        o = drain(&b);
        n_after_gap += now - last_stamp > BRIDGE_TELEMETRY_GAP_US ? o.n_att : 0;
        n_rate_req += o.n_interval;
        if (now - last_stamp == BRIDGE_TELEMETRY_GAP_US + 100000) {
            assert_int_equal(b.st.state, FLOCK_BRIDGE_STATUS_T_STATE_RELEASED);
            assert_int_equal(b.st.reason, FLOCK_BRIDGE_STATUS_T_REASON_TELEMETRY_QUIET);
            assert_string_equal(o.last_text, "flock: RELEASED (telemetry quiet)");
            assert_int_equal(o.n_att, 0); /* not even a release's wings level */
        }
    }
    assert_int_equal(n_after_gap, 0);
    up = now;
    g_boot_us = up;
    for (i = 0; i < 25; i++) { /* back: HEARTBEATs only, until the rates asked for come */
        now += 100000;
        if (i % 10 == 0) {
            hb_only(&b, BRIDGE_PLANE_GUIDED, 1, now);
            sys_status(&b, 0, 1, now);
        }
        command(&b, FLOCK_ROLL_COMMAND_T_MODE_FLOCK, 0.3f, now);
        bridge_tick(&b, now);
        o = drain(&b);
        n_to_rebooted += o.n_att;
        n_rate_req += o.n_interval;
    }
    assert_int_equal(n_to_rebooted, 0);
    assert_true(n_rate_req >= 6 * 3); /* every second while quiet, from the gap on */
    assert_int_equal(b.st.reason, FLOCK_BRIDGE_STATUS_T_REASON_TELEMETRY_QUIET);
    /* the streams come: the first stamp shows the new boot before anything is sent */
    now += 100000;
    attitude_at(&b, 0.0f, 0.0f, (uint32_t)((now - g_boot_us) / 1000), now);
    assert_int_equal(b.n_reboots, 1);
    command(&b, FLOCK_ROLL_COMMAND_T_MODE_FLOCK, 0.3f, now);
    bridge_tick(&b, now);
    o = drain(&b);
    assert_int_equal(o.n_att, 0);
    assert_int_equal(b.st.state, FLOCK_BRIDGE_STATUS_T_STATE_CHECKING);
    assert_int_equal(b.st.reason, FLOCK_BRIDGE_STATUS_T_REASON_PREFLIGHT_PENDING);
    assert_int_equal(fly_streams(&b, &now, 5), 0); /* the check not answered yet */
    version(&b, 4, 6, 2, now);
    safe_params(&b, now);
    assert_true(fly_streams(&b, &now, 10) >= 3);
    assert_int_equal(b.st.state, FLOCK_BRIDGE_STATUS_T_STATE_COMMANDING);
    /* a link gap of 0.7 s that ends with time going on: released meanwhile, then commanding
     * again at once, with no check and no reboot counted */
    now += 700000;
    command(&b, FLOCK_ROLL_COMMAND_T_MODE_FLOCK, 0.3f, now);
    bridge_tick(&b, now);
    o = drain(&b);
    assert_int_equal(o.n_att, 0);
    assert_int_equal(b.st.reason, FLOCK_BRIDGE_STATUS_T_REASON_TELEMETRY_QUIET);
    assert_true(fly_streams(&b, &now, 3) >= 1);
    assert_int_equal(b.st.state, FLOCK_BRIDGE_STATUS_T_STATE_COMMANDING);
    assert_int_equal(b.n_reboots, 1);
}

/* Bad link input: counted, never forwarded. */
static void test_bad_link_input(void **state)
{
    bridge_t b;
    flock_aircraft_state_t s;
    mavlink_message_t m;
    uint8_t buf[2 * MAVLINK_MAX_PACKET_LEN];
    static const uint8_t garbage[] = {0x00, 0x11, 0x22, 0x33, 0x44};
    size_t n;
    mavlink_status_t other;
    (void)state;
    setup_bridge(&b, 0);
    memset(&other, 0, sizeof other);
    assert_int_equal(bridge_feed(&b, garbage, sizeof garbage, T0, 1), 0);
    assert_int_equal(b.st.bad[FLOCK_BRIDGE_STATUS_T_BAD_GARBAGE], 5);
    /* CRC error: one payload byte flipped */
    mavlink_msg_global_position_int_pack_status(1, 1, &g_ap_tx, &m, 10, 465000000, 66000000, 1000, 0, 0, 0, 0, 0);
    n = frame(&m, buf);
    buf[12] ^= 0x40;
    assert_int_equal(bridge_feed(&b, buf, n, T0, 1), 0);
    assert_int_equal(b.st.bad[FLOCK_BRIDGE_STATUS_T_BAD_CRC], 1);
    /* truncated: the datagram ends inside the frame */
    n = frame(&m, buf);
    assert_int_equal(bridge_feed(&b, buf, n - 3, T0, 1), 0);
    assert_int_equal(b.st.bad[FLOCK_BRIDGE_STATUS_T_BAD_TRUNCATED], 1);
    assert_int_equal(bridge_feed(&b, buf, n, T0, 1), 1); /* the parser recovered */
    assert_int_equal(b.tm.pos_us, T0);
    b.tm.pos_us = -1;
    /* wrong system id, wrong component (a heartbeat of another component is not a refusal:
     * test_foreign_heartbeats) */
    mavlink_msg_global_position_int_pack_status(2, 1, &other, &m, 10, 465000000, 66000000, 1000, 0, 0, 0, 0, 0);
    assert_int_equal(feed_msg(&b, &m, T0), 0);
    mavlink_msg_attitude_pack_status(1, 190, &other, &m, 10, 0.1f, 0, 0, 0, 0, 0);
    assert_int_equal(feed_msg(&b, &m, T0), 0);
    assert_int_equal(b.st.bad[FLOCK_BRIDGE_STATUS_T_BAD_SYSID], 2);
    assert_int_equal(b.tm.att_us, -1);
    /* absurd values */
    assert_int_equal(position(&b, 910000000, 66000000, 1000, 10, T0), 0);
    assert_int_equal(position(&b, 465000000, -1810000000, 1000, 10, T0), 0);
    assert_int_equal(position(&b, 465000000, 66000000, 60000000, 10, T0), 0);
    assert_int_equal(position(&b, 0, 0, 1000, 10, T0), 0);
    assert_int_equal(b.st.bad[FLOCK_BRIDGE_STATUS_T_BAD_RANGE], 4);
    assert_int_equal(bridge_take_state(&b, &s), 0); /* none forwarded */
    assert_int_equal(b.tm.pos_us, -1);
    attitude(&b, NAN, 0.0f, T0);
    attitude(&b, 0.0f, INFINITY, T0);
    attitude(&b, 4.0f, 0.0f, T0);
    mavlink_msg_vfr_hud_pack_status(1, 1, &g_ap_tx, &m, NAN, 18, 0, 50, 400, 0);
    feed_msg(&b, &m, T0);
    mavlink_msg_vfr_hud_pack_status(1, 1, &g_ap_tx, &m, -3.0f, 18, 0, 50, 400, 0);
    feed_msg(&b, &m, T0);
    mavlink_msg_nav_controller_output_pack_status(1, 1, &g_ap_tx, &m, NAN, 0, 0, 0, 0, 0, 0, 0);
    feed_msg(&b, &m, T0);
    assert_int_equal(b.st.bad[FLOCK_BRIDGE_STATUS_T_BAD_NONFINITE], 4);
    assert_int_equal(b.st.bad[FLOCK_BRIDGE_STATUS_T_BAD_RANGE], 6);
    assert_int_equal(b.tm.att_us, -1);
    assert_int_equal(b.tm.hud_us, -1);
    assert_int_equal(b.tm.nav_us, -1);
    assert_int_equal(b.st.n_rx_bad, 5 + 1 + 1 + 2 + 4 + 4 + 2);
}

static void test_bad_commands(void **state)
{
    bridge_t b;
    flock_roll_command_t c;
    uint8_t buf[512];
    int n;
    (void)state;
    setup_bridge(&b, 0);
    memset(&c, 0, sizeof c);
    c.aircraft_id = 4; /* not ours */
    c.mode = FLOCK_ROLL_COMMAND_T_MODE_FLOCK;
    n = flock_roll_command_t_encode(buf, 0, (int)sizeof buf, &c);
    assert_int_equal(bridge_on_command(&b, buf, (size_t)n, T0), 0);
    c.aircraft_id = 3;
    c.roll_cmd_rad = NAN;
    n = flock_roll_command_t_encode(buf, 0, (int)sizeof buf, &c);
    assert_int_equal(bridge_on_command(&b, buf, (size_t)n, T0), 0);
    assert_int_equal(bridge_on_command(&b, buf, 7, T0), 0);
    assert_int_equal(b.st.bad[FLOCK_BRIDGE_STATUS_T_BAD_COMMAND], 3);
    assert_int_equal(b.have_cmd, 0);
}

/* The autopilot's clock (docs/mavlink.md, "Time"): SYSTEM_TIME is the time; a TIMESYNC request
 * is answered at the end of the next tick, after everything that tick sent, with ts1 mirrored
 * and tc1 the bridge's time; an answer (tc1 set) is no request. */
static void timesync(bridge_t *b, int64_t tc1, int64_t ts1, int64_t now)
{
    mavlink_message_t m;
    mavlink_msg_timesync_pack_status(1, 1, &g_ap_tx, &m, tc1, ts1);
    feed_msg(b, &m, now);
}

/* The last frame the bridge wants to send (then cleared); -1 none. */
static int last_frame(bridge_t *b, mavlink_timesync_t *sync, int *n_frames)
{
    mavlink_message_t rx, msg;
    mavlink_status_t rs, st;
    size_t len = 0, i;
    const uint8_t *p = bridge_out(b, &len);
    int last = -1;
    memset(&rx, 0, sizeof rx);
    memset(&rs, 0, sizeof rs);
    *n_frames = 0;
    for (i = 0; i < len; i++) {
        if (mavlink_frame_char_buffer(&rx, &rs, p[i], &msg, &st) == MAVLINK_FRAMING_OK) {
            last = (int)msg.msgid;
            ++*n_frames;
            if (last == MAVLINK_MSG_ID_TIMESYNC) {
                mavlink_msg_timesync_decode(&msg, sync);
            }
        }
    }
    bridge_out_clear(b);
    return last;
}

static void test_autopilot_clock_and_timesync(void **state)
{
    bridge_t b;
    mavlink_message_t m;
    mavlink_timesync_t sync;
    int64_t now = T0;
    int n;
    (void)state;
    setup_bridge(&b, 0);
    assert_int_equal(bridge_autopilot_time_us(&b), 0);
    mavlink_msg_system_time_pack_status(1, 1, &g_ap_tx, &m, (uint64_t)(T0 + 20000), 20);
    assert_int_equal(feed_msg(&b, &m, now), 1);
    assert_true(bridge_autopilot_time_us(&b) == T0 + 20000);
    mavlink_msg_system_time_pack_status(1, 1, &g_ap_tx, &m, (uint64_t)INT64_MAX, 20);
    assert_int_equal(feed_msg(&b, &m, now), 0); /* out of range: refused, the clock kept */
    assert_true(bridge_autopilot_time_us(&b) == T0 + 20000);
    to_commanding(&b, &now, 0.2f);
    drain(&b);
    timesync(&b, 0, 987654321, now);
    assert_int_equal(bridge_sync_pending(&b), 1);
    now += 300000; /* a tick that sends a roll target: the answer comes after it */
    bridge_tick(&b, now);
    assert_int_equal(last_frame(&b, &sync, &n), MAVLINK_MSG_ID_TIMESYNC);
    assert_true(n >= 2);
    assert_true(sync.ts1 == 987654321 && sync.tc1 == now * 1000);
    assert_int_equal(bridge_sync_pending(&b), 0);
    bridge_tick(&b, now + 1000); /* answered once */
    assert_true(last_frame(&b, &sync, &n) != MAVLINK_MSG_ID_TIMESYNC);
    timesync(&b, 5, 987654321, now); /* somebody's answer, not a request */
    assert_int_equal(bridge_sync_pending(&b), 0);
}

static void test_modes_and_config(void **state)
{
    bridge_config_t cfg;
    bridge_t b;
    (void)state;
    assert_int_equal(bridge_parse_mode("GUIDED"), 15);
    assert_int_equal(bridge_parse_mode("LOITER"), 12);
    assert_int_equal(bridge_parse_mode("7"), 7);
    assert_int_equal(bridge_parse_mode("BOGUS"), -1);
    bridge_config_default(&cfg);
    cfg.attitude_period_us = 600000; /* slower than 2 Hz: refused */
    assert_int_equal(bridge_init(&b, &cfg, T0), -1);
}

/* Replies go where the autopilot's HEARTBEATs come from: the core says which datagram held one. */
static void test_reply_address_from_autopilot_heartbeat(void **state)
{
    bridge_t b;
    mavlink_message_t m;
    mavlink_status_t gcs;
    (void)state;
    setup_bridge(&b, 0);
    memset(&gcs, 0, sizeof gcs);
    mavlink_msg_heartbeat_pack_status(255, 190, &gcs, &m, MAV_TYPE_GCS, MAV_AUTOPILOT_INVALID, 0, 0, MAV_STATE_ACTIVE);
    feed_msg(&b, &m, T0); /* a ground station speaks first */
    assert_int_equal(bridge_feed_from_autopilot(&b), 0);
    attitude(&b, 0.1f, 0.0f, T0); /* the autopilot's telemetry alone does not set the address */
    assert_int_equal(bridge_feed_from_autopilot(&b), 0);
    hb_only(&b, BRIDGE_PLANE_LOITER, 1, T0);
    assert_int_equal(bridge_feed_from_autopilot(&b), 1);
    mavlink_msg_heartbeat_pack_status(1, 1, &g_ap_tx, &m, MAV_TYPE_FIXED_WING, MAV_AUTOPILOT_INVALID, 0, 12, 0);
    feed_msg(&b, &m, T0); /* refused (autopilot INVALID): not an address either */
    assert_int_equal(bridge_feed_from_autopilot(&b), 0);
    bridge_note_peer_change(&b);
    assert_int_equal(b.st.n_peer_changes, 1);
}

/* Heartbeats of ground stations and other aircraft: counted apart, never refusals, never used. */
static void test_foreign_heartbeats(void **state)
{
    bridge_t b;
    mavlink_message_t m;
    mavlink_status_t other;
    int i;
    (void)state;
    setup_bridge(&b, 0);
    memset(&other, 0, sizeof other);
    for (i = 0; i < 5; i++) {
        mavlink_msg_heartbeat_pack_status(255, 190, &other, &m, MAV_TYPE_GCS, MAV_AUTOPILOT_INVALID, 0, 0, 0);
        assert_int_equal(feed_msg(&b, &m, T0 + i * S), 0);
        mavlink_msg_heartbeat_pack_status(2, 1, &other, &m, MAV_TYPE_FIXED_WING, MAV_AUTOPILOT_ARDUPILOTMEGA, 0x81,
                                          BRIDGE_PLANE_GUIDED, 0);
        assert_int_equal(feed_msg(&b, &m, T0 + i * S), 0);
    }
    assert_int_equal(b.st.n_gcs_heartbeats, 5);
    assert_int_equal(b.st.n_other_heartbeats, 5);
    assert_int_equal(b.st.n_rx_bad, 0);
    assert_int_equal(b.tm.mode, -1); /* another aircraft's GUIDED is not ours */
    assert_int_equal(b.tm.hb_us, -1);
}

/* VFR_HUD airspeed 0 (no sensor, no estimate) or an unhealthy airspeed sensor: no AIRSPEED. */
static void test_airspeed_zero_or_unhealthy_missing(void **state)
{
    bridge_t b;
    flock_aircraft_state_t s;
    mavlink_message_t m;
    (void)state;
    setup_bridge(&b, 0);
    attitude(&b, 0.0f, 0.0f, T0);
    mavlink_msg_vfr_hud_pack_status(1, 1, &g_ap_tx, &m, 0.0f, 18, 0, 50, 450, 0);
    assert_int_equal(feed_msg(&b, &m, T0), 1); /* not bad input, */
    position(&b, 465000000, 66000000, 450000, 10, T0);
    assert_int_equal(bridge_take_state(&b, &s), 1); /* the state is published, */
    assert_int_equal(s.valid & FLOCK_AIRCRAFT_STATE_T_VALID_AIRSPEED, 0); /* without airspeed */
    mavlink_msg_vfr_hud_pack_status(1, 1, &g_ap_tx, &m, 17.0f, 18, 0, 50, 450, 0);
    feed_msg(&b, &m, T0 + 10000);
    position(&b, 465000000, 66000000, 450000, 20, T0 + 20000);
    bridge_take_state(&b, &s);
    assert_int_equal(s.valid & FLOCK_AIRCRAFT_STATE_T_VALID_AIRSPEED, FLOCK_AIRCRAFT_STATE_T_VALID_AIRSPEED);
    sys_status(&b, 0, 0, T0 + 30000); /* the sensor turns unhealthy: the estimate is not trusted */
    feed_msg(&b, &m, T0 + 40000);
    position(&b, 465000000, 66000000, 450000, 30, T0 + 50000);
    bridge_take_state(&b, &s);
    assert_int_equal(s.valid & FLOCK_AIRCRAFT_STATE_T_VALID_AIRSPEED, 0);
}

static int count_interval_rounds(bridge_t *b, int mode, int with_nav)
{
    int i, rounds = 0;
    mavlink_message_t m;
    for (i = 0; i < 200; i++) { /* 20 s, every stream but NAV_CONTROLLER_OUTPUT fresh */
        const int64_t now = T0 + i * 100000;
        if (i % 10 == 0) {
            hb(b, mode, 1, now);
        }
        attitude(b, 0.0f, 0.0f, now);
        position(b, 465000000, 66000000, 450000, (uint32_t)(i * 100), now);
        mavlink_msg_vfr_hud_pack_status(1, 1, &g_ap_tx, &m, 18.0f, 18, 0, 50, 450, 0);
        feed_msg(b, &m, now);
        if (with_nav) {
            nav_roll(b, 0.0f, now);
        }
        bridge_tick(b, now);
        rounds += drain(b).n_interval > 0;
    }
    return rounds;
}

/* MANUAL has no NAV_CONTROLLER_OUTPUT (ArduPlane): not asked for again and again. */
static void test_manual_nav_not_rerequested(void **state)
{
    bridge_t b;
    (void)state;
    setup_bridge(&b, 0);
    assert_int_equal(count_interval_rounds(&b, BRIDGE_PLANE_MANUAL, 0), 0); /* all that ArduPlane sends came */
    setup_bridge(&b, 0);
    assert_int_equal(count_interval_rounds(&b, BRIDGE_PLANE_FBWA, 0), 4); /* missing in FBWA: every 5 s */
    setup_bridge(&b, 0);
    assert_int_equal(count_interval_rounds(&b, BRIDGE_PLANE_FBWA, 1), 0);
}

static void fence_status(bridge_t *b, int breach, int64_t now)
{
    mavlink_message_t m;
    mavlink_msg_fence_status_pack_status(1, 1, &g_ap_tx, &m, (uint8_t)breach, 1, breach ? FENCE_BREACH_BOUNDARY : 0,
                                         0, 0);
    feed_msg(b, &m, now);
}

/* A breach in GUIDED (ArduPlane stays in GUIDED and keeps the forced roll): stop at once, send
 * nothing, not resume by itself; the pilot leaving GUIDED after the breach cleared, then
 * selecting it again, resumes. */
static void test_fence_breach_in_guided(void **state)
{
    bridge_t b;
    int64_t now = T0;
    outmsgs_t o;
    int i;
    (void)state;
    setup_bridge(&b, 0);
    to_commanding(&b, &now, 0.3f);
    drain(&b);
    now += 100000;
    fence_status(&b, 1, now);
    bridge_tick(&b, now);
    o = drain(&b);
    assert_int_equal(o.n_att, 0); /* not even wings level: the fence's return flies */
    assert_int_equal(b.st.state, FLOCK_BRIDGE_STATUS_T_STATE_HELD);
    assert_int_equal(b.st.hold, FLOCK_BRIDGE_STATUS_T_HOLD_FENCE);
    assert_string_equal(o.last_text, "flock: HELD (fence breach)");
    fence_status(&b, 0, now + S); /* back inside: still held, still GUIDED */
    for (i = 1; i <= 50; i++) {
        now += 100000;
        if (i % 10 == 0) {
            hb(&b, BRIDGE_PLANE_GUIDED, 1, now);
        }
        command(&b, FLOCK_ROLL_COMMAND_T_MODE_FLOCK, 0.3f, now);
        bridge_tick(&b, now);
        assert_int_equal(drain(&b).n_att, 0);
    }
    assert_int_equal(b.st.state, FLOCK_BRIDGE_STATUS_T_STATE_HELD);
    now += 100000;
    hb(&b, BRIDGE_PLANE_LOITER, 1, now); /* the pilot's documented action: out of GUIDED ... */
    bridge_tick(&b, now);
    assert_int_equal(b.st.state, FLOCK_BRIDGE_STATUS_T_STATE_STANDBY);
    assert_int_equal(b.st.reason, FLOCK_BRIDGE_STATUS_T_REASON_HOLD_CLEARED);
    assert_int_equal(b.st.hold, FLOCK_BRIDGE_STATUS_T_HOLD_NONE);
    now += S;
    hb(&b, BRIDGE_PLANE_GUIDED, 1, now); /* ... and into it again */
    command(&b, FLOCK_ROLL_COMMAND_T_MODE_FLOCK, 0.3f, now);
    bridge_tick(&b, now);
    assert_int_equal(drain(&b).n_att, 1);
    assert_int_equal(b.st.state, FLOCK_BRIDGE_STATUS_T_STATE_COMMANDING);
}

/* FENCE_ACTION Guided from another mode: the breach itself selects GUIDED. GUIDED is not taken as
 * the pilot's until a fence report after it says no breach; the SYS_STATUS geofence bit holds. */
static void test_fence_breach_into_guided(void **state)
{
    bridge_t b;
    int64_t now = T0;
    (void)state;
    setup_bridge(&b, 0);
    hb(&b, BRIDGE_PLANE_LOITER, 1, now);
    command(&b, FLOCK_ROLL_COMMAND_T_MODE_FLOCK, 0.3f, now);
    bridge_tick(&b, now);
    drain(&b);
    now += 200000;
    hb_only(&b, BRIDGE_PLANE_GUIDED, 1, now); /* the breach's GUIDED, its SYS_STATUS not here yet */
    command(&b, FLOCK_ROLL_COMMAND_T_MODE_FLOCK, 0.3f, now);
    bridge_tick(&b, now);
    assert_int_equal(drain(&b).n_att, 0);
    assert_int_equal(b.st.state, FLOCK_BRIDGE_STATUS_T_STATE_RELEASED);
    assert_int_equal(b.st.reason, FLOCK_BRIDGE_STATUS_T_REASON_FENCE_UNKNOWN);
    now += 100000;
    sys_status(&b, 1, 1, now);
    bridge_tick(&b, now);
    assert_int_equal(drain(&b).n_att, 0);
    assert_int_equal(b.st.state, FLOCK_BRIDGE_STATUS_T_STATE_HELD);
    assert_int_equal(b.st.fence_breach, 1);
    now += 100000;
    sys_status(&b, 0, 1, now); /* cleared, but GUIDED was the fence's: still held */
    bridge_tick(&b, now);
    assert_int_equal(b.st.state, FLOCK_BRIDGE_STATUS_T_STATE_HELD);
}

/* A report-only fence (FENCE_ACTION 0): ArduPilot's geofence bit is present, not enabled, and
 * unhealthy while breached (AC_Fence::sys_status_failed()). A breach holds flock as well. */
static void test_fence_report_only_breach(void **state)
{
    bridge_t b;
    int64_t now = T0;
    mavlink_message_t m;
    (void)state;
    setup_bridge(&b, 0);
    to_commanding(&b, &now, 0.3f);
    drain(&b);
    mavlink_msg_sys_status_pack_status(1, 1, &g_ap_tx, &m, MAV_SYS_STATUS_GEOFENCE, 0, 0, 500, 12000, -1, -1, 0, 0, 0,
                                       0, 0, 0, 0, 0, 0);
    feed_msg(&b, &m, now + 100000);
    bridge_tick(&b, now + 100000);
    assert_int_equal(drain(&b).n_att, 0);
    assert_int_equal(b.st.state, FLOCK_BRIDGE_STATUS_T_STATE_HELD);
}

/* ADS-B avoidance (AVOID_ADSB), then AVD_F_RCVRY = 1 resuming GUIDED: held, not resumed. */
static void test_avoidance_holds(void **state)
{
    bridge_t b;
    int64_t now = T0;
    outmsgs_t o;
    (void)state;
    setup_bridge(&b, 0);
    to_commanding(&b, &now, 0.3f);
    drain(&b);
    now += 100000;
    hb(&b, BRIDGE_PLANE_AVOID_ADSB, 1, now);
    bridge_tick(&b, now);
    o = drain(&b);
    assert_int_equal(o.n_att, 0);
    assert_string_equal(o.last_text, "flock: HELD (avoidance)");
    now += 3 * S;
    hb(&b, BRIDGE_PLANE_GUIDED, 1, now); /* avoidance over: the previous mode resumed */
    command(&b, FLOCK_ROLL_COMMAND_T_MODE_FLOCK, 0.3f, now);
    bridge_tick(&b, now);
    assert_int_equal(drain(&b).n_att, 0);
    assert_int_equal(b.st.state, FLOCK_BRIDGE_STATUS_T_STATE_HELD);
    now += S;
    hb(&b, BRIDGE_PLANE_FBWA, 1, now);
    bridge_tick(&b, now);
    assert_int_equal(b.st.reason, FLOCK_BRIDGE_STATUS_T_REASON_HOLD_CLEARED);
    now += S;
    hb(&b, BRIDGE_PLANE_GUIDED, 1, now);
    command(&b, FLOCK_ROLL_COMMAND_T_MODE_FLOCK, 0.3f, now);
    bridge_tick(&b, now);
    assert_int_equal(b.st.state, FLOCK_BRIDGE_STATUS_T_STATE_COMMANDING);
}

/* Link-up against an autopilot of release major.minor: the names asked for. */
static outmsgs_t preflight_requests(bridge_t *b, int major, int minor)
{
    outmsgs_t o;
    hb_only(b, BRIDGE_PLANE_LOITER, 1, T0);
    bridge_tick(b, T0);
    o = drain(b);
    assert_int_equal(o.n_version_req, 1);
    assert_int_equal(o.n_param_req, 0);
    assert_int_equal(b->st.preflight, FLOCK_BRIDGE_STATUS_T_PREFLIGHT_PENDING);
    version(b, major, minor, 1, T0 + 10000);
    bridge_tick(b, T0 + 20000);
    return drain(b);
}

static void test_preflight_names_by_release(void **state)
{
    bridge_t b;
    outmsgs_t o;
    (void)state;
    setup_unchecked(&b, 0, 0);
    o = preflight_requests(&b, 4, 4);
    assert_non_null(strstr(o.param_names, "LIM_ROLL_CD "));
    assert_non_null(strstr(o.param_names, "ARSPD_FBW_MIN "));
    assert_non_null(strstr(o.param_names, "TRIM_ARSPD_CM "));
    assert_non_null(strstr(o.param_names, "SYSID_THISMAV "));
    assert_null(strstr(o.param_names, "ROLL_LIMIT_DEG"));
    assert_null(strstr(o.param_names, "GUIDED_TIMEOUT"));
    setup_unchecked(&b, 0, 0);
    o = preflight_requests(&b, 4, 5);
    assert_non_null(strstr(o.param_names, "ROLL_LIMIT_DEG "));
    assert_non_null(strstr(o.param_names, "AIRSPEED_MIN "));
    assert_non_null(strstr(o.param_names, "AIRSPEED_CRUISE "));
    assert_non_null(strstr(o.param_names, "SYSID_THISMAV "));
    assert_null(strstr(o.param_names, "LIM_ROLL_CD"));
    assert_null(strstr(o.param_names, "GUIDED_TIMEOUT"));
    assert_null(strstr(o.param_names, "MAV_SYSID"));
    assert_non_null(strstr(o.param_names, "STICK_MIXING "));
    assert_non_null(strstr(o.param_names, "FENCE_ACTION "));
    assert_null(strstr(o.param_names, "AIRSPEED_STALL"));
    assert_int_equal(o.n_param_req, 11);
    setup_unchecked(&b, 0, 0);
    o = preflight_requests(&b, 4, 7);
    assert_non_null(strstr(o.param_names, "GUIDED_TIMEOUT "));
    assert_non_null(strstr(o.param_names, "MAV_SYSID "));
    assert_non_null(strstr(o.param_names, "AIRSPEED_STALL "));
    assert_null(strstr(o.param_names, "SYSID_THISMAV"));
}

/* Answers to a 4.6 (or 4.7 with its names) link-up; returns the verdict's STATUSTEXTs. */
static outmsgs_t answer_preflight(bridge_t *b, int minor, const char *name, float value)
{
    int i;
    outmsgs_t o;
    preflight_requests(b, 4, minor);
    safe_params(b, T0 + 30000);
    if (minor >= 7) {
        param(b, "MAV_SYSID", 1, T0 + 30000);
        param(b, "GUIDED_TIMEOUT", 3, T0 + 30000);
    }
    if (name) {
        param(b, name, value, T0 + 30000);
    }
    memset(&o, 0, sizeof o);
    for (i = 1; i <= 5; i++) { /* the unanswered (MAV_SYSID on 4.6 is not asked) do not block */
        outmsgs_t d;
        hb(b, BRIDGE_PLANE_GUIDED, 1, T0 + i * S);
        bridge_tick(b, T0 + i * S);
        d = drain(b);
        o.n_text += d.n_text;
        strncat(o.texts, d.texts, sizeof o.texts - strlen(o.texts) - 1);
    }
    return o;
}

static void expect_finding(int minor, const char *name, float value, int32_t check, const char *text)
{
    bridge_t b;
    outmsgs_t o;
    setup_unchecked(&b, 1, 0);
    o = answer_preflight(&b, minor, name, value);
    assert_int_equal(b.st.findings, check);
    assert_int_equal(b.st.preflight, check ? FLOCK_BRIDGE_STATUS_T_PREFLIGHT_REFUSED : FLOCK_BRIDGE_STATUS_T_PREFLIGHT_PASSED);
    if (text) {
        assert_non_null(strstr(o.texts, text));
    }
}

static void test_preflight_findings(void **state)
{
    (void)state;
    expect_finding(6, NULL, 0, 0, NULL);
    expect_finding(6, "FENCE_ACTION", 6, FLOCK_BRIDGE_STATUS_T_CHECK_FENCE, "flock: FENCE_ACTION=6: a breach flies GUIDED");
    expect_finding(6, "FENCE_ACTION", 7, FLOCK_BRIDGE_STATUS_T_CHECK_FENCE, NULL);
    /* AIRSPEED_MIN 17 at cruise 18: acos((17/18)^2) = 26.9 deg < 30 */
    expect_finding(6, "AIRSPEED_MIN", 17, FLOCK_BRIDGE_STATUS_T_CHECK_STALL, "flock: STALL_PREVENTION bank 26.9 < 30 deg");
    expect_finding(6, "AIRSPEED_MIN", 16, 0, NULL); /* 37.8 deg */
    expect_finding(6, "AIRSPEED_MIN", 17.9f, FLOCK_BRIDGE_STATUS_T_CHECK_STALL, "bank 25.0 < 30"); /* the floor */
    expect_finding(6, "STICK_MIXING", 1, FLOCK_BRIDGE_STATUS_T_CHECK_STICK_MIXING, "flock: STICK_MIXING=1");
    expect_finding(6, "THROTTLE_NUDGE", 1, FLOCK_BRIDGE_STATUS_T_CHECK_THROTTLE_NUDGE, "THROTTLE_NUDGE=1");
    expect_finding(6, "ROLL_LIMIT_DEG", 25, FLOCK_BRIDGE_STATUS_T_CHECK_ROLL_LIMIT, "flock: roll limit 25.0 < 30 deg");
    expect_finding(6, "FLTMODE_GCSBLOCK", 8192, FLOCK_BRIDGE_STATUS_T_CHECK_GCSBLOCK, "FLTMODE_GCSBLOCK=8192");
    expect_finding(6, "FLTMODE_GCSBLOCK", 4096, 0, NULL); /* AVOID_ADSB blocked, GUIDED not */
    expect_finding(6, "AVD_ENABLE", 1, FLOCK_BRIDGE_STATUS_T_CHECK_AVOID_RECOVERY, "AVD_F_RCVRY=1");
    expect_finding(6, "SYSID_THISMAV", 2, FLOCK_BRIDGE_STATUS_T_CHECK_SYSID, "sysid param 2 != --ap-sysid 1");
    expect_finding(7, NULL, 0, 0, NULL);
    expect_finding(7, "GUIDED_TIMEOUT", 0, FLOCK_BRIDGE_STATUS_T_CHECK_GUIDED_TIMEOUT, "GUIDED_TIMEOUT=0.0");
    expect_finding(7, "MAV_SYSID", 3, FLOCK_BRIDGE_STATUS_T_CHECK_SYSID, NULL);
    /* 4.7: no 25 deg floor assumed (FLIGHT_OPTIONS bit 16 can lower it): acos((17.9/18)^2) = 8.5 deg */
    expect_finding(7, "AIRSPEED_MIN", 17.9f, FLOCK_BRIDGE_STATUS_T_CHECK_STALL, "bank 8.5 < 30");
}

/* 4.7 limits the bank by AIRSPEED_STALL when it is set; 4.5 and 4.6 by AIRSPEED_MIN alone (the
 * bridge does not ask them for AIRSPEED_STALL, and ignores it if it comes). */
static void test_preflight_stall_speed_by_release(void **state)
{
    static const struct { int minor; float stall; int32_t want; } cases[] = {
        {7, 12.0f, 0},                                  /* acos((12/18)^2) = 63.6 deg */
        {7, 0.0f, FLOCK_BRIDGE_STATUS_T_CHECK_STALL},   /* unset: AIRSPEED_MIN 17, 26.9 deg */
        {6, 12.0f, FLOCK_BRIDGE_STATUS_T_CHECK_STALL},  /* 4.6: AIRSPEED_MIN 17 */
    };
    size_t i;
    (void)state;
    for (i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        bridge_t b;
        setup_unchecked(&b, 0, 0);
        answer_preflight(&b, cases[i].minor, "AIRSPEED_MIN", 17.0f);
        param(&b, "AIRSPEED_STALL", cases[i].stall, T0 + 6 * S); /* judged again on arrival */
        assert_int_equal(b.st.findings, cases[i].want);
    }
}

/* Refused: no roll is sent in GUIDED until the value is fixed (PARAM_VALUE after a set) or its
 * risk accepted by name. */
static void test_preflight_refuses_until_fixed_or_accepted(void **state)
{
    bridge_t b;
    int64_t now = T0 + 6 * S;
    outmsgs_t o;
    char report[2048];
    (void)state;
    setup_unchecked(&b, 0, 0);
    answer_preflight(&b, 6, "STICK_MIXING", 1);
    command(&b, FLOCK_ROLL_COMMAND_T_MODE_FLOCK, 0.3f, now);
    hb(&b, BRIDGE_PLANE_GUIDED, 1, now);
    bridge_tick(&b, now);
    o = drain(&b);
    assert_int_equal(o.n_att, 0);
    assert_int_equal(b.st.state, FLOCK_BRIDGE_STATUS_T_STATE_CHECKING);
    assert_int_equal(b.st.reason, FLOCK_BRIDGE_STATUS_T_REASON_PREFLIGHT_FAILED);
    bridge_preflight_report(&b, report, sizeof report);
    assert_non_null(strstr(report, "pre-flight check: REFUSED; firmware 4.6.1"));
    assert_non_null(strstr(report, "UNSAFE: STICK_MIXING=1 adds stick roll (--accept-risk stick-mixing)"));
    param(&b, "STICK_MIXING", 0, now + 100000); /* the pilot sets it from the ground station */
    command(&b, FLOCK_ROLL_COMMAND_T_MODE_FLOCK, 0.3f, now + 100000);
    bridge_tick(&b, now + 100000);
    o = drain(&b);
    assert_non_null(strstr(o.texts, "flock: pre-flight stick-mixing fixed"));
    assert_int_equal(o.n_att, 1);
    assert_int_equal(b.st.preflight, FLOCK_BRIDGE_STATUS_T_PREFLIGHT_PASSED);
    /* accepted by name: commands, the finding still reported */
    setup_unchecked(&b, 0, FLOCK_BRIDGE_STATUS_T_CHECK_STICK_MIXING);
    answer_preflight(&b, 6, "STICK_MIXING", 1);
    command(&b, FLOCK_ROLL_COMMAND_T_MODE_FLOCK, 0.3f, now);
    stamp(&b, now);
    bridge_tick(&b, now);
    assert_int_equal(drain(&b).n_att, 1);
    assert_int_equal(b.st.preflight, FLOCK_BRIDGE_STATUS_T_PREFLIGHT_ACCEPTED);
    assert_int_equal(b.st.findings, FLOCK_BRIDGE_STATUS_T_CHECK_STICK_MIXING);
    /* another risk accepted does not cover this one */
    setup_unchecked(&b, 0, FLOCK_BRIDGE_STATUS_T_CHECK_STALL);
    answer_preflight(&b, 6, "STICK_MIXING", 1);
    assert_int_equal(b.st.preflight, FLOCK_BRIDGE_STATUS_T_PREFLIGHT_REFUSED);
}

/* No AUTOPILOT_VERSION and no parameters: refused, each missing required parameter named. */
static void test_preflight_no_answers(void **state)
{
    bridge_t b;
    int i, nver = 0;
    (void)state;
    setup_unchecked(&b, 0, 0);
    for (i = 0; i <= 80; i++) {
        const int64_t now = T0 + i * 100000;
        if (i % 10 == 0) {
            hb_only(&b, BRIDGE_PLANE_LOITER, 1, now);
        }
        bridge_tick(&b, now);
        nver += drain(&b).n_version_req;
    }
    assert_int_equal(nver, 3);
    assert_int_equal(b.st.preflight, FLOCK_BRIDGE_STATUS_T_PREFLIGHT_REFUSED);
    assert_true(b.st.findings & FLOCK_BRIDGE_STATUS_T_CHECK_VERSION);
    assert_true(b.st.findings & FLOCK_BRIDGE_STATUS_T_CHECK_STICK_MIXING);
    assert_string_equal(b.finding[3], "flock: STICK_MIXING not read");
}

static void test_parse_risks(void **state)
{
    int32_t m = 0;
    (void)state;
    assert_int_equal(bridge_parse_risks("stall,stick-mixing", &m), 0);
    assert_int_equal(m, FLOCK_BRIDGE_STATUS_T_CHECK_STALL | FLOCK_BRIDGE_STATUS_T_CHECK_STICK_MIXING);
    assert_int_equal(bridge_parse_risks("stall,all", &m), -1);
    assert_int_equal(bridge_parse_risks("stal", &m), -1);
    assert_int_equal(bridge_parse_risks("version,fence,stall,stick-mixing,throttle-nudge,guided-timeout,roll-limit,"
                                        "gcsblock,avoid-recovery,sysid", &m), 0);
    assert_int_equal(m, (1 << BRIDGE_N_CHECKS) - 1);
}

/* COMMANDING only while nav_roll follows: a clipped roll (stall prevention, stick mixing) is
 * MISMATCH with its reason, the roll still sent; matching again is COMMANDING again. */
static void test_nav_roll_tracking(void **state)
{
    bridge_t b;
    int64_t now = T0;
    int i, n_att = 0;
    outmsgs_t o;
    (void)state;
    setup_bridge(&b, 0);
    to_commanding(&b, &now, 0.5236f); /* 30 deg */
    drain(&b);
    for (i = 1; i <= 20; i++) { /* 2 s of nav_roll 26.9 deg */
        now = T0 + i * 100000;
        command(&b, FLOCK_ROLL_COMMAND_T_MODE_FLOCK, 0.5236f, now);
        nav_roll(&b, 26.9f * PI_F / 180.0f, now);
        stamp(&b, now);
        if (i % 10 == 0) {
            hb_only(&b, BRIDGE_PLANE_GUIDED, 1, now);
            sys_status(&b, 0, 1, now);
        }
        bridge_tick(&b, now);
        o = drain(&b);
        n_att += o.n_att;
        if (i <= 15) {
            assert_int_equal(b.st.state, FLOCK_BRIDGE_STATUS_T_STATE_COMMANDING); /* within 1.5 s */
        }
    }
    assert_int_equal(b.st.state, FLOCK_BRIDGE_STATUS_T_STATE_MISMATCH);
    assert_int_equal(b.st.reason, FLOCK_BRIDGE_STATUS_T_REASON_NAV_ROLL_MISMATCH);
    assert_int_equal(b.st.commanding, 1);
    assert_true(n_att >= 6); /* still forcing, every 300 ms on this 100 ms tick */
    now += 100000;
    nav_roll(&b, 0.5236f + 0.03f, now); /* within the 2 deg tolerance */
    stamp(&b, now);
    bridge_tick(&b, now);
    o = drain(&b);
    assert_int_equal(b.st.state, FLOCK_BRIDGE_STATUS_T_STATE_COMMANDING);
    assert_string_equal(o.last_text, "flock: COMMANDING (follower ok)");
    for (i = 1; i <= 20; i++) { /* no NAV_CONTROLLER_OUTPUT at all */
        now += 100000;
        command(&b, FLOCK_ROLL_COMMAND_T_MODE_FLOCK, 0.5236f, now);
        stamp(&b, now);
        if (i % 10 == 0) {
            hb_only(&b, BRIDGE_PLANE_GUIDED, 1, now);
        }
        bridge_tick(&b, now);
    }
    assert_int_equal(b.st.state, FLOCK_BRIDGE_STATUS_T_STATE_MISMATCH);
    assert_int_equal(b.st.reason, FLOCK_BRIDGE_STATUS_T_REASON_NO_NAV_ROLL);
}

/* A ground station's COMMAND_LONG to the bridge (sysid 1, compid 191), forwarded by the autopilot. */
static outmsgs_t gcs_command(bridge_t *b, uint8_t from, uint16_t cmd, float p1, int64_t now)
{
    mavlink_message_t m;
    mavlink_status_t tx;
    memset(&tx, 0, sizeof tx);
    mavlink_msg_command_long_pack_status(from, MAV_COMP_ID_MISSIONPLANNER, &tx, &m, b->cfg.sysid, b->cfg.compid, cmd, 0,
                                         p1, 0, 0, 0, 0, 0, 0);
    feed_msg(b, &m, now);
    return drain(b);
}

static void assert_ack(const outmsgs_t *o, uint8_t result, int code, uint8_t to)
{
    assert_int_equal(o->n_ack, 1);
    assert_int_equal(o->ack.result, result);
    assert_int_equal(o->ack.result_param2, code);
    assert_int_equal(o->ack.target_system, to);
    assert_int_equal(o->ack.target_component, MAV_COMP_ID_MISSIONPLANNER);
}

/* After a fence breach in GUIDED: the configured ground station's resume command ends the hold
 * once the breach is over; before, from another ground station or another command, it is
 * refused with its reason and counted, and nothing is sent to the autopilot. */
static void test_gcs_resume_after_fence(void **state)
{
    bridge_t b;
    int64_t now = T0;
    outmsgs_t o;
    (void)state;
    setup_bridge(&b, 0);
    b.cfg.gcs_sysid = 255;
    to_commanding(&b, &now, 0.3f);
    drain(&b);
    now += 100000;
    fence_status(&b, 1, now);
    bridge_tick(&b, now);
    drain(&b);
    assert_int_equal(b.st.state, FLOCK_BRIDGE_STATUS_T_STATE_HELD);
    o = gcs_command(&b, 255, MAV_CMD_DO_PAUSE_CONTINUE, 1.0f, now + 10000);
    assert_ack(&o, MAV_RESULT_TEMPORARILY_REJECTED, FLOCK_BRIDGE_STATUS_T_RESUME_BREACH, 255);
    assert_string_equal(o.last_text, "flock: resume refused (breach not over)");
    assert_int_equal(b.st.n_gcs_refused, 1);
    now += 200000;
    fence_status(&b, 0, now);
    bridge_tick(&b, now);
    o = drain(&b);
    assert_int_equal(b.st.state, FLOCK_BRIDGE_STATUS_T_STATE_HELD);
    assert_int_equal(b.st.reason, FLOCK_BRIDGE_STATUS_T_REASON_BREACH_OVER);
    assert_string_equal(o.last_text, "flock: HELD (breach over, awaiting pilot)");
    o = gcs_command(&b, 254, MAV_CMD_DO_PAUSE_CONTINUE, 1.0f, now); /* not the configured one */
    assert_ack(&o, MAV_RESULT_DENIED, FLOCK_BRIDGE_STATUS_T_RESUME_NOT_GCS, 254);
    assert_int_equal(o.n_text, 0);
    assert_int_equal(b.st.n_gcs_refused, 2);
    assert_int_equal(b.st.bad[FLOCK_BRIDGE_STATUS_T_BAD_SYSID], 0); /* refused, not bad input */
    o = gcs_command(&b, 255, MAV_CMD_DO_PAUSE_CONTINUE, 0.0f, now); /* "pause": not supported */
    assert_ack(&o, MAV_RESULT_UNSUPPORTED, FLOCK_BRIDGE_STATUS_T_RESUME_BAD_CMD, 255);
    assert_string_equal(o.last_text, "flock: resume refused (unsupported)");
    o = gcs_command(&b, 255, MAV_CMD_USER_1, 1.0f, now);
    assert_ack(&o, MAV_RESULT_UNSUPPORTED, FLOCK_BRIDGE_STATUS_T_RESUME_BAD_CMD, 255);
    assert_int_equal(o.n_text, 0); /* the same refusal again within a second: answered, not said */
    now += 100000;
    command(&b, FLOCK_ROLL_COMMAND_T_MODE_FLOCK, 0.3f, now);
    bridge_tick(&b, now);
    assert_int_equal(drain(&b).n_att, 0);
    assert_int_equal(b.st.state, FLOCK_BRIDGE_STATUS_T_STATE_HELD);
    assert_int_equal(b.st.n_gcs_refused, 4);
    assert_int_equal(b.st.n_gcs_resumes, 0);
    {   /* the same as COMMAND_INT (QGroundControl sends some commands so), and one for the autopilot */
        mavlink_message_t m;
        mavlink_status_t tx;
        memset(&tx, 0, sizeof tx);
        mavlink_msg_command_int_pack_status(255, MAV_COMP_ID_MISSIONPLANNER, &tx, &m, b.cfg.sysid, MAV_COMP_ID_AUTOPILOT1,
                                            MAV_FRAME_GLOBAL, MAV_CMD_DO_PAUSE_CONTINUE, 0, 0, 1, 0, 0, 0, 0, 0, 0);
        feed_msg(&b, &m, now + 5000); /* not addressed to the bridge: not obeyed, not answered */
        o = drain(&b);
        assert_int_equal(o.n_ack, 0);
        assert_int_equal(b.st.hold, FLOCK_BRIDGE_STATUS_T_HOLD_FENCE);
        mavlink_msg_command_int_pack_status(255, MAV_COMP_ID_MISSIONPLANNER, &tx, &m, b.cfg.sysid, b.cfg.compid,
                                            MAV_FRAME_GLOBAL, MAV_CMD_DO_PAUSE_CONTINUE, 0, 0, 1, 0, 0, 0, 0, 0, 0);
        feed_msg(&b, &m, now + 10000);
    }
    o = drain(&b);
    assert_ack(&o, MAV_RESULT_ACCEPTED, FLOCK_BRIDGE_STATUS_T_RESUME_ACCEPTED, 255);
    assert_string_equal(o.last_text, "flock: resume by ground station 255 accepted");
    assert_int_equal(o.n_att, 0); /* the rules decide at the next tick */
    assert_int_equal(b.st.hold, FLOCK_BRIDGE_STATUS_T_HOLD_NONE);
    assert_int_equal(b.st.n_gcs_resumes, 1);
    assert_int_equal(b.st.last_resume, FLOCK_BRIDGE_STATUS_T_RESUME_ACCEPTED);
    now += 20000;
    command(&b, FLOCK_ROLL_COMMAND_T_MODE_FLOCK, 0.3f, now);
    bridge_tick(&b, now);
    o = drain(&b);
    assert_int_equal(o.n_att, 1);
    assert_int_equal(b.st.state, FLOCK_BRIDGE_STATUS_T_STATE_COMMANDING);
    assert_int_equal(b.st.prev_state, FLOCK_BRIDGE_STATUS_T_STATE_HELD);
    assert_string_equal(o.last_text, "flock: COMMANDING (follower ok)");
}

/* Every other refusal: no ground station configured, nothing held, avoidance not over, not in
 * GUIDED, disarmed, no link. None of them ends a hold or sends a roll. */
static void test_gcs_resume_refusals(void **state)
{
    bridge_t b;
    int64_t now = T0;
    outmsgs_t o;
    (void)state;
    setup_bridge(&b, 0); /* gcs_sysid 0: no ground station may resume */
    to_commanding(&b, &now, 0.3f);
    drain(&b);
    o = gcs_command(&b, 255, MAV_CMD_DO_PAUSE_CONTINUE, 1.0f, now);
    assert_ack(&o, MAV_RESULT_DENIED, FLOCK_BRIDGE_STATUS_T_RESUME_NOT_GCS, 255);
    b.cfg.gcs_sysid = 255;
    o = gcs_command(&b, 255, MAV_CMD_DO_PAUSE_CONTINUE, 1.0f, now);
    assert_ack(&o, MAV_RESULT_TEMPORARILY_REJECTED, FLOCK_BRIDGE_STATUS_T_RESUME_NOT_HELD, 255);
    assert_string_equal(o.last_text, "flock: resume refused (nothing held)");
    now += 100000;
    hb(&b, BRIDGE_PLANE_AVOID_ADSB, 1, now);
    bridge_tick(&b, now);
    drain(&b);
    o = gcs_command(&b, 255, MAV_CMD_DO_PAUSE_CONTINUE, 1.0f, now);
    assert_ack(&o, MAV_RESULT_TEMPORARILY_REJECTED, FLOCK_BRIDGE_STATUS_T_RESUME_BREACH, 255);
    now += 100000;
    hb(&b, BRIDGE_PLANE_RTL, 1, now); /* the avoidance over, not GUIDED (before the tick clears it) */
    o = gcs_command(&b, 255, MAV_CMD_DO_PAUSE_CONTINUE, 1.0f, now);
    assert_ack(&o, MAV_RESULT_TEMPORARILY_REJECTED, FLOCK_BRIDGE_STATUS_T_RESUME_NOT_GUIDED, 255);
    assert_int_equal(b.st.hold, FLOCK_BRIDGE_STATUS_T_HOLD_AVOIDANCE);
    hb(&b, BRIDGE_PLANE_GUIDED, 0, now); /* GUIDED again, disarmed */
    o = gcs_command(&b, 255, MAV_CMD_DO_PAUSE_CONTINUE, 1.0f, now);
    assert_ack(&o, MAV_RESULT_TEMPORARILY_REJECTED, FLOCK_BRIDGE_STATUS_T_RESUME_NOT_ARMED, 255);
    now += 4 * S; /* no heartbeat for longer than the link timeout */
    o = gcs_command(&b, 255, MAV_CMD_DO_PAUSE_CONTINUE, 1.0f, now);
    assert_ack(&o, MAV_RESULT_TEMPORARILY_REJECTED, FLOCK_BRIDGE_STATUS_T_RESUME_NO_LINK, 255);
    assert_int_equal(b.st.hold, FLOCK_BRIDGE_STATUS_T_HOLD_AVOIDANCE);
    assert_int_equal(b.st.n_gcs_refused, 6);
    assert_int_equal(b.st.n_gcs_resumes, 0);
    assert_int_equal(b.st.last_resume, FLOCK_BRIDGE_STATUS_T_RESUME_NO_LINK);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_roll_only_mask_and_quaternion),
        cmocka_unit_test(test_resent_at_4_hz),
        cmocka_unit_test(test_only_in_guided_and_armed),
        cmocka_unit_test(test_pilot_mode_change_wins_at_once),
        cmocka_unit_test(test_engage_once_from_allowed_modes),
        cmocka_unit_test(test_engage_fails_if_refused),
        cmocka_unit_test(test_cmd_timeout),
        cmocka_unit_test(test_leader_stale),
        cmocka_unit_test(test_no_own_state),
        cmocka_unit_test(test_link_lost),
        cmocka_unit_test(test_heartbeat_rates_and_requests),
        cmocka_unit_test(test_heading_every_quadrant),
        cmocka_unit_test(test_state_frames_valid_and_time),
        cmocka_unit_test(test_autopilot_reboot),
        cmocka_unit_test(test_short_reboot_quiet_telemetry),
        cmocka_unit_test(test_bad_link_input),
        cmocka_unit_test(test_bad_commands),
        cmocka_unit_test(test_autopilot_clock_and_timesync),
        cmocka_unit_test(test_modes_and_config),
        cmocka_unit_test(test_reply_address_from_autopilot_heartbeat),
        cmocka_unit_test(test_foreign_heartbeats),
        cmocka_unit_test(test_airspeed_zero_or_unhealthy_missing),
        cmocka_unit_test(test_manual_nav_not_rerequested),
        cmocka_unit_test(test_fence_breach_in_guided),
        cmocka_unit_test(test_fence_breach_into_guided),
        cmocka_unit_test(test_fence_report_only_breach),
        cmocka_unit_test(test_avoidance_holds),
        cmocka_unit_test(test_preflight_names_by_release),
        cmocka_unit_test(test_preflight_findings),
        cmocka_unit_test(test_preflight_stall_speed_by_release),
        cmocka_unit_test(test_preflight_refuses_until_fixed_or_accepted),
        cmocka_unit_test(test_preflight_no_answers),
        cmocka_unit_test(test_parse_risks),
        cmocka_unit_test(test_nav_roll_tracking),
        cmocka_unit_test(test_gcs_resume_after_fence),
        cmocka_unit_test(test_gcs_resume_refusals),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
