#!/usr/bin/env python3
"""flock-sim-autopilot: a simulated ArduPlane for the MAVLink bridge's tests (docs/mavlink.md).

One JSBSim Zagi (flock.jsbsim.Aircraft: its autopilot holds altitude and
airspeed as TECS would and tracks a roll setpoint), flown in real time, speaking MAVLink 2 over
UDP (pymavlink, ardupilotmega dialect) like ArduPlane where flock-mavlink depends on it:

- HEARTBEAT at 1 Hz (MAV_TYPE_FIXED_WING, MAV_AUTOPILOT_ARDUPILOTMEGA, custom_mode = ArduPlane's
  mode number, MAV_MODE_FLAG_SAFETY_ARMED when armed); no other stream until asked for with
  MAV_CMD_SET_MESSAGE_INTERVAL (ATTITUDE, GLOBAL_POSITION_INT, VFR_HUD, NAV_CONTROLLER_OUTPUT).
- SET_ATTITUDE_TARGET: ignored outside GUIDED; the type_mask read as ArduPlane's
  GCS_MAVLINK_Plane::handleMessage() reads it (docs/mavlink.md cites it): roll forced when the
  inverted mask's attitude bit and body-roll-rate bit say so, pitch and throttle likewise
  (counted: the bridge must never force them). A forced roll lapses GUIDED_TIMEOUT (3 s) after
  the last message, as in ModeGuided::update(); then GUIDED flies its loiter around the point
  where GUIDED was entered. Roll clamped to ROLL_LIMIT_DEG.
- Modes MANUAL/FBWA (wings level: the pilot's sticks centred), LOITER, CIRCLE, RTL, AUTO (a
  loiter), GUIDED; MAV_CMD_DO_SET_MODE and SET_MODE change the mode (counted by sender).
- The pilot: --pilot "T:MODE,T:MODE" switches the mode at T seconds after start, as a pilot's
  mode switch would.
- Parameters by release (--release 4.4 .. 4.7; names as in docs/mavlink.md's table), answered to
  PARAM_REQUEST_READ by name (an unknown name gets no answer, as ArduPilot), set by PARAM_SET and
  broadcast as PARAM_VALUE; AUTOPILOT_VERSION on MAV_CMD_REQUEST_MESSAGE. The defaults are
  ArduPlane's, changed where docs/mavlink.md's checklist asks (STICK_MIXING 0, THROTTLE_NUDGE 0);
  --param NAME=VALUE,... sets others.
- STALL_PREVENTION: the bank limited to acos((AIRSPEED_MIN / airspeed)^2), never below 25 deg, in
  every mode, and nav_roll reports the limited roll (ArduPlane's update_load_factor(); 4.7:
  AIRSPEED_STALL instead of AIRSPEED_MIN when set; its FLIGHT_OPTIONS floor is not simulated);
  STICK_MIXING: the pilot's roll stick (event stick=DEG) is added to the forced roll in GUIDED.
- Geofence: event "fence" breaches (SYS_STATUS geofence unhealthy, FENCE_STATUS breach); with
  FENCE_ACTION 6/7 (Guided) the aircraft is put into GUIDED with the return point as its loiter
  centre -- and when already in GUIDED, as Plane::set_mode() returns early, the forced roll is
  kept; FENCE_ACTION 1 puts it into RTL. "fence_clear" ends the breach.
- ADS-B avoidance: event "avoid" enters AVOID_ADSB; "avoid_end" resumes the previous mode when
  AVD_F_RCVRY = 1 (else stays).
- --gcs-heartbeats: from a second socket, a ground station's HEARTBEATs (255/190, MAV_TYPE_GCS)
  and another aircraft's (2/1) at 1 Hz, the first before the autopilot's; what the bridge sends to
  that socket is counted (it must be nothing). Event "move" moves the autopilot to a new port.
- A ground station's command to the companion: event "resume" (or "resume_from=SYSID") sends
  COMMAND_LONG MAV_CMD_DO_PAUSE_CONTINUE, param1 1, from SYSID (default 255) / 190 to the
  companion (--sysid, 191), as ArduPilot's routing forwards it from its ground-station link, unchanged,
  on the link to the companion; the COMMAND_ACKs the companion sends are recorded.
- Events (--events "TRIGGER/ACTION;..."), each armed when the one before it fired: triggers
  targets+N (N more accepted roll targets), text~SUB (a STATUSTEXT containing SUB), wait=S
  (seconds); actions fence, fence_clear, avoid, avoid_end, stick=DEG, mode=MODE, param=NAME:V,
  move, resume[_from=SYSID], mark (nothing: a time in the log), reboot=S[:MODE], end (stop and write the log).
  Scenarios so run by what the bridge does, not by the clock.
- Reboot (event action reboot=S[:MODE]): the autopilot is silent for S seconds (it sends nothing
  and what it receives is lost; the aircraft flies wings level), then boots again: time_boot_ms
  starts from 0, the message rates asked for are forgotten (ArduPilot keeps them in RAM), the
  parameters are kept (EEPROM), and it comes back armed in MODE (default: the mode it was in).
  SYSTEM_TIME's UNIX time goes on (its GPS time is taken as known at once).

Time (docs/mavlink.md, "Time"): by default the aircraft flies by the wall clock. With
--lockstep its clock is simulated: it advances in 20 ms steps, each starting with SYSTEM_TIME
and ending with a TIMESYNC request that flock-mavlink --clock autopilot answers once it has
run its own rules at that time; the next step waits for the answer (at most --lockstep-wait-s
of wall clock). The steps are paced to the wall clock and catch up when late, so a busy
machine delays both sides alike and no timeout on either side sees a gap that is not in the
simulated flight. With --unpaced they are not paced at all: when every party is on the simulated
clock (flock-mavlink --bench-lockstep holds the steps at flock-bench's lock-step ticks) the
flight runs as fast as the machine allows.

At exit (--duration-s or SIGTERM) it writes --log JSON: every mode change, every accepted or
ignored SET_ATTITUDE_TARGET (time, mode, roll), the bridge's STATUSTEXTs and NAMED_VALUE_FLOATs,
rate requests, and the track. Frames: the plant's x east / y north are the ENU coordinates
around --origin, converted to latitude/longitude here with its own WGS-84 code.
"""
import argparse
import json
import math
import os
import select
import signal
import socket
import sys
import time

