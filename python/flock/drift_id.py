"""flock-rollid drift: how much the air moves two aircraft apart (docs/jsbsim.md, "Drift
identification").

From JSBSim flights of a leader and a follower in the plant (flock.jsbsim): each
2 s step, each aircraft's drift is its ground displacement minus the air-relative chord
(airspeed x time along the mean heading of a constant-rate turn, the estimate flock-follower's
drift feedback makes); the relative drift is the follower's minus the leader's. Estimated, with
95 % confidence intervals:
  airspeed_sigma_mps   the spread of each aircraft's airspeed over the steps (chi-square interval);
  drift_sigma_m        the standard deviation of the relative drift per step and axis (chi-square
                       interval with the effective sample size of a lag-1 correlated series);
  drift_lag1           the correlation of a step's relative drift with the next step's (Bartlett's
                       variance (1 - r^2) / n of a lag-1 autocorrelation).
They are written as a flockgen config fragment (flockgen solve -c FILE): [dynamics]
airspeed_sigma_mps and drift_sigma_m, the rest as comments.
"""
import math
import os
import random
import sys

import numpy as np

from flock import angles, cli, files

MIN_STEPS = 30            # fewer steps give no useful interval


class DriftError(cli.Refusal):
    """Refused input (bad input data by default, EXIT_USAGE for an option) or a failed run; one line."""


def step_drift(s0, s1):
    """Drift (x, y) in m of one aircraft over a step, from its states at the two ends."""
    dt = s1["t_s"] - s0["t_s"]
    turn = angles.wrap_pi(s1["heading_rad"] - s0["heading_rad"])
    mean = s0["heading_rad"] + 0.5 * turn
    chord = 0.5 * (s0["airspeed_mps"] + s1["airspeed_mps"]) * dt * (math.sin(0.5 * turn) / (0.5 * turn)
                                                                   if abs(turn) > 1e-9 else 1.0)
    return s1["x_m"] - s0["x_m"] - chord * math.cos(mean), s1["y_m"] - s0["y_m"] - chord * math.sin(mean)


def _chi2_interval(var, dof):
    """95 % interval of a standard deviation from a sample variance with dof degrees of freedom
    (Wilson-Hilferty approximation of the chi-square quantiles)."""
    def q(p_z):
        return dof * (1 - 2 / (9 * dof) + p_z * math.sqrt(2 / (9 * dof))) ** 3
    return math.sqrt(var * dof / q(1.96)), math.sqrt(var * dof / q(-1.96))


