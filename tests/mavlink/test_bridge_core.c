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

#define T0 1700000000000000LL
#define S 1000000LL
#define PI_F 3.14159265f

typedef struct outmsgs {
    int n_att, n_hb, n_text, n_nvf, n_set_mode, n_interval, n_other;
    mavlink_set_attitude_target_t att;
    mavlink_heartbeat_t hb;
    char last_text[51];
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
            break;
        }
        case MAVLINK_MSG_ID_NAMED_VALUE_FLOAT: o.n_nvf++; break;
        case MAVLINK_MSG_ID_COMMAND_LONG: {
            mavlink_command_long_t c;
            mavlink_msg_command_long_decode(&msg, &c);
            if (c.command == MAV_CMD_DO_SET_MODE) {
                o.n_set_mode++;
                assert_int_equal((int)c.param2, BRIDGE_PLANE_GUIDED);
            } else if (c.command == MAV_CMD_SET_MESSAGE_INTERVAL && o.n_interval < 8) {
                o.interval_ids[o.n_interval++] = (int)c.param1;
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

static void hb(bridge_t *b, int mode, int armed, int64_t now)
{
    mavlink_message_t m;
    mavlink_msg_heartbeat_pack_status(1, 1, &g_ap_tx, &m, MAV_TYPE_FIXED_WING, MAV_AUTOPILOT_ARDUPILOTMEGA,
                                      MAV_MODE_FLAG_CUSTOM_MODE_ENABLED | (armed ? MAV_MODE_FLAG_SAFETY_ARMED : 0),
                                      (uint32_t)mode, MAV_STATE_ACTIVE);
    feed_msg(b, &m, now);
}

static void attitude(bridge_t *b, float roll, float yaw, int64_t now)
{
    mavlink_message_t m;
    mavlink_msg_attitude_pack_status(1, 1, &g_ap_tx, &m, (uint32_t)((now - T0) / 1000), roll, 0.02f, yaw, 0, 0, 0);
    feed_msg(b, &m, now);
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
    assert_int_equal(o.n_text, 1);
    assert_string_equal(o.last_text, "flock: COMMANDING (follower ok)");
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
    bridge_tick(&b, now + 3 * S);
    assert_int_equal(b.st.state, FLOCK_BRIDGE_STATUS_T_STATE_COMMANDING);
    drain(&b);
    bridge_tick(&b, now + 3 * S + 100000);
    assert_int_equal(b.st.state, FLOCK_BRIDGE_STATUS_T_STATE_NO_LINK);
    assert_int_equal(drain(&b).n_att, 0);
}

static void test_heartbeat_rates_and_ground_station(void **state)
{
    bridge_t b;
    int i, nhb = 0, nnvf = 0, nint = 0;
    outmsgs_t o;
    (void)state;
    setup_bridge(&b, 0);
    for (i = 0; i < 100; i++) { /* 10 s */
        const int64_t now = T0 + i * 100000;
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
        if (o.n_interval == 4) {
            assert_int_equal(o.interval_ids[0], MAVLINK_MSG_ID_ATTITUDE);
            assert_int_equal(o.interval_ids[1], MAVLINK_MSG_ID_GLOBAL_POSITION_INT);
            assert_int_equal(o.interval_ids[2], MAVLINK_MSG_ID_VFR_HUD);
            assert_int_equal(o.interval_ids[3], MAVLINK_MSG_ID_NAV_CONTROLLER_OUTPUT);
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
    /* reboot of the autopilot: time goes back, the offset is taken anew */
    position(&b, 465000000, 66000000, 450000, 100, now + 3 * S);
    bridge_take_state(&b, &s);
    assert_int_equal(s.utime, now + 3 * S);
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
    /* wrong system id, wrong component */
    mavlink_msg_global_position_int_pack_status(2, 1, &other, &m, 10, 465000000, 66000000, 1000, 0, 0, 0, 0, 0);
    assert_int_equal(feed_msg(&b, &m, T0), 0);
    mavlink_msg_heartbeat_pack_status(1, 190, &other, &m, MAV_TYPE_GCS, MAV_AUTOPILOT_ARDUPILOTMEGA, 0x80, 15, 0);
    assert_int_equal(feed_msg(&b, &m, T0), 0);
    assert_int_equal(b.st.bad[FLOCK_BRIDGE_STATUS_T_BAD_SYSID], 2);
    assert_int_equal(b.tm.mode, -1);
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
        cmocka_unit_test(test_heartbeat_rates_and_ground_station),
        cmocka_unit_test(test_heading_every_quadrant),
        cmocka_unit_test(test_state_frames_valid_and_time),
        cmocka_unit_test(test_bad_link_input),
        cmocka_unit_test(test_bad_commands),
        cmocka_unit_test(test_autopilot_clock_and_timesync),
        cmocka_unit_test(test_modes_and_config),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