os.environ.setdefault("MAVLINK20", "1")
from flock import cli  # noqa: E402
from flock import jsbsim as flock_jsbsim  # noqa: E402
from flock.angles import wrap_pi  # noqa: E402
from pymavlink.dialects.v20 import ardupilotmega as mav  # noqa: E402

MODES = {"MANUAL": 0, "CIRCLE": 1, "STABILIZE": 2, "FBWA": 5, "FBWB": 6, "CRUISE": 7, "AUTO": 10,
         "RTL": 11, "LOITER": 12, "AVOID_ADSB": 14, "GUIDED": 15}
NAMES = {v: k for k, v in MODES.items()}
LOITER_MODES = (1, 10, 11, 12, 14, 15)
GUIDED, AVOID_ADSB, RTL = 15, 14, 11
MANUAL = 0

# ArduPlane's parameters the bridge reads, by release (docs/mavlink.md, "Parameters by release"):
# the defaults, with STICK_MIXING and THROTTLE_NUDGE off as the checklist asks.
COMMON_PARAMS = {"FENCE_ACTION": 1, "FENCE_ENABLE": 0, "STALL_PREVENTION": 1, "STICK_MIXING": 0,
                 "THROTTLE_NUDGE": 0, "AVD_ENABLE": 0, "AVD_F_RCVRY": 1}
RELEASES = {
    "4.4": ((4, 4, 4), {"LIM_ROLL_CD": 4500, "ARSPD_FBW_MIN": 9, "TRIM_ARSPD_CM": 1800, "SYSID_THISMAV": 1}),
    "4.5": ((4, 5, 7), {"ROLL_LIMIT_DEG": 45, "AIRSPEED_MIN": 9, "AIRSPEED_CRUISE": 18, "SYSID_THISMAV": 1,
                        "FLTMODE_GCSBLOCK": 0}),
    "4.6": ((4, 6, 2), {"ROLL_LIMIT_DEG": 45, "AIRSPEED_MIN": 9, "AIRSPEED_CRUISE": 18, "SYSID_THISMAV": 1,
                        "FLTMODE_GCSBLOCK": 0, "AIRSPEED_STALL": 0}),
    "4.7": ((4, 7, 0), {"ROLL_LIMIT_DEG": 45, "AIRSPEED_MIN": 9, "AIRSPEED_CRUISE": 18, "MAV_SYSID": 1,
                        "FLTMODE_GCSBLOCK": 0, "GUIDED_TIMEOUT": 3, "AIRSPEED_STALL": 0}),
}
GEOFENCE, PITOT = 1 << 20, 1 << 5   # MAV_SYS_STATUS_GEOFENCE, MAV_SYS_STATUS_SENSOR_DIFFERENTIAL_PRESSURE
A, F = 6378137.0, 1.0 / 298.257223563
E2 = F * (2.0 - F)


def ecef(lat, lon, h):
    sl, cl = math.sin(math.radians(lat)), math.cos(math.radians(lat))
    n = A / math.sqrt(1.0 - E2 * sl * sl)
    return ((n + h) * cl * math.cos(math.radians(lon)), (n + h) * cl * math.sin(math.radians(lon)),
            (n * (1.0 - E2) + h) * sl)


def geodetic(x, y, z):
    lon = math.atan2(y, x)
    p = math.hypot(x, y)
    lat = math.atan2(z, p * (1.0 - E2))
    for _ in range(6):
        n = A / math.sqrt(1.0 - E2 * math.sin(lat) ** 2)
        h = p / math.cos(lat) - n
        lat = math.atan2(z, p * (1.0 - E2 * n / (n + h)))
    n = A / math.sqrt(1.0 - E2 * math.sin(lat) ** 2)
    return math.degrees(lat), math.degrees(lon), p / math.cos(lat) - n


