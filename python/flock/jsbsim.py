#!/usr/bin/env python3
"""The 6-DoF aircraft plant of flock: N Zagi flying wings (aircraft/zagi) in JSBSim, each under
its own autopilot (aircraft/zagi/systems/zagi-autopilot.xml), flown lock-step.

As a library: Aircraft (one JSBSim instance) and Plant (N of them). As a program it is the plant
process a bench spawns: line-oriented JSON over stdin/stdout, one request line in, one reply
line out (docs/jsbsim.md, "The plant protocol").

Frames (those of the bench, docs/bench.md): x east, y north (m) in a flat local frame;
heading_rad is the aircraft's heading (where its nose points; not its course over ground, which
differs by the sideslip and the wind: course_rad), counter-clockwise from east; roll_rad positive
right wing down; airspeed_mps true airspeed.
"""
import json
import math
import os
import sys

os.environ["JSBSIM_DEBUG"] = "0"  # before JSBSim is loaded: no banner on stdout
import jsbsim  # noqa: E402

from flock import cli  # noqa: E402
from flock import gust_field  # noqa: E402
from flock.angles import wrap_pi  # noqa: E402

FT = 0.3048                      # m per ft
KT = 0.514444                    # m/s per knot
DT_S = 1.0 / 120.0               # JSBSim step; the autopilot runs at this rate
REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
AIRCRAFT_DIR = os.path.join(REPO, "aircraft")

# Turbulence: JSBSim's MIL-F-8785C (Dryden) model, turb-type 3 ("milspec"). Below 1000 ft its
# intensity is set by the wind speed at 20 ft (sigma_w = 0.1 W20; light 15, moderate 30,
# severe 45 kt in MIL-F-8785C), above 2000 ft by the probability-of-exceedance index
# (3: 1e-2 light, 4: 1e-3 moderate, 6: 1e-5 severe).
TURBULENCE = {
    "none": (0.0, 0),
    "light": (15.0, 3),
    "moderate": (30.0, 4),
    "severe": (45.0, 6),
}

# How the aircraft of a plant share the turbulence (docs/jsbsim.md, "The gust field"):
# field: one frozen MIL-F-8785C Dryden field carried by the wind, sampled at each aircraft
# (JSBSim's own turbulence off); independent: each aircraft its own JSBSim turbulence stream
# (the worst case); shared: every aircraft the first one's stream (the other limit).
TURBULENCE_FIELDS = ("field", "independent", "shared")
GUST_EVERY = 4                   # JSBSim steps between gust-field samples (30 Hz)

_TRIM_CACHE = {}


class PlantError(Exception):
    """A bad request or configuration; the message is one line."""


def _is_number(v):
    """A finite JSON number (not a bool, not an int beyond float range)."""
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        return False
    try:
        return math.isfinite(v)
    except OverflowError:
        return False


def _new_fdm():
    fdm = jsbsim.FGFDMExec(None)
    fdm.set_debug_level(0)
    fdm.set_aircraft_path(AIRCRAFT_DIR)
    fdm.set_engine_path(os.path.join(AIRCRAFT_DIR, "zagi", "engine"))
    fdm.set_systems_path(os.path.join(AIRCRAFT_DIR, "zagi", "systems"))
    if not fdm.load_model("zagi"):
        raise PlantError("cannot load the JSBSim model aircraft/zagi/zagi.xml")
    fdm.set_dt(DT_S)
    return fdm


