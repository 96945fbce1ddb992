#!/usr/bin/env python3
"""flock-rollid: roll-response identification. Writes the roll-data HDF5 that flockgen reads
(docs/roll-data.md) from one of three sources (docs/jsbsim.md, "Roll-response identification"):

  jsbsim     Monte Carlo runs of the Zagi (aircraft/zagi) under its autopilot in JSBSim, the
             paper's procedure: the roll setpoint changes every step to a uniformly random member
             of U(r) = {r - 10, r, r + 10} deg within +-30 deg, turbulence on;
  dataflash  an ArduPilot DataFlash log (.bin): desired (DesRoll) vs achieved (Roll) roll of the
             ATT messages, read with pymavlink's DFReader;
  csv        a CSV file of time, roll setpoint, roll.

A log or CSV is cut into decision windows anchored at each setpoint change: a window of step_s
after a change is filed under the change (decrease, hold or increase by one command step), and
while the setpoint then holds, every further step_s starts a hold window. Each window is
e(tau) = roll(t0 + tau) - setpoint, sampled every dt_s. Data with non-finite values, time going
backwards, gaps, a sample rate below 1/dt_s or too few trajectories per family are refused with
one line on stderr and exit status 2.
"""
import contextlib
import csv
import io
import math
import os
import random
import sys
import tempfile

import numpy as np

from flock import cli, programs

FAMILIES = ("decrease", "hold", "increase")
GRID_TOL_DEG = 0.5        # a setpoint within this of the command grid is on it
MAX_ROWS = 20_000_000


class RollIdError(cli.Refusal):
    """Refused input or a failed run; the message is one line."""


def _show(text, n=60):
    """Input bytes quoted in a message: printable, one line, at most n characters."""
    return "".join(c if c.isprintable() else "?" for c in str(text)[:n])


# ----------------------------------------------------------------------------- windows

def check_series(t, sp_deg, roll_deg, dt_s, what):
    """Finite values, strictly increasing time, a sample interval no longer than dt_s, no gaps
    (an interval over twice the median)."""
    t = np.asarray(t, dtype=float)
    if t.size < 3:
        raise RollIdError("%s: only %d samples" % (what, t.size))
    for name, a in (("time", t), ("roll setpoint", sp_deg), ("roll", roll_deg)):
        bad = np.flatnonzero(~np.isfinite(a))
        if bad.size:
            raise RollIdError("%s: non-finite %s at sample %d" % (what, name, bad[0]))
    d = np.diff(t)
    back = np.flatnonzero(d <= 0)
    if back.size:
        raise RollIdError("%s: time does not increase at sample %d (t = %.6f s)" % (what, back[0] + 1, t[back[0] + 1]))
    med = float(np.median(d))
    if med > dt_s * (1 + 1e-6):
        raise RollIdError("%s: wrong rate: samples every %.4f s (%.1f Hz), need at least %.1f Hz for dt %.4f s"
                          % (what, med, 1.0 / med, 1.0 / dt_s, dt_s))
    gap = np.flatnonzero(d > 2.0 * med + 1e-9)
    if gap.size:
        i = gap[0]
        raise RollIdError("%s: gap of %.3f s at t = %.3f s (median interval %.4f s)" % (what, d[i], t[i], med))
    return med


