/*
 * bridge_core.h - the MAVLink bridge's logic, free of I/O (docs/mavlink.md): link bytes and
 * follower commands in, MAVLink frames, FLOCK_STATE and bridge status out. flock-mavlink
 * (bridge_main.c) does the sockets, the serial port and LCM around it.
 */
#ifndef FLOCK_BRIDGE_CORE_H
#define FLOCK_BRIDGE_CORE_H

#include <stddef.h>
#include <stdint.h>

#include "flock/flock_aircraft_state_t.h"
#include "flock/flock_bridge_status_t.h"
#include "flock/flock_roll_command_t.h"
#include "geodetic.h"
#include "mavlink_bridge.h"

#ifdef __cplusplus
extern "C" {
#endif

/* ArduPlane's custom modes (HEARTBEAT custom_mode; ArduPlane/mode.h, enum Mode::Number). */
#define BRIDGE_PLANE_MANUAL 0
#define BRIDGE_PLANE_CIRCLE 1
#define BRIDGE_PLANE_STABILIZE 2
#define BRIDGE_PLANE_FBWA 5
#define BRIDGE_PLANE_FBWB 6
#define BRIDGE_PLANE_CRUISE 7
#define BRIDGE_PLANE_AUTO 10
#define BRIDGE_PLANE_RTL 11
#define BRIDGE_PLANE_LOITER 12
#define BRIDGE_PLANE_AVOID_ADSB 14
#define BRIDGE_PLANE_GUIDED 15

/* SET_ATTITUDE_TARGET type_mask forcing roll only (docs/mavlink.md, "What ArduPlane does"):
 * attitude (128), throttle (64), pitch rate (2) and yaw rate (4) ignored; body roll rate (1) not
 * ignored, which ArduPlane reads as "force the roll of q". With the attitude bit clear ArduPlane
 * would force pitch and yaw from q as well, taking pitch away from TECS. */
#define BRIDGE_ROLL_ONLY_MASK 198u

#define BRIDGE_OUT_MAX 4096 /* bytes of MAVLink one call can produce */
#define BRIDGE_N_CHECKS 10  /* CHECK_* bits of bridge_status_t */
#define BRIDGE_N_PARAMS 17  /* parameters the pre-flight check reads (bridge_core.c, params[]) */
#define BRIDGE_NAV_ROLL_TOL_DEG 2.0 /* COMMANDING: nav_roll within this of a roll sent */
/* ATTITUDE and GLOBAL_POSITION_INT, both stamped with time_boot_ms, are asked for this often */
#define BRIDGE_STAMPED_PERIOD_US 100000
/* Telemetry quiet (docs/mavlink.md, "Autopilot reboot"): no time-stamped message for five of
 * their periods, well under the 3 s link timeout. Nothing is sent to set the roll (no target,
 * no wings level) until one comes again and its time_boot_ms has been checked for a reboot. */
#define BRIDGE_TELEMETRY_GAP_US (5 * BRIDGE_STAMPED_PERIOD_US)
/* ArduPlane firmware version as AUTOPILOT_VERSION's flight_sw_version has it (major, minor) */
#define BRIDGE_FW(major, minor) (((uint32_t)(major) << 24) | ((uint32_t)(minor) << 16))

typedef struct bridge_config {
    int aircraft_id;          /* flock id: FLOCK_STATE_<id>, FLOCK_CMD_<id> */
    uint8_t sysid, compid;    /* ours (companion computer; MAV_COMP_ID_ONBOARD_COMPUTER = 191) */
    uint8_t ap_sysid, ap_compid; /* the autopilot's (1, 1 by default) */
    geo_origin_t origin;      /* the flock's geodetic origin */
    int engage;               /* --engage: may ask for GUIDED once */
    uint32_t engage_from;     /* bit m: the pilot allows engaging from custom mode m (< 32) */
    int64_t cmd_timeout_us;   /* follower commands older than this: stop forcing roll */
    int64_t link_timeout_us;  /* autopilot HEARTBEAT older than this: no link */
    int64_t attitude_period_us; /* SET_ATTITUDE_TARGET period while commanding (<= 500 ms) */
    float roll_limit_rad;     /* commands clamped to this (the autopilot clamps too) */
    float max_roll_cmd_rad;   /* the table's largest roll command: the pre-flight check's bar */
    int32_t accept_risk;      /* CHECK_* bits the operator accepted (--accept-risk) */
    uint8_t gcs_sysid;        /* the ground station whose resume command is obeyed (0: none) */
} bridge_config_t;

/* The latest accepted telemetry. */
typedef struct bridge_telemetry {
    int64_t hb_us, att_us, pos_us, hud_us, nav_us; /* receive times, -1 never (hud: usable airspeed) */
    int64_t hud_seen_us, sys_us;  /* any VFR_HUD (airspeed 0 too), SYS_STATUS */
    int32_t mode;   /* custom_mode, -1 unknown */
    int armed;      /* -1 unknown */
    int autopilot;  /* HEARTBEAT autopilot field, -1 unknown */
    int airspeed_unhealthy; /* SYS_STATUS: the airspeed sensor is enabled and not healthy */
    double x_m, y_m;
    float altitude_m, heading_rad, roll_rad, airspeed_mps, nav_roll_rad;
    uint32_t att_boot_ms, pos_boot_ms;
    int64_t stamp_us; /* the last message carrying time_boot_ms, its boot checked (note_boot_ms()) */
} bridge_telemetry_t;

typedef struct bridge {
    bridge_config_t cfg;
    bridge_telemetry_t tm;
    /* MAVLink parser and sender state (the generated library's, one set per instance) */
    mavlink_message_t rx_msg;
    mavlink_status_t rx_status, tx_status;
    /* follower */
    int have_cmd;
    int64_t cmd_rx_us;
    flock_roll_command_t cmd;
    /* state machine */
    flock_bridge_status_t st;
    char text[64];
    int status_pending;
    int engage_spent;          /* the engage request was made (or the pilot left GUIDED) */
    int64_t engage_us;         /* when GUIDED was asked for */
    int was_commanding;
    /* pre-flight check (docs/mavlink.md, "Pre-flight check") */
    int pf_phase;              /* 0 waiting for the link, 1 version asked, 2 parameters asked, 3 done */
    int pf_tries;
    int64_t pf_last_us;
    float param_val[BRIDGE_N_PARAMS];
    uint8_t param_have[BRIDGE_N_PARAMS];
    char finding[BRIDGE_N_CHECKS][51]; /* why, per CHECK_* bit (STATUSTEXT-sized) */
    /* fence and avoidance: stops flock did not ask for */
    uint64_t rx_seq, guided_seq, fence_seq; /* arrival order: GUIDED first seen, last fence report */
    /* nav_roll tracking: the rolls sent in the last second and when nav_roll last matched one */
    float sent_roll[8];
    int64_t sent_us[8];
    unsigned sent_n;
    int64_t forcing_since_us, nav_match_us;
    int ap_heartbeat_in_feed;  /* the last bridge_feed() held an accepted autopilot HEARTBEAT */
    uint8_t last_cmd_sysid;    /* the sender of the last command to the bridge */
    int last_refusal_code;     /* RESUME_* of the last refusal said in a STATUSTEXT, and when */
    int64_t last_refusal_us;
    /* timers */
    int64_t last_hb_tx_us, last_att_tx_us, last_nv_tx_us, last_rate_req_us, last_status_us;
    /* time mapping: utime = boot_ms * 1000 + offset */
    int64_t time_offset_us, time_offset_at_us;
    uint32_t last_boot_ms;
    int have_offset;
    /* autopilot reboots: time_boot_ms (any message's) went back by more than REBOOT_BACK_MS */
    uint32_t max_boot_ms;
    int have_boot;
    int64_t n_reboots;
    uint32_t reboot_from_ms, reboot_to_ms; /* the last one: time_boot_ms before and after */
    /* the autopilot's clock (docs/mavlink.md, "Time"): its last SYSTEM_TIME (UNIX us, 0 none)
     * and a TIMESYNC request to answer at the end of the next tick */
    int64_t ap_unix_us;
    int sync_pending;
    int64_t sync_ts1;
    /* the state to publish */
    int state_pending;
    flock_aircraft_state_t state;
    int64_t state_seq;
    /* output */
    uint8_t out[BRIDGE_OUT_MAX];
    size_t out_len;
} bridge_t;

void bridge_config_default(bridge_config_t *cfg);
int bridge_init(bridge_t *b, const bridge_config_t *cfg, int64_t now_us);

/* Link input: bytes from the autopilot. end_of_datagram = 1 for UDP (a datagram that ends
 * inside a frame is counted as truncated and the parser reset). Returns messages accepted. */
int bridge_feed(bridge_t *b, const uint8_t *data, size_t len, int64_t now_us, int end_of_datagram);

/* A FLOCK_CMD_<id> message's bytes from LCM. Returns 1 accepted, 0 rejected (counted). */
int bridge_on_command(bridge_t *b, const void *data, size_t len, int64_t now_us);

/* Time passes: runs the safety rules and the timers, appends frames to the output; last, the
 * answer to the autopilot's pending TIMESYNC request, if any (so that, on one link, the answer
 * follows everything this tick sent). */
void bridge_tick(bridge_t *b, int64_t now_us);

/* 1 while no message carrying time_boot_ms has come for BRIDGE_TELEMETRY_GAP_US (or none yet):
 * the autopilot may be rebooting, and nothing setting the roll goes to it. */
int bridge_telemetry_quiet(const bridge_t *b, int64_t now_us);

/* The autopilot's clock: its latest SYSTEM_TIME in UNIX microseconds (0: none yet). */
static inline int64_t bridge_autopilot_time_us(const bridge_t *b) { return b->ap_unix_us; }
/* 1 while a TIMESYNC request from the autopilot waits for bridge_tick() to answer it. */
static inline int bridge_sync_pending(const bridge_t *b) { return b->sync_pending; }

/* MAVLink bytes to send (appended by feed/tick); bridge_out_clear() after sending them. */
static inline const uint8_t *bridge_out(const bridge_t *b, size_t *len)
{
    *len = b->out_len;
    return b->out;
}
static inline void bridge_out_clear(bridge_t *b) { b->out_len = 0; }

/* A new FLOCK_STATE to publish (after a GLOBAL_POSITION_INT): copies it and returns 1, once. */
int bridge_take_state(bridge_t *b, flock_aircraft_state_t *out);
/* A status to publish (transition or the 1 Hz report): copies it and returns 1, once. The
 * text is valid until the next call into the core. */
int bridge_take_status(bridge_t *b, flock_bridge_status_t *out);

/* UDP: 1 if the bytes of the last bridge_feed() held an accepted HEARTBEAT of the autopilot:
 * the datagram's source is then the autopilot's address, where replies go. */
static inline int bridge_feed_from_autopilot(const bridge_t *b) { return b->ap_heartbeat_in_feed; }
/* The link's I/O saw the autopilot's address change (counted in n_peer_changes). */
void bridge_note_peer_change(bridge_t *b);

/* The pre-flight check's report, one line per finding ("\n"-separated) into buf. */
void bridge_preflight_report(const bridge_t *b, char *buf, size_t n);
/* "stall,stick-mixing" -> CHECK_* bits; -1 on an unknown name. */
int bridge_parse_risks(const char *list, int32_t *mask);
/* The --accept-risk name of CHECK_* bit i (0..BRIDGE_N_CHECKS-1). */
const char *bridge_risk_name(int i);

/* Conversions (docs/mavlink.md, "Frames"), exposed for the tests. */
float bridge_heading_from_yaw(float yaw_rad, double gamma_rad);
const char *bridge_state_name(int state);
const char *bridge_reason_name(int reason);
const char *bridge_resume_name(int code); /* RESUME_* -> "accepted", "breach not over", ... */
int bridge_parse_mode(const char *name); /* "GUIDED" or a number -> custom mode, -1 unknown */

#ifdef __cplusplus
}
#endif
#endif