def _set_ic(fdm, altitude_m, airspeed_mps, psi_true_deg, roll_rad, theta_rad, alpha_rad, wind):
    """Initial condition: attitude, the wind, and the ground velocity that gives true airspeed
    airspeed_mps at angle of attack alpha_rad and no sideslip (JSBSim's own ic/vt with a wind
    set does not give that)."""
    speed, from_deg = wind
    fdm["ic/lat-geod-deg"] = 0.0
    fdm["ic/long-gc-deg"] = 0.0
    fdm["ic/terrain-elevation-ft"] = 0.0
    fdm["ic/h-agl-ft"] = altitude_m / FT
    fdm["ic/psi-true-deg"] = psi_true_deg
    fdm["ic/theta-deg"] = math.degrees(theta_rad)
    fdm["ic/phi-deg"] = math.degrees(roll_rad)
    # JSBSim's ic/vw-dir-deg is where the wind blows to (set the magnitude first).
    fdm["ic/vw-mag-fps"] = speed / FT
    fdm["ic/vw-dir-deg"] = (from_deg + 180.0) % 360.0
    wn = -speed * math.cos(math.radians(from_deg))
    we = -speed * math.sin(math.radians(from_deg))
    u, w = airspeed_mps * math.cos(alpha_rad), airspeed_mps * math.sin(alpha_rad)
    ph, th, ps = roll_rad, theta_rad, math.radians(psi_true_deg)
    cph, sph, cth, sth, cps, sps = math.cos(ph), math.sin(ph), math.cos(th), math.sin(th), math.cos(ps), math.sin(ps)
    # body (u, 0, w) to NED
    n = cth * cps * u + (cph * sth * cps + sph * sps) * w
    e = cth * sps * u + (cph * sth * sps - sph * cps) * w
    d = -sth * u + cph * cth * w
    fdm["ic/vn-fps"] = (n + wn) / FT
    fdm["ic/ve-fps"] = (e + we) / FT
    fdm["ic/vd-fps"] = d / FT


def trim(altitude_m, airspeed_mps):
    """Wings-level trim of the airframe under its autopilot: pitch, angle of attack, elevator,
    aileron (against the propeller torque) and throttle after 30 s of hold in still air from a
    nearby guess. Deterministic; cached."""
    key = (round(altitude_m, 3), round(airspeed_mps, 4))
    if key in _TRIM_CACHE:
        return _TRIM_CACHE[key]
    fdm = _new_fdm()
    _set_ic(fdm, altitude_m, airspeed_mps, 0.0, 0.0, math.radians(4.1), math.radians(4.1), (0.0, 0.0))
    fdm.run_ic()
    fdm["propulsion/set-running"] = -1
    for k, v in (("ap/pitch-trim-rad", math.radians(4.1)), ("ap/elevator-trim-rad", -0.2),
                 ("ap/throttle-trim", 0.75), ("ap/altitude-setpoint-m", altitude_m),
                 ("ap/airspeed-setpoint-mps", airspeed_mps), ("ap/roll-setpoint-rad", 0.0),
                 ("ap/engage", 1.0)):
        fdm[k] = v
    for _ in range(int(round(30.0 / DT_S))):
        fdm.run()
    out = {
        "theta_rad": fdm["attitude/theta-rad"],
        "alpha_deg": fdm["aero/alpha-deg"],
        "elevator_rad": fdm["ap/elevator-cmd-rad"],
        "aileron_rad": fdm["ap/aileron-cmd-rad"],
        "throttle": fdm["ap/throttle-cmd"],
        "rpm": fdm["propulsion/engine/propeller-rpm"],
    }
    _TRIM_CACHE[key] = out
    return out


def parse_wind(text):
    """'SPEED@FROM' (m/s, degrees the wind comes from, clockwise from north) -> (speed, from)."""
    try:
        s, d = text.split("@")
        speed, from_deg = float(s), float(d)
    except ValueError:
        raise PlantError("wind must be SPEED@FROM_DEG (e.g. 5@270), got '%s'" % text) from None
    check_wind((speed, from_deg))
    return speed, from_deg


def check_wind(wind):
    speed, from_deg = wind
    if not (_is_number(speed) and 0.0 <= speed <= 15.0):
        raise PlantError("wind speed must be in [0, 15] m/s, got %r" % speed)
    if not (_is_number(from_deg) and -360.0 <= from_deg <= 360.0):
        raise PlantError("wind direction must be in [-360, 360] deg, got %r" % from_deg)