def cut_windows(t, sp_deg, roll_deg, step_s, dt_s, command_step_deg=10.0):
    """Trajectories per family (lists of arrays, radians) and counts of skipped windows."""
    t = np.asarray(t, dtype=float)
    sp = np.asarray(sp_deg, dtype=float)
    roll = np.asarray(roll_deg, dtype=float)
    q = np.round(sp / command_step_deg)
    on_grid = np.abs(sp - q * command_step_deg) <= GRID_TOL_DEG
    key = np.where(on_grid, q, np.nan)
    # change instants: the first sample of each new (or off-grid) setpoint level
    same = (key[1:] == key[:-1])
    idx = np.flatnonzero(~same) + 1
    changes = [(t[i], key[i - 1], key[i]) for i in idx]
    n_samples = int(round(step_s / dt_s)) + 1
    tol = 0.5 * float(np.median(np.diff(t)))
    fams = {f: [] for f in FAMILIES}
    skipped = {"setpoint changed inside": 0, "change of more than one step": 0, "off the command grid": 0}
    k = 0
    while k < len(changes):
        ts, prev, cur = changes[k]
        nxt = changes[k + 1][0] if k + 1 < len(changes) else math.inf
        while True:
            if ts + step_s > t[-1] + 1e-9:
                return fams, skipped
            if nxt < ts + step_s - tol:
                skipped["setpoint changed inside"] += 1
                break
            if not (np.isfinite(prev) and np.isfinite(cur)):
                skipped["off the command grid"] += 1
            elif abs(cur - prev) > 1:
                skipped["change of more than one step"] += 1
            else:
                tau = ts + dt_s * np.arange(n_samples)
                e = np.interp(tau, t, roll) - cur * command_step_deg
                fams[FAMILIES[int(cur - prev) + 1]].append(np.radians(e))
            if nxt <= ts + step_s + tol:
                break                      # the next window starts at the next change
            ts, prev = ts + step_s, cur    # the setpoint holds: a hold window
        k += 1
    return fams, skipped


def check_counts(fams, min_per_family, what):
    for f in FAMILIES:
        if len(fams[f]) < min_per_family:
            counts = ", ".join("%s %d" % (g, len(fams[g])) for g in FAMILIES)
            raise RollIdError("%s: too few trajectories: %s; need at least %d per family (--min-per-family)"
                              % (what, counts, min_per_family))


def roll_text(fams):
    """The trajectories in the text form flockgen roll-data reads (docs/roll-data.md): one per
    line, its family then its values in radians, each written so that it reads back exactly."""
    return "".join("%s %s\n" % (fam, " ".join(repr(float(v)) for v in e)) for fam in FAMILIES for e in fams[fam])


def write_h5(path, fams, dt_s, source):
    """Writes the roll-data HDF5 through flockgen roll-data, its one writer."""
    source = source.encode("ascii", "replace").decode("ascii")
    try:
        programs.run_flockgen(["roll-data", "-", "-o", path, "--dt", repr(float(dt_s)), "--source", source],
                              roll_text(fams))
    except OSError as e:
        raise RollIdError("cannot run flockgen: %s" % e, cli.EXIT_IO) from None


# ----------------------------------------------------------------------------- readers

def read_csv_bytes(data, what="csv", need_roll=True):
    """Header 'time_s,roll_setpoint_deg,roll_deg' (or the _rad pair), then one row per sample;
    lines starting with # are comments. Returns t, setpoint (deg), roll (deg). With need_roll
    False (flock-fit-leader) the header may also be 'time_s,roll_setpoint_deg' (or _rad), and
    roll is then None."""
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as e:
        raise RollIdError("%s: not UTF-8 text (byte %d)" % (what, e.start)) from None
    lines = (ln for ln in io.StringIO(text, newline=None) if ln.strip() and not ln.lstrip().startswith("#"))
    rows = csv.reader(lines)
    try:
        header = next(rows, None)
        if header is None:
            raise RollIdError("%s: empty (no header)" % what)
        header = [h.strip() for h in header]
        short = not need_roll and len(header) == 2
        if header == ["time_s", "roll_setpoint_deg", "roll_deg"] or (short and header[1] == "roll_setpoint_deg"
                                                                      and header[0] == "time_s"):
            scale = 1.0
        elif header == ["time_s", "roll_setpoint_rad", "roll_rad"] or (short and header[1] == "roll_setpoint_rad"
                                                                        and header[0] == "time_s"):
            scale = 180.0 / math.pi
        elif need_roll:
            raise RollIdError("%s: header must be time_s,roll_setpoint_deg,roll_deg (or the _rad pair), got '%s'"
                              % (what, _show(",".join(header), 80)))
        else:
            raise RollIdError("%s: header must be time_s,roll_setpoint_deg[,roll_deg] (or _rad), got '%s'"
                              % (what, _show(",".join(header), 80)))
        out = []
        for n, row in enumerate(rows, 2):
            if len(row) != len(header):
                raise RollIdError("%s: row %d has %d fields, expected %d" % (what, n, len(row), len(header)))
            try:
                vals = [float(v) for v in row]
            except ValueError:
                raise RollIdError("%s: row %d: not a number: '%s'" % (what, n, _show(",".join(row)))) from None
            if not all(math.isfinite(v) for v in vals):
                raise RollIdError("%s: row %d: non-finite value (NaN or infinity)" % (what, n))
            out.append(vals)
            if len(out) > MAX_ROWS:
                raise RollIdError("%s: more than %d rows" % (what, MAX_ROWS))
    except csv.Error as e:
        raise RollIdError("%s: malformed CSV: %s" % (what, _show(e, 100))) from None
    if not out:
        raise RollIdError("%s: no data rows" % what)
    a = np.asarray(out, dtype=float)
    return a[:, 0], a[:, 1] * scale, (a[:, 2] * scale if a.shape[1] == 3 else None)