def enu_to_geodetic(origin, e, n, h):
    """(east, north) in the origin's ENU frame and height h -> (lat, lon) with the point at
    height h: the up coordinate is found by iteration."""
    lat0, lon0, h0 = origin
    o = ecef(lat0, lon0, h0)
    sl, cl = math.sin(math.radians(lat0)), math.cos(math.radians(lat0))
    so, co = math.sin(math.radians(lon0)), math.cos(math.radians(lon0))
    u = h - h0
    for _ in range(4):
        x = o[0] - so * e - sl * co * n + cl * co * u
        y = o[1] + co * e - sl * so * n + cl * so * u
        z = o[2] + cl * n + sl * u
        lat, lon, hh = geodetic(x, y, z)
        u += h - hh
    return lat, lon


class Link:
    """UDP to the companion computer: sends to --out, answers whoever sent last."""

    def __init__(self, out):
        host, port = out.rsplit(":", 1)
        self.peer = (host, int(port))
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.bind(("127.0.0.1", 0))
        self.sock.setblocking(False)

    def write(self, buf):
        try:
            self.sock.sendto(buf, self.peer)
        except OSError:
            pass

    def move(self):
        """A restart on a new source port (what an autopilot behind a router may do)."""
        old = self.sock
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.bind(("127.0.0.1", 0))
        self.sock.setblocking(False)
        old.close()
        return self.sock.getsockname()[1]

    def read(self):
        out = []
        while True:
            try:
                data, addr = self.sock.recvfrom(4096)
            except (BlockingIOError, InterruptedError):
                return out
            self.peer = addr
            out.append(data)


class WallClock:
    """Seconds since start by the wall clock (the default: the aircraft flies in real time)."""

    def __init__(self):
        self.t0 = time.monotonic()
        self.record = {"clock": "wall"}

    def now(self):
        return time.monotonic() - self.t0

    def begin_step(self, plane):
        pass

    def end_step(self, plane, stop):
        time.sleep(0.005)

    def overrun(self, duration_s):
        return False


class LockstepClock:
    """Simulated time in STEP_S steps (--lockstep): SYSTEM_TIME opens each step, a TIMESYNC
    request closes it, and the next step starts once the companion has answered it. Never ahead
    of the wall clock; when behind, it steps without sleeping until it has caught up."""
    STEP_S = 0.02
    RESEND_S = 0.5

    def __init__(self, wait_s, paced=True):
        self.k = 0
        self.paced = paced
        self.wall0 = time.monotonic()
        self.unix0_us = int(time.time() * 1e6)
        self.wait_s = wait_s
        self.synced = True
        self.record = {"clock": "lockstep", "steps": 0, "answered": 0, "misses": [], "max_wait_s": 0.0,
                       "max_lag_s": 0.0}

    def now(self):
        return self.k * self.STEP_S

    def begin_step(self, plane):
        if plane.rebooting():
            return
        plane.mav.system_time_send(self.unix0_us + self.k * int(self.STEP_S * 1e6), plane.boot_ms())

    def end_step(self, plane, stop):
        if plane.rebooting():   # no SYSTEM_TIME, no TIMESYNC: the step only keeps its pace
            plane.link.read()
            self._step_done(time.monotonic())
            return
        ts1 = self.k * int(self.STEP_S * 1e9)
        start = time.monotonic()
        plane.mav.timesync_send(0, ts1)
        resend = start + self.RESEND_S
        while not stop[0] and not self._answered(plane, ts1):
            waited = time.monotonic() - start
            if not self.synced or waited > self.wait_s:
                if self.synced:
                    self.record["misses"].append(round(self.now(), 2))
                    self.synced = False  # no companion answering: fly on by the wall clock
                break
            if time.monotonic() >= resend:
                plane.mav.timesync_send(0, ts1)
                resend += self.RESEND_S
            select.select([plane.link.sock], [], [], 0.005)
        self._step_done(start)

    def _step_done(self, start):
        rec = self.record
        rec["max_wait_s"] = max(rec["max_wait_s"], round(time.monotonic() - start, 3))
        rec["steps"] += 1
        self.k += 1
        ahead = self.now() - (time.monotonic() - self.wall0)
        if ahead > 0.0:
            if self.paced:
                time.sleep(ahead)
        else:
            rec["max_lag_s"] = max(rec["max_lag_s"], round(-ahead, 3))

    def _answered(self, plane, ts1):
        """Handles what the companion sent; True once it answered this step's request."""
        got = False
        for data in plane.link.read():
            for m in plane.mav.parse_buffer(data) or []:
                if m.get_type() == "TIMESYNC" and m.tc1 != 0:
                    self.synced = True
                    got = got or m.ts1 == ts1
                else:
                    plane.on_message(m)
        if got:
            self.record["answered"] += 1
        return got

    def overrun(self, duration_s):
        """A bound on the wall clock too, whatever the companion does."""
        return time.monotonic() - self.wall0 > 2.0 * duration_s + 30.0