def estimate(airspeeds, drifts):
    """airspeeds: per aircraft a list of airspeeds (m/s) at the step ends; drifts: (n, 2) relative
    drift per step (m), in time order, a row of NaN where a step has no measurement (the lag-1
    correlation pairs only neighbouring steps that both have one). Returns the figures with their
    intervals."""
    d = np.asarray(drifts, float)
    ok = np.all(np.isfinite(d), 1) if d.ndim == 2 else np.zeros(0, bool)
    n = int(ok.sum())
    if d.ndim != 2 or n < MIN_STEPS:
        raise DriftError("too short: %d steps, at least %d are needed" % (n, MIN_STEPS))
    a = [np.asarray(v, float) for v in airspeeds]
    a = [v[np.isfinite(v)] for v in a]
    if any(len(v) < 2 for v in a):
        raise DriftError("too short: fewer than 2 airspeeds of an aircraft")
    sa = [float(np.std(v, ddof=1)) for v in a]
    sa_all = float(np.sqrt(np.mean(np.square(sa))))
    dof_a = sum(len(v) - 1 for v in a)
    x = np.where(ok[:, None], d - d[ok].mean(0), 0.0)
    pair = ok[1:] & ok[:-1]
    if pair.sum() < MIN_STEPS // 2:
        raise DriftError("too short: %d pairs of neighbouring steps, at least %d are needed"
                         % (int(pair.sum()), MIN_STEPS // 2))
    var = float(np.sum(x * x) / (2 * n))
    r = float(np.sum((x[1:] * x[:-1])[pair]) / (2 * int(pair.sum())) / var) if var > 0 else 0.0  # both axes pooled
    rc = min(max(r, -0.99), 0.99)
    sr = math.sqrt((1 - rc**2) / (2 * int(pair.sum())))  # Bartlett: var r1 = (1 - rho^2) / n per axis
    n_eff = max(2.0, 2 * n * (1 - max(rc, 0.0)) / (1 + max(rc, 0.0)))
    return {
        "steps": n, "skipped": int(len(ok) - n),
        "airspeed_sigma_mps": sa_all, "airspeed_sigma_ci": _chi2_interval(sa_all**2, dof_a),
        "drift_sigma_m": math.sqrt(var), "drift_sigma_ci": _chi2_interval(var, n_eff - 1),
        "drift_rms_m": float(np.sqrt(np.mean(np.sum(d[ok] * d[ok], 1)))),
        "drift_lag1": r, "drift_lag1_ci": (max(-1.0, r - 1.96 * sr), min(1.0, r + 1.96 * sr)),
    }


def fly_jsbsim(minutes, seed, turbulence, field, wind, separation_m=60.0):
    """A leader and a follower separation_m behind it, flying the same random roll schedule
    (the paper's U(r) every 2 s within +-30 deg), in the plant. Returns (airspeeds, drifts)."""
    from flock import jsbsim as fj
    ac = [{"id": 0, "x_m": 0.0, "y_m": 0.0, "altitude_m": 200.0, "heading_rad": 0.0},
          {"id": 1, "x_m": -separation_m, "y_m": 0.0, "altitude_m": 200.0, "heading_rad": 0.0}]
    try:
        plant = fj.Plant(ac, seed=seed, wind=wind, turbulence=turbulence, turbulence_field=field)
    except fj.PlantError as e:  # --turbulence, --turbulence-field
        raise DriftError(str(e), cli.EXIT_USAGE) from None
    rng = random.Random(seed)
    steps = int(round(minutes * 30))
    prev = plant.states()
    speeds = [[], []]
    drifts = []
    c = 0
    for _ in range(steps):
        c += rng.choice([k for k in (-1, 0, 1) if abs(c + k) <= 3])
        now = plant.step([math.radians(10 * c)] * 2)[-1]
        (lx, ly), (fx, fy) = step_drift(prev[0], now[0]), step_drift(prev[1], now[1])
        drifts.append((fx - lx, fy - ly))
        for i in range(2):
            speeds[i].append(now[i]["airspeed_mps"])
        prev = now
    return speeds, drifts


# ----------------------------------------------------------------------------- DataFlash logs

# The messages read, by ArduPilot's field names; a name ending in ? may be absent.
DF_COLUMNS = {
    "GPS": ("TimeUS", "I?", "Status", "GMS", "GWk", "Spd", "GCrs"),
    "ARSP": ("TimeUS", "I?", "Airspeed"),
    "CTUN": ("TimeUS", "As?", "E2T?"),
    "ATT": ("TimeUS", "Yaw"),
}
GPS_3D_FIX = 3            # GPS.Status: 3D fix or better
MAX_SAMPLE_GAP_S = 1.0    # a step with a longer gap in any stream has no measurement
BOUNDARY_TOL_S = 1e-3     # a sample this close before a step's start (time-stamp rounding) is in it
WEEK_S = 604800.0


def _series(t, what, name):
    """Checks the time stamps of one message stream (finite, never backwards)."""
    bad = np.flatnonzero(~np.isfinite(t))
    if bad.size:
        raise DriftError("%s: non-finite %s time stamp at message %d" % (what, name, bad[0]))
    back = np.flatnonzero(np.diff(t) < 0)
    if back.size:
        raise DriftError("%s: %s time goes backwards at message %d" % (what, name, back[0] + 1))


def _instance0(m):
    """Only the first sensor of a type that logs an instance number (I)."""
    if "I" in m and np.any(np.isfinite(m["I"])):
        keep = m["I"] == 0
        return {k: v[keep] for k, v in m.items()}
    return m


def read_log(path):
    """One aircraft's log: its streams on GPS time (s). Returns a dict with gps_t, vg (east,
    north, m/s), fix, air_t, tas (true airspeed, m/s), att_t, yaw (rad, unwrapped)."""
    from flock import rollid
    what = "dataflash log '%s'" % path
    want = {k: tuple(c.rstrip("?") for c in v) for k, v in DF_COLUMNS.items()}
    try:
        msgs = rollid.read_dataflash_messages(path, want, what, optional={
            k: tuple(c[:-1] for c in v if c.endswith("?")) for k, v in DF_COLUMNS.items()})
    except rollid.RollIdError as e:
        raise DriftError(str(e), e.code) from None
    if "GPS" not in msgs:
        raise DriftError("%s: no GPS messages" % what)
    if "ATT" not in msgs:
        raise DriftError("%s: no ATT messages (the heading)" % what)
    gps, att = _instance0(msgs["GPS"]), msgs["ATT"]
    if "ARSP" in msgs:
        air = _instance0(msgs["ARSP"])
        air_t, speed = air["TimeUS"], air["Airspeed"]
    elif "CTUN" in msgs and np.any(np.isfinite(msgs["CTUN"]["As"])):
        air_t, speed = msgs["CTUN"]["TimeUS"], msgs["CTUN"]["As"]
    else:
        raise DriftError("%s: no airspeed (no ARSP messages, no CTUN.As)" % what)
    for name, t in (("GPS", gps["TimeUS"]), ("ATT", att["TimeUS"]), ("airspeed", air_t)):
        _series(t, what, name)
    fix = (gps["Status"] >= GPS_3D_FIX) & (gps["GWk"] > 0) & np.isfinite(gps["Spd"]) & np.isfinite(gps["GCrs"])
    if not fix.any():
        raise DriftError("%s: no GPS message with a 3D fix and GPS time" % what)
    offset = float(np.median(gps["GWk"][fix] * WEEK_S + gps["GMS"][fix] * 1e-3 - gps["TimeUS"][fix] * 1e-6))
    tas = np.asarray(speed, float)
    ctun = msgs.get("CTUN")
    if ctun is not None and np.any(np.isfinite(ctun["E2T"])):   # airspeed sensors give EAS
        ok = np.isfinite(ctun["E2T"])
        tas = tas * np.interp(air_t, ctun["TimeUS"][ok], ctun["E2T"][ok])
    crs = np.radians(gps["GCrs"])
    return {
        "gps_t": gps["TimeUS"] * 1e-6 + offset, "fix": fix,
        "vg": np.stack([gps["Spd"] * np.sin(crs), gps["Spd"] * np.cos(crs)], 1),
        "air_t": air_t * 1e-6 + offset, "tas": tas,
        "att_t": att["TimeUS"] * 1e-6 + offset, "yaw": np.unwrap(np.radians(att["Yaw"])),
    }


def _covered(t, lo, hi):
    """Index range of the samples t in [lo, hi), or None when a gap of more than
    MAX_SAMPLE_GAP_S (the window's edges included) leaves part of it unmeasured."""
    i, j = np.searchsorted(t, lo - BOUNDARY_TOL_S), np.searchsorted(t, hi - BOUNDARY_TOL_S)
    if j - i < 2:
        return None
    edges = np.concatenate(([lo], t[i:j], [hi]))
    return (i, j) if np.max(np.diff(edges)) <= MAX_SAMPLE_GAP_S else None


def step_winds(log, t0, n, step_s, min_airspeed):
    """Per step k of [t0 + k step_s, t0 + (k + 1) step_s): the mean GPS ground velocity minus
    the mean air velocity (true airspeed along the heading), the wind the aircraft flew in
    (NaN where a stream has a gap, the fix is not 3D or the aircraft is not flying), and the
    airspeed at the step's end."""
    wind = np.full((n, 2), np.nan)
    speed_end = np.full(n, np.nan)
    for k in range(n):
        lo, hi = t0 + k * step_s, t0 + (k + 1) * step_s
        g, a, s = _covered(log["gps_t"], lo, hi), _covered(log["att_t"], lo, hi), _covered(log["air_t"], lo, hi)
        if g is None or a is None or s is None or not log["fix"][g[0]:g[1]].all():
            continue
        ta = log["att_t"][a[0]:a[1]]
        tas = np.interp(ta, log["air_t"], log["tas"])
        if not np.all(np.isfinite(tas)) or np.mean(tas) < min_airspeed:
            continue
        yaw = log["yaw"][a[0]:a[1]]
        va = np.stack([tas * np.sin(yaw), tas * np.cos(yaw)], 1).mean(0)
        wind[k] = log["vg"][g[0]:g[1]].mean(0) - va
        speed_end[k] = np.interp(hi, log["air_t"], log["tas"])
    return wind, speed_end


def from_dataflash(paths, step_s=2.0, min_airspeed=5.0):
    """One log: the aircraft's own drift per step (its wind minus the log's mean wind, times the
    step); two logs: the relative drift, the second aircraft's minus the first's, on their
    common GPS time. Returns (airspeeds, drifts)."""
    logs = [read_log(p) for p in paths]
    t0 = max(float(lg["gps_t"][lg["fix"]][0]) for lg in logs)
    t1 = min(float(lg["gps_t"][lg["fix"]][-1]) for lg in logs)
    n = int(math.floor((t1 - t0) / step_s + 1e-9))
    if n < MIN_STEPS:
        span = ("the logs overlap %.1f s of GPS time" % max(0.0, t1 - t0) if len(logs) > 1
                else "%.1f s of GPS fix" % max(0.0, t1 - t0))
        raise DriftError("too short: %s, %d steps of %g s; at least %d are needed" % (span, max(n, 0), step_s, MIN_STEPS))
    per = [step_winds(lg, t0, n, step_s, min_airspeed) for lg in logs]
    if len(per) == 1:
        w = per[0][0]
        drifts = (w - np.nanmean(w, 0)) * step_s if np.isfinite(w).any() else w
    else:
        drifts = (per[1][0] - per[0][0]) * step_s
    return [p[1] for p in per], drifts


def fragment(res, source):
    """The flockgen config fragment (TOML) of an estimate."""
    def ci(k):
        lo, hi = res[k + "_ci"]
        return "[%.3g, %.3g]" % (lo, hi)
    return ("# flock-rollid drift: %s\n"
            "# %d steps; 95 %% confidence intervals in the comments\n"
            "# %s drift per step: rms %.3g m (both axes); lag-1 correlation %.3f %s\n"
            "[dynamics]\n"
            "airspeed_sigma_mps = %.4g   # %s\n"
            "drift_sigma_m = %.4g   # per axis and step, %s\n"
            % (source, res["steps"], "own" if res.get("own") else "relative", res["drift_rms_m"], res["drift_lag1"],
               ci("drift_lag1"), res["airspeed_sigma_mps"], ci("airspeed_sigma"), res["drift_sigma_m"], ci("drift_sigma")))


JSBSIM_DEFAULTS = {"minutes": 30.0, "seed": 1, "turbulence": "moderate", "turbulence_field": "field",
                   "wind": "5@270"}


def _write(args, res, source):
    text = fragment(res, source)
    try:
        files.write_text(args.output, text)
    except OSError as e:
        raise DriftError("cannot write '%s': %s" % (args.output, e.strerror), cli.EXIT_IO) from None
    sys.stdout.write(text)
    print("flock-rollid: wrote %s" % args.output)
    return 0


def run_dataflash(args):
    """flock-rollid drift --dataflash LOG [--dataflash LOG2]."""
    given = [k for k in JSBSIM_DEFAULTS if getattr(args, k) is not None]
    if given:
        raise DriftError("--%s is for JSBSim flights, not with --dataflash" % given[0].replace("_", "-"),
                         cli.EXIT_USAGE)
    if len(args.dataflash) > 2:
        raise DriftError("--dataflash at most twice (one aircraft, or a pair)", cli.EXIT_USAGE)
    speeds, drifts = from_dataflash(args.dataflash, args.step, args.min_airspeed)
    res = estimate(speeds, drifts)
    names = [os.path.basename(p) for p in args.dataflash]
    if len(names) == 1:
        res["own"] = True
        source = ("DataFlash log %s: one aircraft's own drift (its wind minus the log's mean wind); the relative "
                  "drift of two aircraft lies between 0 (shared gusts) and 1.41 times it (unshared)" % names[0])
    else:
        source = "DataFlash logs %s and %s: the relative drift of the second aircraft to the first" % tuple(names)
    if res["skipped"]:
        source += "; %d steps without a measurement left out" % res["skipped"]
    return _write(args, res, source)


def run(args):
    """flock-rollid drift (args from flock.rollid's parser)."""
    if args.dataflash:
        return run_dataflash(args)
    for k, v in JSBSIM_DEFAULTS.items():
        if getattr(args, k) is None:
            setattr(args, k, v)
    from flock import jsbsim as fj
    try:
        wind = fj.parse_wind(args.wind)
    except fj.PlantError as e:
        raise DriftError(str(e), cli.EXIT_USAGE) from None
    if not (1.0 <= args.minutes <= 600.0):
        raise DriftError("--minutes must be in [1, 600]", cli.EXIT_USAGE)
    speeds, drifts = fly_jsbsim(args.minutes, args.seed, args.turbulence, args.turbulence_field, wind)
    res = estimate(speeds, drifts)
    source = ("JSBSim, %g min, seed %d, turbulence %s on %s, wind %g m/s from %g deg"
              % (args.minutes, args.seed, args.turbulence, args.turbulence_field, wind[0], wind[1]))
    return _write(args, res, source)