@contextlib.contextmanager
def _captured_output():
    """Everything written to file descriptors 1 and 2 inside (pymavlink's Python and C parts
    print about damaged bytes) goes to a buffer; yields a function that returns it."""
    buf = tempfile.TemporaryFile()
    sys.stdout.flush()
    sys.stderr.flush()
    saved = (os.dup(1), os.dup(2))
    text = []
    try:
        os.dup2(buf.fileno(), 1)
        os.dup2(buf.fileno(), 2)
        yield lambda: text[0] if text else ""
    finally:
        sys.stdout.flush()
        sys.stderr.flush()
        os.dup2(saved[0], 1)
        os.dup2(saved[1], 2)
        os.close(saved[0])
        os.close(saved[1])
        buf.seek(0)
        text.append(buf.read(4096).decode("utf-8", "replace"))
        buf.close()


DF_HEAD = b"\xa3\x95"
DF_FMT = 128


def check_dataflash_framing(data, what):
    """Walks the records of a DataFlash log as its format defines them (0xA3 0x95 TYPE payload,
    the payload length from the type's earlier FMT record, FMT itself 89 bytes) and refuses a log
    that does not frame exactly: DFReader skips, stops or loops on such bytes without saying so."""
    import struct
    from pymavlink.DFReader import FORMAT_TO_STRUCT
    lengths = {DF_FMT: 89}
    off, n = 0, len(data)
    while off < n:
        if n - off < 3:
            raise RollIdError("%s: truncated: %d bytes after the last record" % (what, n - off))
        if data[off:off + 2] != DF_HEAD:
            raise RollIdError("%s: damaged: no record header at byte %d" % (what, off))
        typ = data[off + 2]
        if typ not in lengths:
            raise RollIdError("%s: damaged: record type %d at byte %d has no FMT before it" % (what, typ, off))
        size = lengths[typ]
        if off + size > n:
            raise RollIdError("%s: truncated: ends inside a record at byte %d" % (what, off))
        if typ == DF_FMT:
            ftype, flen = data[off + 3], data[off + 4]
            fmt = data[off + 9:off + 25].split(b"\0")[0].decode("ascii", "replace")
            try:
                want = 3 + struct.calcsize("<" + "".join(FORMAT_TO_STRUCT[c][0] for c in fmt))
            except (KeyError, struct.error):
                raise RollIdError("%s: damaged: FMT at byte %d has an unknown format '%s'"
                                  % (what, off, _show(fmt, 16))) from None
            if flen != want or (ftype == DF_FMT and flen != 89):
                raise RollIdError("%s: damaged: FMT at byte %d gives type %d length %d, its format '%s' needs %d"
                                  % (what, off, ftype, flen, _show(fmt, 16), want))
            lengths[ftype] = flen
        off += size


