/*
 * fuzz_mavlink.c - libFuzzer target over flock-mavlink's link input (bridge_core: the MAVLink
 * parser, the checks of every message, the rules) with arbitrary timing and follower commands.
 *
 * Input: records [kind:1][time:2][len:2][bytes:len]. kind & 3: 0 a UDP datagram from the
 * autopilot, 1 serial bytes (a stream), 2 FLOCK_CMD bytes, 3 a tick only. time advances the
 * clock in 1 ms units. Invariants after every record: a published state has finite fields and
 * a position; every SET_ATTITUDE_TARGET leaves while the autopilot last reported GUIDED and
 * armed, the pre-flight check passed (a later finding: one wings-level release; after an autopilot
 * reboot: nothing until it passes again), no fence or avoidance hold, a message carrying
 * time_boot_ms within BRIDGE_TELEMETRY_GAP_US (a shorter reboot than the link timeout shows as
 * that gap first; nothing, not even wings level, goes out during it), with the roll-only mask and a
 * finite roll within the limit; no mode request without --engage. The ground station 255 may
 * resume after a hold (the seed does): the roll targets' invariants hold across it.
 *
 * Built by scripts/fuzz.sh; without libFuzzer as fuzz_mavlink_replay (tests/mavlink), which
 * runs the files and folders on its command line, then mutations of a built-in flight.
 */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bridge_core.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static void check(int ok, const char *what)
{
    if (!ok) {
        fprintf(stderr, "fuzz_mavlink: invariant violated: %s\n", what);
        abort();
    }
}

static void check_output(bridge_t *b, int64_t now)
{
    mavlink_message_t rx, msg;
    mavlink_status_t rs, st;
    size_t len = 0, i;
    const uint8_t *p = bridge_out(b, &len);
    memset(&rx, 0, sizeof rx);
    memset(&rs, 0, sizeof rs);
    for (i = 0; i < len; i++) {
        if (mavlink_frame_char_buffer(&rx, &rs, p[i], &msg, &st) != MAVLINK_FRAMING_OK) {
            continue;
        }
        if (msg.msgid == MAVLINK_MSG_ID_SET_ATTITUDE_TARGET) {
            mavlink_set_attitude_target_t a;
            mavlink_msg_set_attitude_target_decode(&msg, &a);
            check(b->tm.mode == BRIDGE_PLANE_GUIDED && b->tm.armed == 1, "roll target only in GUIDED, armed");
            /* a finding that appears later stops commanding with one wings-level target */
            check(b->st.preflight == FLOCK_BRIDGE_STATUS_T_PREFLIGHT_PASSED ||
                      (b->st.preflight == FLOCK_BRIDGE_STATUS_T_PREFLIGHT_REFUSED && a.q[0] == 1.0f && a.q[1] == 0.0f &&
                       a.q[2] == 0.0f && a.q[3] == 0.0f),
                  "roll target only after the pre-flight check (but a wings-level release on a later finding)");
            check(b->st.hold == FLOCK_BRIDGE_STATUS_T_HOLD_NONE && b->st.fence_breach != 1, "no roll target while held");
            check(!bridge_telemetry_quiet(b, now), "no roll target, not even wings level, while the telemetry is quiet");
            check(a.type_mask == BRIDGE_ROLL_ONLY_MASK, "roll-only mask");
            check(isfinite(b->st.roll_cmd_rad) && fabsf(b->st.roll_cmd_rad) <= b->cfg.roll_limit_rad, "roll in limit");
        }
        if (msg.msgid == MAVLINK_MSG_ID_COMMAND_LONG) {
            mavlink_command_long_t c;
            mavlink_msg_command_long_decode(&msg, &c);
            check(c.command != MAV_CMD_DO_SET_MODE, "no mode request without --engage");
        }
    }
    bridge_out_clear(b);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static bridge_t b;
    bridge_config_t cfg;
    int64_t now = 1700000000000000LL;
    size_t pos = 0;
    flock_aircraft_state_t s;
    bridge_config_default(&cfg);
    geo_origin_init(&cfg.origin, 46.5, 6.6, 400.0);
    cfg.gcs_sysid = 255;
    if (bridge_init(&b, &cfg, now) != 0) {
        abort();
    }
    while (pos + 5 <= size) {
        const uint8_t kind = data[pos] & 3u;
        const uint32_t dt = (uint32_t)data[pos + 1] | ((uint32_t)data[pos + 2] << 8);
        size_t len = (size_t)data[pos + 3] | ((size_t)data[pos + 4] << 8);
        const uint8_t *p = data + pos + 5;
        pos += 5;
        if (len > size - pos) {
            len = size - pos;
        }
        pos += len;
        now += (int64_t)dt * 1000;
        if (kind <= 1) {
            bridge_feed(&b, p, len, now, kind == 0);
        } else if (kind == 2) {
            bridge_on_command(&b, p, len, now);
        }
        bridge_tick(&b, now);
        check_output(&b, now);
        if (bridge_take_state(&b, &s)) {
            check((s.valid & FLOCK_AIRCRAFT_STATE_T_VALID_POSITION) && isfinite(s.x_m) && isfinite(s.y_m) &&
                      isfinite(s.altitude_m) && isfinite(s.heading_rad) && isfinite(s.roll_rad) &&
                      isfinite(s.airspeed_mps) && isfinite(s.roll_cmd_rad) && fabs(s.x_m) < 2.0e7 &&
                      fabs(s.y_m) < 2.0e7 && fabsf(s.heading_rad) <= 3.1416f,
                  "published state finite and in range");
        }
    }
    return 0;
}