class Aircraft:
    """One Zagi in its own JSBSim instance, holding its initial altitude and airspeed and
    tracking the roll setpoint it is given."""

    def __init__(self, x_m=0.0, y_m=0.0, altitude_m=200.0, heading_rad=0.0, airspeed_mps=18.0,
                 roll_rad=0.0, wind=(0.0, 0.0), turbulence="none", seed=1, aircraft_id=0, gains=None, gust=None):
        """gust: None, or gust(x_m, y_m, altitude_m, t_s) -> (east, north, up) m/s, the gust the
        aircraft flies through (then turbulence must be "none": JSBSim's own is off)."""
        if not isinstance(turbulence, str) or turbulence not in TURBULENCE:
            raise PlantError("turbulence must be one of %s, got %s" % ("/".join(TURBULENCE), json.dumps(turbulence)[:40]))
        check_wind(wind)
        for name, v, lo, hi in (("altitude_m", altitude_m, 20.0, 3000.0), ("airspeed_mps", airspeed_mps, 12.0, 25.0),
                                ("roll_rad", roll_rad, -0.8, 0.8), ("x_m", x_m, -1e7, 1e7), ("y_m", y_m, -1e7, 1e7),
                                ("heading_rad", heading_rad, -100.0, 100.0)):
            if not (_is_number(v) and lo <= v <= hi):
                raise PlantError("%s must be a number in [%g, %g], got %r" % (name, lo, hi, v))
        if not (not isinstance(seed, bool) and isinstance(seed, int) and 0 <= seed < 2**31):
            raise PlantError("seed must be an integer in [0, 2^31), got %r" % (seed,))
        self.id = aircraft_id
        t = trim(altitude_m, airspeed_mps)
        self.fdm = fdm = _new_fdm()
        w20_kt, index = TURBULENCE[turbulence]
        fdm["simulation/randomseed"] = seed
        fdm["atmosphere/randomseed"] = seed
        _set_ic(fdm, altitude_m, airspeed_mps, math.degrees(math.pi / 2.0 - heading_rad) % 360.0, roll_rad,
                t["theta_rad"], math.radians(t["alpha_deg"]), wind)
        fdm.run_ic()
        if index:
            fdm["atmosphere/turb-type"] = 3
            fdm["atmosphere/turbulence/milspec/windspeed_at_20ft_AGL-fps"] = w20_kt * KT / FT
            fdm["atmosphere/turbulence/milspec/severity"] = index
        fdm["propulsion/set-running"] = -1
        for k, v in (("ap/pitch-trim-rad", t["theta_rad"]), ("ap/elevator-trim-rad", t["elevator_rad"]),
                     ("ap/aileron-trim-rad", t["aileron_rad"]), ("ap/throttle-trim", t["throttle"]), ("ap/altitude-setpoint-m", altitude_m),
                     ("ap/airspeed-setpoint-mps", airspeed_mps), ("ap/roll-setpoint-rad", roll_rad),
                     ("ap/engage", 1.0)):
            fdm[k] = v
        for k, v in (gains or {}).items():   # tuning runs only (autopilot_steps.py --gain)
            fdm["ap/gain/" + k] = v
        # Spin the propeller up and let the servos reach their trim with the aircraft frozen at
        # its initial state (JSBSim starts a propeller at 0 rpm): 1 s with the equations of
        # motion off. Time, position and the flight start after it.
        fdm["simulation/models/FGPropagate/enabled"] = 0
        for _ in range(int(round(1.0 / DT_S))):
            fdm.run()
        fdm["simulation/models/FGPropagate/enabled"] = 1
        self.x_m, self.y_m = float(x_m), float(y_m)
        self.steps = 0
        self.roll_setpoint_rad = float(roll_rad)
        self.gust = gust
        self._vel = self._ground_velocity()

    def _set_gust(self):
        ge, gn, gu = self.gust(self.x_m, self.y_m, self.fdm["position/h-agl-ft"] * FT, self.t_s)
        self.fdm["atmosphere/gust-east-fps"] = ge / FT
        self.fdm["atmosphere/gust-north-fps"] = gn / FT
        self.fdm["atmosphere/gust-down-fps"] = -gu / FT

    def _ground_velocity(self):
        return self.fdm["velocities/v-east-fps"] * FT, self.fdm["velocities/v-north-fps"] * FT

    @property
    def t_s(self):
        return self.steps * DT_S

    def step(self, n=1):
        """n JSBSim steps; the position integrates the ground velocity (trapezoid)."""
        fdm = self.fdm
        for _ in range(n):
            if self.gust is not None and self.steps % GUST_EVERY == 0:
                self._set_gust()
            if not fdm.run():
                raise PlantError("JSBSim stopped on aircraft %d at t = %.3f s" % (self.id, self.t_s))
            ve, vn = self._ground_velocity()
            self.x_m += 0.5 * DT_S * (ve + self._vel[0])
            self.y_m += 0.5 * DT_S * (vn + self._vel[1])
            self._vel = (ve, vn)
            self.steps += 1

    def set_roll_setpoint(self, roll_rad):
        if not (_is_number(roll_rad) and abs(roll_rad) <= 1.0):
            raise PlantError("roll setpoint of aircraft %d must be a number in [-1, 1] rad, got %r"
                             % (self.id, roll_rad))
        self.roll_setpoint_rad = float(roll_rad)
        self.fdm["ap/roll-setpoint-rad"] = self.roll_setpoint_rad

    @property
    def roll_rad(self):
        return self.fdm["attitude/phi-rad"]

    def state(self):
        f = self.fdm
        ve, vn = self._vel
        return {
            "id": self.id,
            "t_s": self.t_s,
            "x_m": self.x_m,
            "y_m": self.y_m,
            "altitude_m": f["position/h-agl-ft"] * FT,
            "heading_rad": wrap_pi(math.pi / 2.0 - f["attitude/psi-rad"]),
            "course_rad": math.atan2(vn, ve),
            "roll_rad": f["attitude/phi-rad"],
            "pitch_rad": f["attitude/theta-rad"],
            "airspeed_mps": f["velocities/vt-fps"] * FT,
            "groundspeed_mps": math.hypot(ve, vn),
            "roll_setpoint_rad": self.roll_setpoint_rad,
        }