def read_dataflash_messages(path, columns, what=None, optional=None):
    """Columns of messages of an ArduPilot DataFlash log: columns maps a message type to the
    fields wanted; returns, for each type present, a dict field -> float array. A log that does
    not frame exactly, has bytes the reader had to skip or ends inside a message is refused; a
    type that is absent (or lacks a field) is left out of the result, except for the fields
    optional[type] names, which are NaN where a release's format has no such field."""
    optional = optional or {}
    what = what or "dataflash log '%s'" % path
    try:
        size = os.path.getsize(path)
    except OSError as e:
        raise RollIdError("%s: %s" % (what, e.strerror)) from None
    if size < 3:
        raise RollIdError("%s: empty or too short (%d bytes)" % (what, size))
    if size > 2**31:
        raise RollIdError("%s: larger than 2 GiB" % what)
    try:
        with open(path, "rb") as f:
            check_dataflash_framing(f.read(), what)
    except OSError as e:
        raise RollIdError("%s: %s" % (what, e.strerror)) from None
    from pymavlink import DFReader
    rows = {k: [] for k in columns}
    failure = None
    with _captured_output() as said:
        try:
            log = DFReader.DFReader_binary(path, zero_time_base=False)
            while True:
                m = log.recv_match(type=list(columns))
                if m is None:
                    break
                typ = m.get_type()
                opt = optional.get(typ, ())
                try:
                    rows[typ].append([float(getattr(m, c, math.nan) if c in opt else getattr(m, c))
                                      for c in columns[typ]])
                except AttributeError:
                    pass        # this release's format of the type lacks a field: the type is left out
            end, data_len = log.offset, log.data_len
        except Exception as e:  # pymavlink raises many kinds on damaged bytes
            failure = "%s: %s" % (type(e).__name__, _show(e, 80))
    if failure:
        raise RollIdError("%s: cannot parse: %s" % (what, failure))
    noise = said().strip().splitlines()
    if noise:
        raise RollIdError("%s: damaged: %s" % (what, _show(noise[0], 100)))
    if end < data_len:
        raise RollIdError("%s: truncated: ends inside a message (%d of %d bytes parsed)" % (what, end, data_len))
    out = {}
    for typ, r in rows.items():
        if r:
            a = np.asarray(r, dtype=float)
            out[typ] = {c: a[:, i] for i, c in enumerate(columns[typ])}
    return out


def read_dataflash(path, what=None):
    """ATT messages of an ArduPilot DataFlash log: TimeUS, DesRoll, Roll (deg). A log that ends
    inside a message, has bytes the reader had to skip or has no ATT message is refused."""
    what = what or "dataflash log '%s'" % path
    att = read_dataflash_messages(path, {"ATT": ("TimeUS", "DesRoll", "Roll")}, what).get("ATT")
    if att is None:
        raise RollIdError("%s: no ATT messages" % what)
    return att["TimeUS"] * 1e-6, att["DesRoll"], att["Roll"]


# ----------------------------------------------------------------------------- JSBSim

def jsbsim_runs(windows, runs, seed, turbulence, wind, dt_s, step_s, command_step_deg=10.0, max_deg=30.0,
                altitude_m=200.0, airspeed_mps=18.0, burn_in=5):
    """The paper's Monte Carlo procedure on the JSBSim Zagi."""
    from flock import jsbsim as fj
    per = dt_s / fj.DT_S
    if abs(per - round(per)) > 1e-9 or round(per) < 1:
        raise RollIdError("dt %.6f s must be a whole number of JSBSim steps of 1/120 s" % dt_s, cli.EXIT_USAGE)
    per = int(round(per))
    n = step_s / dt_s
    if abs(n - round(n)) > 1e-9:
        raise RollIdError("step %.6f s must be a whole number of dt %.6f s" % (step_s, dt_s), cli.EXIT_USAGE)
    n = int(round(n))
    kmax = int(round(max_deg / command_step_deg))
    rng = random.Random(seed)
    fams = {f: [] for f in FAMILIES}
    for run in range(runs):
        count = windows // runs + (1 if run < windows % runs else 0)
        try:
            ac = fj.Aircraft(altitude_m=altitude_m, airspeed_mps=airspeed_mps, heading_rad=0.0, wind=wind,
                             turbulence=turbulence, seed=(seed * 7919 + run + 1) % (2**31 - 1))
        except fj.PlantError as e:
            raise RollIdError(str(e), cli.EXIT_FAILURE) from None
        c = 0
        for w in range(count + burn_in):
            lo, hi = (-1 if c > -kmax else 0), (1 if c < kmax else 0)
            change = lo + rng.randrange(hi - lo + 1)
            c += change
            r = math.radians(c * command_step_deg)
            ac.set_roll_setpoint(r)
            e = [ac.roll_rad - r]
            for _ in range(n):
                ac.step(per)
                e.append(ac.roll_rad - r)
            if w >= burn_in:
                fams[FAMILIES[change + 1]].append(np.asarray(e))
    return fams