class SimPlane:
    def __init__(self, args):
        self.args = args
        self.clock = LockstepClock(args.lockstep_wait_s, not args.unpaced) if args.lockstep else WallClock()
        self.origin = args.origin
        self.ac = flock_jsbsim.Aircraft(x_m=args.x, y_m=args.y, altitude_m=args.altitude,
                                        heading_rad=math.radians(args.heading_deg), airspeed_mps=args.airspeed)
        self.link = Link(args.out)
        self.mav = mav.MAVLink(self.link, srcSystem=args.sysid, srcComponent=1)
        self.mav.robust_parsing = True
        self.mode = MODES[args.mode]
        self.armed = not args.disarmed
        self.loiter_centre = self._centre_ahead()
        self.forced_roll = None
        self.forced_ms = -1e9
        self.intervals = {}      # msgid -> (period s, next time)
        self.next_hb = 0.0
        self.pilot = sorted(args.pilot)
        self.log = {"mode_changes": [], "attitude_targets": [], "statustext": [], "named_values": [],
                    "rate_requests": [], "mode_requests": [], "forced_pitch": 0, "forced_yaw": 0, "forced_throttle": 0,
                    "companion_heartbeats": 0, "companion_types": [], "track": [], "bad": 0}
        self.next_track = 0.0
        self.release, self.params = release_params(args)
        self.fence_breached = False
        self.stick_deg = 0.0
        self.mode_before_avoid = self.mode
        self.events = list(args.events)
        self.event_t = 0.0
        self.event_targets = 0
        self.event_texts = []
        self.log.update({"events": [], "param_requests": [], "version_requests": 0, "gcs_received": 0,
                         "release": args.release, "nav_roll": [], "command_acks": []})
        self.boot_t = 0.0         # the time of the last boot (time_boot_ms counts from it)
        self.down_until = None    # rebooting: silent until then
        self.reboot_mode = None
        self.log["reboots"] = []
        self.gcs = None
        if args.gcs_heartbeats:
            self.gcs = Link(args.out)
            self.gcs_mav = mav.MAVLink(self.gcs, srcSystem=255, srcComponent=190)
            self.other_mav = mav.MAVLink(self.gcs, srcSystem=2, srcComponent=1)
        self.next_gcs_hb = 0.0
        self.next_hb = 0.5 if args.gcs_heartbeats else 0.0   # the ground station speaks first

    def now(self):
        return self.clock.now()

    def boot_ms(self):
        return int((self.now() - self.boot_t) * 1000) & 0xFFFFFFFF

    def rebooting(self):
        return self.down_until is not None

    def reboot(self, arg):
        silent, _, mode = arg.partition(":")
        self.down_until = self.now() + float(silent or "1")
        self.reboot_mode = MODES[mode] if mode else self.mode
        self.log["reboots"].append({"t": self.now(), "silent_s": float(silent or "1"), "mode": self.reboot_mode})

    def boot_again(self):
        """The end of a reboot: the clock since boot, the streams and any forced roll start over."""
        now = self.now()
        self.down_until = None
        self.boot_t = now
        self.intervals = {}
        self.next_hb = now
        self.log["reboots"][-1]["up_t"] = now
        if self.reboot_mode != self.mode:
            self.set_mode(self.reboot_mode, "reboot")
        self.forced_ms = -1e9

    def _centre_ahead(self):
        """ArduPlane loiters around a point; here the point 60 m to the right of the nose."""
        s = self.ac.state()
        h = s["heading_rad"] - math.pi / 2.0
        return (s["x_m"] + self.args.loiter_radius * math.cos(h), s["y_m"] + self.args.loiter_radius * math.sin(h))

    def set_mode(self, mode, why):
        if mode == self.mode:
            return
        self.log["mode_changes"].append({"t": self.now(), "from": self.mode, "to": mode, "why": why})
        self.mode = mode
        self.loiter_centre = self._centre_ahead()
        self.forced_ms = -1e9  # a new mode starts without a forced roll

    # ---- what the aircraft flies -----------------------------------------------------------
    def loiter_roll(self):
        """A clockwise loiter: bank for the circle plus a correction on the radial error."""
        s = self.ac.state()
        cx, cy = self.loiter_centre
        dx, dy = s["x_m"] - cx, s["y_m"] - cy
        r = math.hypot(dx, dy)
        tangent = math.atan2(dy, dx) - math.pi / 2.0          # clockwise direction at this point
        tangent += 0.6 * math.atan((r - self.args.loiter_radius) / 40.0)
        err = wrap_pi(tangent - s["heading_rad"])
        base = math.atan(s["airspeed_mps"] ** 2 / (9.81 * self.args.loiter_radius))
        return max(-self.limit(), min(self.limit(), base - 1.2 * err))

    def limit(self):
        """The roll limit, and STALL_PREVENTION's bank limit (ArduPlane's update_load_factor())."""
        p = self.params
        lim = p["ROLL_LIMIT_DEG"] if "ROLL_LIMIT_DEG" in p else p["LIM_ROLL_CD"] * 0.01
        if p["STALL_PREVENTION"]:
            vmin = p.get("AIRSPEED_MIN", p.get("ARSPD_FBW_MIN"))
            if self.release >= (4, 7, 0) and p.get("AIRSPEED_STALL", 0) > 0:
                vmin = p["AIRSPEED_STALL"]   # 4.7: the 1 g stall speed when set
            ratio = (vmin / max(self.ac.state()["airspeed_mps"], 1.0)) ** 2
            lim = min(lim, max(25.0, math.degrees(math.acos(ratio)) if ratio < 1.0 else 0.0))
        return math.radians(lim)

    def guided_timeout_s(self):
        return self.params.get("GUIDED_TIMEOUT", self.args.guided_timeout_s)

    def roll_setpoint(self):
        t_ms = self.now() * 1000.0
        if self.mode == GUIDED and t_ms - self.forced_ms < self.guided_timeout_s() * 1000.0:
            roll = self.forced_roll
            if self.params["STICK_MIXING"]:
                roll += math.radians(self.stick_deg)
            return max(-self.limit(), min(self.limit(), roll))
        if self.mode in LOITER_MODES:
            return self.loiter_roll()
        return 0.0

    # ---- MAVLink in ------------------------------------------------------------------------
    def on_set_attitude_target(self, m):
        entry = {"t": self.now(), "mode": self.mode, "mask": m.type_mask, "src": [m.get_srcSystem(), m.get_srcComponent()]}
        if self.mode != GUIDED:
            entry["ignored"] = True
            self.log["attitude_targets"].append(entry)
            return
        inv = m.type_mask ^ 0xFF
        att = inv & 0b10000111
        q0, q1, q2, q3 = m.q
        roll = math.atan2(2.0 * (q0 * q1 + q2 * q3), 1.0 - 2.0 * (q1 * q1 + q2 * q2))
        if ((att & 0b10000001) or att == 0b10000000) and self.guided_timeout_s() > 0:
            self.forced_roll = roll
            self.forced_ms = self.now() * 1000.0
            entry["roll"] = roll
        if (att & 0b10000010) or att == 0b10000000:
            self.log["forced_pitch"] += 1
        if (att & 0b10000100) or att == 0b10000000:
            self.log["forced_yaw"] += 1
        if inv & 0b01000000:
            self.log["forced_throttle"] += 1
        self.log["attitude_targets"].append(entry)
        if "roll" in entry:
            self.event_targets += 1

    def on_command(self, m):
        result = mav.MAV_RESULT_ACCEPTED
        if m.command == mav.MAV_CMD_SET_MESSAGE_INTERVAL:
            msgid, us = int(m.param1), m.param2
            self.log["rate_requests"].append({"t": self.now(), "msgid": msgid, "us": us})
            if us > 0:
                self.intervals[msgid] = [us * 1e-6, self.now()]
            else:
                self.intervals.pop(msgid, None)
        elif m.command == mav.MAV_CMD_DO_SET_MODE:
            self.log["mode_requests"].append({"t": self.now(), "mode": int(m.param2), "src": m.get_srcSystem()})
            if int(m.param2) in NAMES:
                self.set_mode(int(m.param2), "command")
            else:
                result = mav.MAV_RESULT_DENIED
        elif m.command == mav.MAV_CMD_REQUEST_MESSAGE and int(m.param1) == mav.MAVLINK_MSG_ID_AUTOPILOT_VERSION:
            self.log["version_requests"] += 1
            (ma, mi, pa) = self.release
            self.mav.autopilot_version_send(0, (ma << 24) | (mi << 16) | (pa << 8) | 255, 0, 0, 0, [0] * 8, [0] * 8,
                                            [0] * 8, 0, 0, 0, [0] * 18)
        else:
            result = mav.MAV_RESULT_UNSUPPORTED
        self.mav.command_ack_send(m.command, result)

    def on_param_request(self, m):
        name = m.param_id if isinstance(m.param_id, str) else m.param_id.decode()
        self.log["param_requests"].append({"t": self.now(), "name": name})
        if name in self.params:   # ArduPilot answers nothing for a name it does not have
            self.send_param(name)

    def send_param(self, name):
        names = sorted(self.params)
        self.mav.param_value_send(name.encode(), float(self.params[name]), mav.MAV_PARAM_TYPE_REAL32, len(names),
                                  names.index(name))

    def on_message(self, m):
        t = m.get_type()
        if t == "BAD_DATA":
            self.log["bad"] += 1
        elif t == "SET_ATTITUDE_TARGET":
            self.on_set_attitude_target(m)
        elif t == "COMMAND_LONG":
            self.on_command(m)
        elif t == "PARAM_REQUEST_READ":
            self.on_param_request(m)
        elif t == "SET_MODE":
            self.log["mode_requests"].append({"t": self.now(), "mode": m.custom_mode, "src": m.get_srcSystem()})
            self.set_mode(m.custom_mode, "set_mode")
        elif t == "HEARTBEAT":
            self.log["companion_heartbeats"] += 1
            if m.type not in self.log["companion_types"]:
                self.log["companion_types"].append(m.type)
        elif t == "STATUSTEXT":
            self.log["statustext"].append({"t": self.now(), "severity": m.severity, "text": m.text})
            self.event_texts.append(m.text)
        elif t == "NAMED_VALUE_FLOAT":
            self.log["named_values"].append({"t": self.now(), "name": m.name, "value": m.value})
        elif t == "COMMAND_ACK":   # for the ground station: ArduPilot would route it there
            self.log["command_acks"].append({"t": self.now(), "command": m.command, "result": m.result,
                                             "code": m.result_param2, "to": [m.target_system, m.target_component]})

    # ---- MAVLink out -----------------------------------------------------------------------
    def send_streams(self):
        now = self.now()
        boot_ms = self.boot_ms()
        if now >= self.next_hb:
            base = mav.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED | (mav.MAV_MODE_FLAG_SAFETY_ARMED if self.armed else 0)
            self.mav.heartbeat_send(mav.MAV_TYPE_FIXED_WING, mav.MAV_AUTOPILOT_ARDUPILOTMEGA, base, self.mode,
                                    mav.MAV_STATE_ACTIVE)
            self.next_hb += 1.0
        s = self.ac.state()
        yaw = wrap_pi(math.pi / 2.0 - s["heading_rad"])   # clockwise from north
        for msgid, slot in self.intervals.items():
            if now < slot[1]:
                continue
            slot[1] += slot[0]
            if slot[1] < now:
                slot[1] = now + slot[0]
            if msgid == mav.MAVLINK_MSG_ID_ATTITUDE:
                self.mav.attitude_send(boot_ms, s["roll_rad"], s["pitch_rad"], yaw, 0.0, 0.0, 0.0)
            elif msgid == mav.MAVLINK_MSG_ID_GLOBAL_POSITION_INT:
                h = self.origin[2] + s["altitude_m"]
                lat, lon = enu_to_geodetic(self.origin, s["x_m"], s["y_m"], h)
                ve, vn = self.ac._vel
                self.mav.global_position_int_send(boot_ms, int(round(lat * 1e7)), int(round(lon * 1e7)),
                                                  int(round(h * 1000)), int(round(s["altitude_m"] * 1000)),
                                                  int(vn * 100), int(ve * 100), 0,
                                                  int(math.degrees(yaw) % 360.0 * 100))
            elif msgid == mav.MAVLINK_MSG_ID_VFR_HUD:
                # no sensor and no estimate: ArduPlane reports 0 (vfr_hud_airspeed())
                self.mav.vfr_hud_send(0.0 if self.args.no_airspeed else s["airspeed_mps"], s["groundspeed_mps"],
                                      int(math.degrees(yaw) % 360.0), 50, s["altitude_m"] + self.origin[2], 0.0)
            elif msgid == mav.MAVLINK_MSG_ID_NAV_CONTROLLER_OUTPUT and self.mode != MANUAL:
                self.mav.nav_controller_output_send(math.degrees(self.ac.roll_setpoint_rad), 0.0, 0, 0, 0, 0.0, 0.0, 0.0)
                self.log["nav_roll"].append([round(now, 2), round(math.degrees(self.ac.roll_setpoint_rad), 2)])
            elif msgid == mav.MAVLINK_MSG_ID_SYS_STATUS:
                self.send_sys_status()
            elif msgid == mav.MAVLINK_MSG_ID_FENCE_STATUS and self.params["FENCE_ENABLE"]:
                self.mav.fence_status_send(int(self.fence_breached), 1, 1 if self.fence_breached else 0, 0)
        self.send_gcs_heartbeats(now)

    def send_sys_status(self):
        """The geofence bit present with a fence, enabled unless report-only, unhealthy while
        breached (AC_Fence::sys_status_*()); an airspeed sensor unless --no-airspeed."""
        present = (GEOFENCE if self.params["FENCE_ENABLE"] else 0) | (0 if self.args.no_airspeed else PITOT)
        enabled = present & ~(GEOFENCE if self.params["FENCE_ACTION"] == 0 else 0)   # report-only: not enabled
        health = present & ~(GEOFENCE if self.fence_breached else 0)
        self.mav.sys_status_send(present, enabled, health, 300, 12000, -1, -1, 0, 0, 0, 0, 0, 0)

    def send_gcs_heartbeats(self, now):
        if self.gcs is None or now < self.next_gcs_hb:
            return
        self.gcs_mav.heartbeat_send(mav.MAV_TYPE_GCS, mav.MAV_AUTOPILOT_INVALID, 0, 0, mav.MAV_STATE_ACTIVE)
        self.other_mav.heartbeat_send(mav.MAV_TYPE_FIXED_WING, mav.MAV_AUTOPILOT_ARDUPILOTMEGA,
                                      mav.MAV_MODE_FLAG_SAFETY_ARMED | 1, GUIDED, mav.MAV_STATE_ACTIVE)
        self.next_gcs_hb = now + 1.0
        self.log["gcs_received"] += len(self.gcs.read())

    # ---- the scenario's events ---------------------------------------------------------------
    def event_due(self, trigger):
        kind, _, arg = trigger.partition("+") if trigger.startswith("targets") else trigger.partition(
            "~" if trigger.startswith("text") else "=")
        if kind == "targets":
            return self.event_targets >= int(arg)
        if kind == "text":
            return any(arg in t for t in self.event_texts)
        if kind == "wait":
            return self.now() - self.event_t >= float(arg)
        raise ValueError("unknown trigger %r" % trigger)

    def run_event(self, action, stop):
        name, _, arg = action.partition("=")
        if name == "fence":
            self.fence_breached = True
            self.params["FENCE_ENABLE"] = 1
            if self.params["FENCE_ACTION"] in (6, 7):
                if self.mode != GUIDED:
                    self.set_mode(GUIDED, "fence")
                self.loiter_centre = (0.0, 0.0)   # the return point; a forced roll in GUIDED stays
            elif self.params["FENCE_ACTION"] == 1:
                self.set_mode(RTL, "fence")
        elif name == "fence_clear":
            self.fence_breached = False
        elif name == "avoid":
            self.mode_before_avoid = self.mode
            self.set_mode(AVOID_ADSB, "avoidance")
        elif name == "avoid_end":
            if self.params["AVD_F_RCVRY"] == 1:
                self.set_mode(self.mode_before_avoid, "avoidance recovery")
        elif name == "stick":
            self.stick_deg = float(arg)
        elif name == "mode":
            self.set_mode(MODES[arg], "pilot")
        elif name == "param":
            pname, _, v = arg.partition(":")
            self.params[pname] = float(v)
            self.send_param(pname)    # ArduPilot broadcasts a parameter set
        elif name == "move":
            self.log["moved_to_port"] = self.link.move()
        elif name in ("resume", "resume_from"):
            gcs = mav.MAVLink(self.link, srcSystem=int(arg or 255), srcComponent=190)
            gcs.command_long_send(self.args.sysid, mav.MAV_COMP_ID_ONBOARD_COMPUTER, mav.MAV_CMD_DO_PAUSE_CONTINUE, 0,
                                  1, 0, 0, 0, 0, 0, 0)
        elif name == "reboot":
            self.reboot(arg)
        elif name == "end":
            stop[0] = True
        elif name == "mark":
            pass                      # only marks the moment in the log
        else:
            raise ValueError("unknown action %r" % action)

    def run_events(self, stop):
        while self.events and self.event_due(self.events[0][0]):
            trigger, action = self.events.pop(0)
            self.log["events"].append({"t": self.now(), "trigger": trigger, "action": action})
            self.run_event(action, stop)
            self.event_t, self.event_targets, self.event_texts = self.now(), 0, []

    # ---- the loop --------------------------------------------------------------------------
    def run(self, stop):
        steps = 0
        while not stop[0]:
            now = self.now()
            if self.args.duration_s and (now >= self.args.duration_s or self.clock.overrun(self.args.duration_s)):
                break
            while self.pilot and self.pilot[0][0] <= now:
                self.set_mode(self.pilot.pop(0)[1], "pilot")
            if self.rebooting() and now >= self.down_until:
                self.boot_again()
            if not self.rebooting():
                self.run_events(stop)
            for data in self.link.read():
                for m in (self.mav.parse_buffer(data) or []) if not self.rebooting() else []:
                    self.on_message(m)
            self.ac.set_roll_setpoint(0.0 if self.rebooting() else self.roll_setpoint())
            target = int(now / flock_jsbsim.DT_S)
            if target > steps:
                self.ac.step(target - steps)
                steps = target
            self.clock.begin_step(self)
            if not self.rebooting():
                self.send_streams()
            if now >= self.next_track:
                s = self.ac.state()
                self.log["track"].append([round(now, 2), round(s["x_m"], 2), round(s["y_m"], 2),
                                          round(s["altitude_m"], 2), round(s["roll_rad"], 4),
                                          round(s["airspeed_mps"], 2), self.mode])
                self.next_track += 0.5
            self.clock.end_step(self, stop)