def _aircraft_init(i, a):
    """(id, keyword arguments of Aircraft) of the initial state aircraft[i] of a request."""
    if not isinstance(a, dict):
        raise PlantError("aircraft[%d] must be an object" % i)
    unknown = set(a) - {"id", "x_m", "y_m", "altitude_m", "heading_rad", "airspeed_mps", "roll_rad"}
    if unknown:
        raise PlantError("aircraft[%d]: unknown field '%s'" % (i, sorted(unknown)[0]))
    kw = {k: a[k] for k in ("x_m", "y_m", "altitude_m", "heading_rad", "airspeed_mps", "roll_rad") if k in a}
    aid = a.get("id", i)
    if not (not isinstance(aid, bool) and isinstance(aid, int) and 0 <= aid < 2**31):
        raise PlantError("aircraft[%d]: id must be an integer >= 0" % i)
    return aid, kw


class Plant:
    """N aircraft flown lock-step: step() gives every aircraft its roll setpoint and flies all of
    them through step_s seconds."""

    def __init__(self, aircraft, seed=1, wind=(0.0, 0.0), turbulence="none", step_s=2.0, samples_per_step=1,
                 turbulence_field="independent"):
        if not (_is_number(step_s) and 0.05 <= step_s <= 60.0):
            raise PlantError("step_s must be in [0.05, 60] s, got %r" % (step_s,))
        n = int(round(step_s / DT_S))
        if abs(n * DT_S - step_s) > 1e-9:
            raise PlantError("step_s must be a whole number of JSBSim steps of 1/120 s, got %r" % (step_s,))
        if not (not isinstance(samples_per_step, bool) and isinstance(samples_per_step, int)
                and 1 <= samples_per_step <= n and n % samples_per_step == 0):
            raise PlantError("samples_per_step must divide the %d JSBSim steps of a decision step" % n)
        if not (isinstance(aircraft, list) and 1 <= len(aircraft) <= 64):
            raise PlantError("aircraft must be a list of 1..64 initial states")
        if not (not isinstance(seed, bool) and isinstance(seed, int) and 0 <= seed < 2**31):
            raise PlantError("seed must be an integer in [0, 2^31), got %r" % (seed,))
        if turbulence_field not in TURBULENCE_FIELDS:
            raise PlantError("turbulence_field must be one of %s, got %s"
                             % ("/".join(TURBULENCE_FIELDS), json.dumps(turbulence_field)[:40]))
        self.steps_per_decision = n
        self.samples_per_step = samples_per_step
        init = [_aircraft_init(i, a) for i, a in enumerate(aircraft)]
        gust, field = None, None
        if turbulence != "none" and turbulence_field == "field":
            if turbulence not in gust_field.W20_KT:
                raise PlantError("turbulence must be one of %s, got %s" % ("/".join(TURBULENCE), json.dumps(turbulence)[:40]))
            check_wind(wind)
            alt = [kw.get("altitude_m", 200.0) for _, kw in init]
            alt = [h for h in alt if _is_number(h)] or [200.0]
            field = gust_field.GustField(turbulence, seed, sum(alt) / len(alt), wind)
            gust, turbulence = field.sample, "none"
        self.field = field
        self.aircraft = []
        for i, (aid, kw) in enumerate(init):
            # Each aircraft its own turbulence stream, from the plant seed and its place (shared:
            # every aircraft the first one's).
            place = 0 if turbulence_field == "shared" else i
            sub = (seed * 1000003 + 7919 * (place + 1)) % (2**31 - 1)
            self.aircraft.append(Aircraft(wind=wind, turbulence=turbulence, seed=sub, aircraft_id=aid, gust=gust, **kw))

    def states(self):
        return [a.state() for a in self.aircraft]

    def step(self, roll_setpoints_rad):
        if not (isinstance(roll_setpoints_rad, list) and len(roll_setpoints_rad) == len(self.aircraft)):
            raise PlantError("roll_setpoints_rad must be a list of %d numbers" % len(self.aircraft))
        for a, r in zip(self.aircraft, roll_setpoints_rad):
            a.set_roll_setpoint(r)
        per = self.steps_per_decision // self.samples_per_step
        samples = []
        for _ in range(self.samples_per_step):
            for a in self.aircraft:
                a.step(per)
            samples.append(self.states())
        return samples