# ----------------------------------------------------------------------------- CLI

def _report(fams, skipped, what, out):
    total = sum(len(fams[f]) for f in FAMILIES)
    line = "flock-rollid: %s: %d trajectories: decrease %d, hold %d, increase %d" % (
        what, total, len(fams["decrease"]), len(fams["hold"]), len(fams["increase"]))
    if skipped and any(skipped.values()):
        line += "; skipped windows: " + ", ".join("%s %d" % (k, v) for k, v in skipped.items() if v)
    print(line)
    print("flock-rollid: wrote %s" % out)


def _from_series(t, sp, roll, args, what):
    check_series(t, sp, roll, args.dt, what)
    fams, skipped = cut_windows(t, sp, roll, args.step, args.dt, args.command_step_deg)
    check_counts(fams, args.min_per_family, what)
    return fams, skipped


def run(argv):
    ap = cli.Parser(prog="flock-rollid", description=__doc__.split("\n\n")[0],
                                 epilog="docs/jsbsim.md and docs/roll-data.md describe the output.")
    sub = ap.add_subparsers(dest="source", required=True)
    common = cli.Parser(add_help=False)
    common.add_argument("-o", "--output", required=True, help="roll-data HDF5 to write")
    common.add_argument("--dt", type=cli.number(0.001, 30), default=0.05,
                        help="sample interval of the trajectories, s (0.05; at most step/2)")
    common.add_argument("--step", type=cli.number(0.1, 60), default=2.0, help="decision step, s (2)")
    common.add_argument("--command-step-deg", type=cli.number(0.001, 90), default=10.0,
                        help="command grid step, deg (10)")
    common.add_argument("--min-per-family", type=cli.integer(1, 10**9), default=10,
                        help="refuse fewer trajectories per family (10)")
    j = sub.add_parser("jsbsim", parents=[common], help="Monte Carlo runs of aircraft/zagi in JSBSim")
    j.add_argument("--windows", type=cli.integer(1, 10_000_000), default=3000,
                   help="decision windows in all (3000; at least --runs)")
    j.add_argument("--runs", type=cli.integer(1, 1000), default=10,
                   help="independent runs, each with 5 burn-in windows (10)")
    j.add_argument("--seed", type=cli.integer(0, 2**63 - 1), default=1, help="setpoint and turbulence seed (1)")
    j.add_argument("--turbulence", default="light", help="none, light, moderate or severe (light)")
    j.add_argument("--wind", default="0@0", help="steady wind SPEED@FROM_DEG, m/s and deg (0@0)")
    j.add_argument("--max-deg", type=cli.number(0.001, 90), default=30.0, help="largest setpoint, deg (30)")
    d = sub.add_parser("dataflash", parents=[common], help="ArduPilot DataFlash log (.bin), ATT DesRoll vs Roll")
    d.add_argument("log")
    c = sub.add_parser("csv", parents=[common], help="CSV: time_s,roll_setpoint_deg,roll_deg")
    c.add_argument("csv")
    dr = sub.add_parser("drift", help="the relative drift of two aircraft and the airspeed spread, from JSBSim "
                        "flights or ArduPilot DataFlash logs: a flockgen config fragment")
    dr.add_argument("-o", "--output", required=True, help="config fragment (TOML) to write")
    dr.add_argument("--dataflash", action="append", metavar="LOG",
                    help="an ArduPilot DataFlash log (.bin) instead of JSBSim flights: once, one aircraft's own "
                         "drift; twice, the relative drift of the second aircraft to the first")
    dr.add_argument("--step", type=cli.number(0.1, 60), default=2.0, help="decision step, s (2)")
    dr.add_argument("--min-airspeed", type=cli.number(0, 100), default=5.0,
                    help="DataFlash: steps below this airspeed are not flying and are left out, m/s (5)")
    dr.add_argument("--minutes", type=float, default=None, help="JSBSim: flight time, min (30)")
    dr.add_argument("--seed", type=int, default=None, help="JSBSim: setpoint and turbulence seed (1)")
    dr.add_argument("--turbulence", default=None, help="JSBSim: none, light, moderate or severe (moderate)")
    dr.add_argument("--turbulence-field", default=None, help="JSBSim: field, shared or independent (field)")
    dr.add_argument("--wind", default=None, help="JSBSim: steady wind SPEED@FROM_DEG (5@270)")
    args = ap.parse_args(argv)
    if args.source == "drift":
        from flock import drift_id
        try:
            return drift_id.run(args)
        except drift_id.DriftError as e:
            raise RollIdError(str(e), e.code) from None
    if args.dt > args.step / 2:
        raise RollIdError("--dt must be at most half of --step", cli.EXIT_USAGE)
    if abs(args.step / args.dt - round(args.step / args.dt)) > 1e-6:
        raise RollIdError("--step must be a whole number of --dt", cli.EXIT_USAGE)
    skipped = None
    if args.source == "jsbsim":
        from flock import jsbsim as fj
        try:
            wind = fj.parse_wind(args.wind)
        except fj.PlantError as e:
            raise RollIdError(str(e), cli.EXIT_USAGE) from None
        if args.turbulence not in fj.TURBULENCE:
            raise RollIdError("--turbulence must be one of %s, got '%s'" % ("/".join(fj.TURBULENCE),
                                                                          _show(args.turbulence, 40)), cli.EXIT_USAGE)
        if args.runs > args.windows:
            raise RollIdError("--windows must be at least --runs", cli.EXIT_USAGE)
        fams = jsbsim_runs(args.windows, args.runs, args.seed, args.turbulence, wind, args.dt, args.step,
                           args.command_step_deg, args.max_deg)
        what = "jsbsim"
        check_counts(fams, args.min_per_family, what)
        import jsbsim
        source = ("flock-rollid jsbsim: aircraft/zagi under its autopilot, JSBSim %s, %d runs, %d windows, "
                  "seed %d, turbulence %s (MIL-F-8785C), wind %g m/s from %g deg, setpoints U(r) every %g s"
                  % (jsbsim.__version__, args.runs, args.windows, args.seed, args.turbulence, wind[0], wind[1],
                     args.step))
    elif args.source == "dataflash":
        what = "dataflash log '%s'" % args.log
        t, sp, roll = read_dataflash(args.log, what)
        fams, skipped = _from_series(t, sp, roll, args, what)
        source = "flock-rollid dataflash: ATT DesRoll/Roll of %s" % os.path.basename(args.log)
    else:
        what = "csv '%s'" % args.csv
        try:
            with open(args.csv, "rb") as f:
                data = f.read()
        except OSError as e:
            raise RollIdError("%s: %s" % (what, e.strerror)) from None
        t, sp, roll = read_csv_bytes(data, what)
        fams, skipped = _from_series(t, sp, roll, args, what)
        source = "flock-rollid csv: %s" % os.path.basename(args.csv)
    write_h5(args.output, fams, args.dt, source)
    _report(fams, skipped, what, args.output)
    return 0


def main(argv=None):
    return cli.run_main("flock-rollid", run, argv)


if __name__ == "__main__":
    sys.exit(main())