def parse_pilot(text):
    out = []
    for item in filter(None, (text or "").split(",")):
        t, _, m = item.partition(":")
        if m not in MODES:
            raise argparse.ArgumentTypeError("'%s': a mode switch is T:MODE, MODE one of %s" % (item, ", ".join(MODES)))
        out.append((cli.number(0)(t), MODES[m]))
    return out


def parse_origin(text):
    parts = text.split(",")
    if len(parts) != 3:
        raise argparse.ArgumentTypeError("'%s' is not LAT,LON,ALT" % text)
    return tuple(cli.number(lo, hi)(v) for v, (lo, hi) in zip(parts, ((-90, 90), (-180, 180), (-1000, 10000))))


TRIGGERS = {"targets": "+", "text": "~", "wait": "="}
ACTIONS = ("fence", "fence_clear", "avoid", "avoid_end", "stick", "mode", "param", "move", "resume", "resume_from",
           "reboot", "mark", "end")


def parse_events(text):
    """TRIGGER/ACTION;... checked here, so that a scenario with a typo is refused before it flies."""
    out = []
    for item in filter(None, (text or "").split(";")):
        trigger, slash, action = (part.strip() for part in item.partition("/"))
        kind = next((k for k, sep in TRIGGERS.items() if trigger.startswith(k + sep)), None)
        name, _, arg = action.partition("=")
        if not slash or kind is None or name not in ACTIONS:
            raise argparse.ArgumentTypeError("'%s': an event is TRIGGER/ACTION, TRIGGER one of targets+N, text~SUB, "
                                             "wait=S, ACTION one of %s" % (item, ", ".join(ACTIONS)))
        arg_t = trigger[len(kind) + 1:]
        if kind == "targets":
            cli.integer(0, 1000000)(arg_t)
        elif kind == "wait":
            cli.number(0, 1e6)(arg_t)
        if name == "stick":
            cli.number(-90, 90)(arg)
        elif name == "resume_from":
            cli.integer(1, 255)(arg)
        elif name == "reboot":
            silent, _, mode = arg.partition(":")
            cli.number(0, 3600)(silent or "1")
            if mode and mode not in MODES:
                raise argparse.ArgumentTypeError("'%s': reboot=S[:MODE], MODE one of %s" % (item, ", ".join(MODES)))
        elif name == "mode" and arg not in MODES:
            raise argparse.ArgumentTypeError("'%s': mode=MODE, MODE one of %s" % (item, ", ".join(MODES)))
        elif name == "param":
            pname, colon, value = arg.partition(":")
            if not pname or not colon:
                raise argparse.ArgumentTypeError("'%s': param=NAME:VALUE" % item)
            cli.number()(value)
        out.append((trigger, action))
    return out