def _reply(out, obj):
    out.write(json.dumps(obj, allow_nan=False) + "\n")
    out.flush()


def _init(req):
    wind = req.get("wind", {"speed_mps": 0.0, "from_deg": 0.0})
    if not isinstance(wind, dict) or set(wind) - {"speed_mps", "from_deg"}:
        raise PlantError("wind must be {\"speed_mps\": S, \"from_deg\": D}")
    w = (wind.get("speed_mps", 0.0), wind.get("from_deg", 0.0))
    if not all(_is_number(v) for v in w):
        raise PlantError("wind speed_mps and from_deg must be numbers")
    unknown = set(req) - {"op", "seed", "wind", "turbulence", "turbulence_field", "step_s", "samples_per_step", "aircraft"}
    if unknown:
        raise PlantError("init: unknown field '%s'" % sorted(unknown)[0])
    return Plant(req.get("aircraft"), seed=req.get("seed", 1), wind=w, turbulence=req.get("turbulence", "none"),
                 step_s=req.get("step_s", 2.0), samples_per_step=req.get("samples_per_step", 1),
                 turbulence_field=req.get("turbulence_field", "independent"))


def serve(inp, out):
    """The plant protocol (docs/jsbsim.md). Returns the exit status: 0 after quit or end of
    input, 2 after a bad request (an error reply is sent first)."""
    plant = None
    for lineno, line in enumerate(inp, 1):
        if not line.strip():
            continue
        try:
            try:
                req = json.loads(line)
            except ValueError as e:
                raise PlantError("line %d is not JSON: %s" % (lineno, e)) from None
            if not isinstance(req, dict) or not isinstance(req.get("op"), str):
                raise PlantError("line %d: a request is an object with a string field op" % lineno)
            op = req["op"]
            if op == "init":
                plant = _init(req)
                _reply(out, {"ok": True, "t_s": 0.0, "aircraft": plant.states()})
            elif op == "step":
                if plant is None:
                    raise PlantError("step before init")
                if set(req) - {"op", "roll_setpoints_rad"}:
                    raise PlantError("step: unknown field '%s'" % sorted(set(req) - {"op", "roll_setpoints_rad"})[0])
                samples = plant.step(req.get("roll_setpoints_rad"))
                rep = {"ok": True, "t_s": samples[-1][0]["t_s"], "aircraft": samples[-1]}
                if len(samples) > 1:
                    rep["samples"] = samples
                _reply(out, rep)
            elif op == "quit":
                _reply(out, {"ok": True})
                return 0
            else:
                raise PlantError("unknown op '%s' (init, step, quit)" % op[:40])
        except PlantError as e:
            _reply(out, {"ok": False, "error": str(e)})
            sys.stderr.write("flock-jsbsim: error: %s\n" % e)
            return cli.EXIT_BAD_INPUT
    return 0


def main(argv=None):
    ap = cli.Parser(prog="flock-jsbsim", description=(
        "The JSBSim plant: N Zagi flying wings under their autopilots, lock-step. Reads one JSON "
        "request per line on stdin, writes one JSON reply per line on stdout (docs/jsbsim.md)."))
    ap.parse_args(argv)
    # The protocol owns stdout; anything else written there (JSBSim's C++ messages) goes to stderr.
    proto = os.fdopen(os.dup(1), "w", buffering=1)
    os.dup2(2, 1)
    sys.stdout = sys.stderr
    return serve(sys.stdin, proto)


if __name__ == "__main__":
    sys.exit(main())