#ifdef FLOCK_FUZZ_REPLAY
#include <dirent.h>

static void run_file(const char *path)
{
    FILE *fp = fopen(path, "rb");
    uint8_t buf[65536];
    size_t n;
    if (fp == NULL) {
        fprintf(stderr, "fuzz_mavlink_replay: cannot open %s\n", path);
        exit(1);
    }
    n = fread(buf, 1, sizeof buf, fp);
    fclose(fp);
    LLVMFuzzerTestOneInput(buf, n);
}

static size_t put(uint8_t *out, uint8_t kind, uint16_t dt, const void *bytes, size_t len)
{
    out[0] = kind;
    out[1] = (uint8_t)(dt & 0xff);
    out[2] = (uint8_t)(dt >> 8);
    out[3] = (uint8_t)(len & 0xff);
    out[4] = (uint8_t)(len >> 8);
    memcpy(out + 5, bytes, len);
    return 5u + len;
}

/* The pre-flight check's answers (ArduPlane 4.6, safe values) and a fence report. */
static size_t seed_preflight(uint8_t *out, mavlink_status_t *tx)
{
    static const struct { const char *name; float v; } p[] = {
        {"FENCE_ACTION", 1}, {"STALL_PREVENTION", 1}, {"STICK_MIXING", 0}, {"THROTTLE_NUDGE", 0},
        {"ROLL_LIMIT_DEG", 45}, {"AIRSPEED_MIN", 12}, {"AIRSPEED_CRUISE", 18}, {"SYSID_THISMAV", 1}};
    static const uint8_t z8[8] = {0}, z18[18] = {0};
    mavlink_message_t m;
    uint8_t f[MAVLINK_MAX_PACKET_LEN];
    size_t n = 0, i;
    uint16_t l;
    mavlink_msg_heartbeat_pack_status(1, 1, tx, &m, MAV_TYPE_FIXED_WING, MAV_AUTOPILOT_ARDUPILOTMEGA, 0x81, 12, 0);
    l = mavlink_msg_to_send_buffer(f, &m);
    n += put(out + n, 0, 10, f, l);
    mavlink_msg_autopilot_version_pack_status(1, 1, tx, &m, 0, (4u << 24) | (6u << 16), 0, 0, 0, z8, z8, z8, 0, 0, 0, z18);
    l = mavlink_msg_to_send_buffer(f, &m);
    n += put(out + n, 0, 10, f, l);
    for (i = 0; i < sizeof p / sizeof p[0]; i++) {
        char id[16] = {0}; /* the packer copies all 16 bytes */
        memcpy(id, p[i].name, strlen(p[i].name));
        mavlink_msg_param_value_pack_status(1, 1, tx, &m, id, p[i].v, MAV_PARAM_TYPE_REAL32, 300, 0);
        l = mavlink_msg_to_send_buffer(f, &m);
        n += put(out + n, 0, 1, f, l);
    }
    return n;
}

/* A plausible flight: the pre-flight answers, heartbeats in GUIDED with SYS_STATUS, SYSTEM_TIME and a
 * TIMESYNC request with each heartbeat (the autopilot's clock), attitude and position at 10 Hz,
 * commands at 0.5 Hz; a fence breach, over half a second later, when the ground station resumes. */