def parse_params(text):
    out = {}
    for item in filter(None, (text or "").split(",")):
        name, eq, value = item.partition("=")
        if not name or not eq:
            raise argparse.ArgumentTypeError("'%s' is not NAME=VALUE" % item)
        out[name] = cli.number()(value)
    return out


def release_params(args):
    version, own = RELEASES[args.release]
    params = dict(COMMON_PARAMS, **own)
    if "ROLL_LIMIT_DEG" in params:
        params["ROLL_LIMIT_DEG"] = args.roll_limit_deg
    else:
        params["LIM_ROLL_CD"] = args.roll_limit_deg * 100.0
    if "GUIDED_TIMEOUT" in params:
        params["GUIDED_TIMEOUT"] = args.guided_timeout_s
    params.update(args.param)
    return version, params


def main(argv=None):
    p = cli.Parser(prog="flock-sim-autopilot", description=__doc__.split("\n")[0])
    p.add_argument("--out", required=True, help="HOST:PORT of the companion computer (flock-mavlink --udp-listen)")
    p.add_argument("--origin", required=True, type=parse_origin,
                   help="LAT,LON,ALT of the flock's frame (as flock-mavlink --origin)")
    p.add_argument("--sysid", type=cli.integer(1, 255), default=1)
    p.add_argument("--x", type=cli.number(), default=0.0)
    p.add_argument("--y", type=cli.number(), default=0.0)
    p.add_argument("--altitude", type=cli.number(), default=200.0)
    p.add_argument("--heading-deg", type=cli.number(), default=0.0, help="counter-clockwise from east")
    p.add_argument("--airspeed", type=cli.number(0), default=18.0)
    p.add_argument("--mode", default="GUIDED", choices=sorted(MODES))
    p.add_argument("--disarmed", action="store_true")
    p.add_argument("--pilot", type=parse_pilot, default=[], help="T:MODE,... mode switches by the pilot")
    p.add_argument("--guided-timeout-s", type=cli.number(0), default=3.0, help="GUIDED_TIMEOUT")
    p.add_argument("--roll-limit-deg", type=cli.number(0, 90), default=45.0, help="ROLL_LIMIT_DEG")
    p.add_argument("--loiter-radius", type=cli.number(0), default=60.0)
    p.add_argument("--release", default="4.6", choices=sorted(RELEASES), help="ArduPlane release: parameter names")
    p.add_argument("--param", type=parse_params, default={}, help="NAME=VALUE,... parameters set")
    p.add_argument("--events", type=parse_events, default=[], help="TRIGGER/ACTION;... the scenario")
    p.add_argument("--gcs-heartbeats", action="store_true", help="a ground station and another aircraft on the link")
    p.add_argument("--no-airspeed", action="store_true", help="no airspeed sensor nor estimate (VFR_HUD airspeed 0)")
    p.add_argument("--duration-s", type=cli.number(0), default=0.0)
    p.add_argument("--lockstep", action="store_true",
                   help="simulated time in 20 ms steps, each answered by the companion's TIMESYNC "
                        "(flock-mavlink --clock autopilot)")
    p.add_argument("--lockstep-wait-s", type=cli.number(0.1, 600), default=5.0,
                   help="--lockstep: wall-clock wait for an answer before flying on without one")
    p.add_argument("--unpaced", action="store_true",
                   help="--lockstep: never wait for the wall clock (every party on the simulated clock: "
                        "flock-mavlink --bench-lockstep)")
    p.add_argument("--log", help="JSON record written at exit")
    args = p.parse_args(argv)
    if args.unpaced and not args.lockstep:
        p.error("--unpaced needs --lockstep")
    plane = SimPlane(args)
    stop = [False]
    signal.signal(signal.SIGTERM, lambda *_: stop.__setitem__(0, True))
    signal.signal(signal.SIGINT, lambda *_: stop.__setitem__(0, True))
    try:
        plane.run(stop)
    finally:
        if args.log:
            plane.log["time"] = plane.clock.record
            with open(args.log, "w") as f:
                json.dump(plane.log, f)
    return 0


if __name__ == "__main__":
    sys.exit(main())