static size_t seed_input(uint8_t *out, size_t cap)
{
    mavlink_status_t tx;
    size_t n = 0;
    int k;
    memset(&tx, 0, sizeof tx);
    n += seed_preflight(out, &tx);
    for (k = 0; k < 60 && n + 600 < cap; k++) {
        mavlink_message_t m;
        uint8_t f[MAVLINK_MAX_PACKET_LEN];
        uint16_t l;
        if (k % 10 == 0) {
            mavlink_msg_heartbeat_pack_status(1, 1, &tx, &m, MAV_TYPE_FIXED_WING, MAV_AUTOPILOT_ARDUPILOTMEGA, 0x81,
                                              k < 30 ? 15 : 12, MAV_STATE_ACTIVE);
            l = mavlink_msg_to_send_buffer(f, &m);
            n += put(out + n, 0, 0, f, l);
            mavlink_msg_sys_status_pack_status(1, 1, &tx, &m, MAV_SYS_STATUS_GEOFENCE, MAV_SYS_STATUS_GEOFENCE,
                                               k == 20 ? 0 : MAV_SYS_STATUS_GEOFENCE, 0, 0, -1, -1, 0, 0, 0, 0, 0, 0,
                                               0, 0, 0);
            l = mavlink_msg_to_send_buffer(f, &m);
            n += put(out + n, 0, 0, f, l);
            mavlink_msg_system_time_pack_status(1, 1, &tx, &m, 1700000000000000ull + (uint64_t)k * 100000u,
                                                (uint32_t)(k * 100));
            l = mavlink_msg_to_send_buffer(f, &m);
            n += put(out + n, 0, 0, f, l);
            mavlink_msg_timesync_pack_status(1, 1, &tx, &m, 0, (int64_t)k * 100000000);
            l = mavlink_msg_to_send_buffer(f, &m);
            n += put(out + n, 0, 0, f, l);
        }
        if (k == 25) {
            mavlink_status_t gcs;
            memset(&gcs, 0, sizeof gcs);
            mavlink_msg_sys_status_pack_status(1, 1, &tx, &m, MAV_SYS_STATUS_GEOFENCE, MAV_SYS_STATUS_GEOFENCE,
                                               MAV_SYS_STATUS_GEOFENCE, 0, 0, -1, -1, 0, 0, 0, 0, 0, 0, 0, 0, 0);
            l = mavlink_msg_to_send_buffer(f, &m);
            n += put(out + n, 0, 0, f, l);
            mavlink_msg_command_long_pack_status(255, MAV_COMP_ID_MISSIONPLANNER, &gcs, &m, 1, MAV_COMP_ID_ONBOARD_COMPUTER,
                                                 MAV_CMD_DO_PAUSE_CONTINUE, 0, 1, 0, 0, 0, 0, 0, 0);
            l = mavlink_msg_to_send_buffer(f, &m);
            n += put(out + n, 0, 0, f, l);
        }
        mavlink_msg_attitude_pack_status(1, 1, &tx, &m, (uint32_t)(k * 100), 0.2f, 0.0f, 1.0f, 0, 0, 0);
        l = mavlink_msg_to_send_buffer(f, &m);
        n += put(out + n, 1, 50, f, l);
        mavlink_msg_global_position_int_pack_status(1, 1, &tx, &m, (uint32_t)(k * 100), 465000000 + k * 100,
                                                    66000000, 600000, 200000, 0, 0, 0, 0);
        l = mavlink_msg_to_send_buffer(f, &m);
        n += put(out + n, 0, 50, f, l);
        if (k % 20 == 0) {
            flock_roll_command_t c;
            uint8_t cb[512];
            int cl;
            memset(&c, 0, sizeof c);
            c.aircraft_id = 1;
            c.mode = FLOCK_ROLL_COMMAND_T_MODE_FLOCK;
            c.roll_cmd_rad = 0.17f;
            cl = flock_roll_command_t_encode(cb, 0, (int)sizeof cb, &c);
            n += put(out + n, 2, 0, cb, (size_t)cl);
        }
    }
    return n;
}

int main(int argc, char **argv)
{
    static uint8_t seed[32768], mut[32768];
    size_t n;
    uint32_t x = 2463534242u;
    int i, m;
    if (argc == 3 && strcmp(argv[1], "--write-corpus") == 0) {
        char path[4096];
        FILE *fp;
        n = seed_input(seed, sizeof seed);
        snprintf(path, sizeof path, "%s/seed0", argv[2]);
        fp = fopen(path, "wb");
        if (fp == NULL || fwrite(seed, 1, n, fp) != n) {
            return 1;
        }
        fclose(fp);
        return 0;
    }
    for (i = 1; i < argc; i++) {
        DIR *d = opendir(argv[i]);
        if (d != NULL) {
            struct dirent *e;
            while ((e = readdir(d)) != NULL) {
                char path[4096];
                if (e->d_name[0] == '.') continue;
                snprintf(path, sizeof path, "%s/%s", argv[i], e->d_name);
                run_file(path);
            }
            closedir(d);
        } else {
            run_file(argv[i]);
        }
    }
    n = seed_input(seed, sizeof seed);
    LLVMFuzzerTestOneInput(seed, n);
    for (m = 0; m < 4000; m++) { /* deterministic byte flips, cuts and bursts */
        int j;
        size_t len = n;
        memcpy(mut, seed, n);
        for (j = 0; j < 1 + m % 16; j++) {
            x ^= x << 13; x ^= x >> 17; x ^= x << 5;
            mut[x % n] = (uint8_t)(x >> 8);
        }
        if (m % 7 == 0) len = x % n;
        LLVMFuzzerTestOneInput(mut, len);
    }
    printf("fuzz_mavlink_replay: all inputs ran, invariants held\n");
    return 0;
}
#endif
