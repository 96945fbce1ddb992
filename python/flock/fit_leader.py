#!/usr/bin/env python3
"""flock-fit-leader: estimates the leader's command Markov chain (docs/model.md, "Leader command
model") from recorded leader behaviour and writes the `[leader]` fragment flockgen reads
(`leader.command_transitions`, one row of offset weights per command).

Sources (one or more files of one kind; transitions are counted within each file):

  lcm        LCM event logs (flock-bench's, a real flight's) read with LCM's own Python EventLog:
             the FLOCK_STATE_<id> messages of the leader (flock.aircraft_state_t, or
             flock.signed_state_t whose signature is not checked here), their utime and their
             roll_cmd_rad, the roll setpoint the leader's autopilot tracks (VALID_ROLL_CMD set);
  dataflash  an ArduPilot DataFlash log (.bin): ATT TimeUS and DesRoll, read with flock-rollid's
             reader (pymavlink's DFReader);
  csv        time_s,roll_setpoint_deg (or _rad; flock-rollid's CSV with a roll column works too).

At each decision step (--step-s, 2 s) from the first sample the setpoint in force (the latest
sample at or before it) is quantized to the nearest command of the command set; transitions
c -> c' are counted per command by offset -1, 0, +1, a jump of two or more steps reported and
filed as one step in its direction. Row c is the posterior mean of a Dirichlet prior centred on
the pooled per-offset frequencies with strength --prior-strength (pseudo-transitions); the tool
prints per row the number of transitions, the counts, the estimate and 95% intervals (Beta
marginals of the posterior). A log without leader messages, of another aircraft, with a gap
longer than a step, time going backwards, a non-finite value or fewer than --min-transitions
transitions is refused with one line on stderr and exit status 2.
"""
import math
import os
import struct
import sys

import numpy as np

from flock import cli, files, table
from flock.host import CH_STATE
from flock import rollid as fr  # the DataFlash and CSV readers

PAPER_COMMANDS = (-30.0, 10.0, 7)  # first_deg, step_deg, count (docs/model.md, Table I)
OFFSETS = (-1, 0, 1)
LCM_SYNC = 0xEDA1DA01
MAX_LOG_BYTES = 2**31


class FitError(cli.Refusal):
    """Refused input; the message is one line."""


show = cli.one_line


# ----------------------------------------------------------------------------- command set

def commands_from_toml(path):
    """grid.commands of a flockgen config (any TOML with it; flockgen --print-config output)."""
    import tomllib
    try:
        with open(path, "rb") as f:
            doc = tomllib.load(f)
    except OSError as e:
        raise FitError("config '%s': %s" % (path, e.strerror)) from None
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as e:
        raise FitError("config '%s': %s" % (path, show(e, 120))) from None
    c = doc.get("grid", {}).get("commands", {}) if isinstance(doc.get("grid"), dict) else {}
    if not isinstance(c, dict):
        raise FitError("config '%s': grid.commands must be a table" % path)
    first, step, count = c.get("first_deg", PAPER_COMMANDS[0]), c.get("step_deg", PAPER_COMMANDS[1]), \
        c.get("count", PAPER_COMMANDS[2])
    return check_commands(first, step, count, "config '%s': grid.commands" % path)


def commands_from_table(data, what):
    """The command axis z6 of a policy table (the whole file: its header and CRC are checked),
    as the table's integers times its step: command i is (i - zero index) * step, so that wings
    level is exactly 0."""
    if len(data) > table.MAX_TABLE_BYTES:
        raise FitError("%s: larger than %d bytes" % (what, table.MAX_TABLE_BYTES))
    z = table.read_header(data, what).axes[-1]
    if z.wraps != 0:
        raise FitError("%s: the command axis z6 wraps" % what)
    if not (math.isfinite(z.first) and math.isfinite(z.step) and z.step > 0):
        raise FitError("%s: axis z6: first and step must be finite, step > 0" % what)
    step = math.degrees(z.step)
    return check_commands(-z.zero_index() * step, step, z.count, "%s: axis z6" % what)


def check_commands(first, step, count, what):
    if isinstance(count, bool) or not isinstance(count, int) or not 1 <= count <= 255:
        raise FitError("%s: count must be an integer in [1, 255]" % what)
    for v in (first, step):
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            raise FitError("%s: first_deg and step_deg must be finite numbers" % what)
    if step < 1e-3 or first <= -90 or first + (count - 1) * step >= 90:
        raise FitError("%s: must lie inside (-90, 90) deg with step_deg >= 0.001" % what)
    return float(first), float(step), int(count)


# ----------------------------------------------------------------------------- LCM logs

def check_lcm_framing(data, what):
    """Walks the events of an LCM log as its format defines them (sync word 0xEDA1DA01, event
    number, timestamp, channel and data lengths, all big-endian) and refuses one that does not
    frame exactly, before LCM's reader sees it."""
    off, n, events = 0, len(data), 0
    while off < n:
        if n - off < 28:
            raise FitError("%s: truncated: %d bytes after the last event" % (what, n - off))
        sync, _num, _ts, clen, dlen = struct.unpack_from(">IqqII", data, off)
        if sync != LCM_SYNC:
            raise FitError("%s: not an LCM log or damaged: no event header at byte %d" % (what, off))
        if clen == 0 or clen > 256:
            raise FitError("%s: damaged: channel name of %d bytes at byte %d" % (what, clen, off))
        end = off + 28 + clen + dlen
        if end > n:
            raise FitError("%s: truncated: ends inside the event at byte %d" % (what, off))
        try:  # LCM's reader decodes the channel name as UTF-8 and raises on anything else
            data[off + 28:off + 28 + clen].decode("utf-8")
        except UnicodeDecodeError:
            raise FitError("%s: damaged: the channel name at byte %d is not UTF-8 text" % (what, off)) from None
        off, events = end, events + 1
    if events == 0:
        raise FitError("%s: empty (no events)" % what)


def load_types():
    try:
        from flock.lcmtypes import aircraft_state_t, signed_state_t
    except ImportError:
        raise FitError("the Python message classes (flock.lcmtypes, made by lcm-gen --python at build time) are "
                       "missing: run the build tree's python/flock-fit-leader") from None
    return aircraft_state_t, signed_state_t


def decode_state(data, leader_id, what):
    """One FLOCK_STATE_<id> payload: (utime, roll setpoint or None); the type is told by the
    fingerprint, as flock-follower does (docs/security.md)."""
    state_t, signed_t = load_types()
    fp = bytes(data[:8])
    try:
        if fp == state_t._get_packed_fingerprint():
            m = state_t.decode(bytes(data))
        elif fp == signed_t._get_packed_fingerprint():
            s = signed_t.decode(bytes(data))
            if s.sender_id != leader_id:
                raise FitError("%s: signed state of sender %d on the leader's channel" % (what, s.sender_id))
            m = state_t.decode(bytes(s.state))
        else:
            raise FitError("%s: a message that is neither aircraft_state_t nor signed_state_t" % what)
    except (ValueError, struct.error, IndexError, TypeError) as e:
        raise FitError("%s: cannot decode: %s" % (what, show(e, 80))) from None
    if m.aircraft_id != leader_id:
        raise FitError("%s: aircraft_id %d, expected %d" % (what, m.aircraft_id, leader_id))
    has_cmd = (m.valid & state_t.VALID_ROLL_CMD) != 0
    return m.utime, (math.degrees(m.roll_cmd_rad) if has_cmd else None)


def read_lcm(path, leader_id):
    """Times (s) and roll setpoints (deg) of the leader's FLOCK_STATE_<id> messages."""
    what = "lcm log '%s'" % path
    try:
        size = os.path.getsize(path)
        if size > MAX_LOG_BYTES:
            raise FitError("%s: larger than 2 GiB" % what)
        with open(path, "rb") as f:
            check_lcm_framing(f.read(), what)
    except OSError as e:
        raise FitError("%s: %s" % (what, e.strerror)) from None
    import lcm
    channel = "%s%d" % (CH_STATE, leader_id)
    seen, t, sp, no_cmd = set(), [], [], 0
    try:
        log = lcm.EventLog(path, "r")
    except (IOError, ValueError) as e:
        raise FitError("%s: %s" % (what, show(e, 80))) from None
    try:
        for ev in log:
            if ev.channel.startswith(CH_STATE):
                seen.add(ev.channel[len(CH_STATE):])
            if ev.channel != channel:
                continue
            utime, cmd = decode_state(ev.data, leader_id, "%s: message %d on %s" % (what, len(t) + no_cmd, channel))
            if cmd is None:
                no_cmd += 1
                continue
            t.append(utime * 1e-6)
            sp.append(cmd)
    finally:
        log.close()
    if not t and no_cmd:
        raise FitError("%s: none of the %d %s messages carries a roll setpoint (VALID_ROLL_CMD)"
                       % (what, no_cmd, channel))
    if not t:
        ids = ", ".join(sorted(seen, key=lambda s: (len(s), s))) or "none"
        raise FitError("%s: no %s messages (wrong --id? FLOCK_STATE ids in the log: %s)" % (what, channel, show(ids)))
    return np.asarray(t), np.asarray(sp), no_cmd


# ----------------------------------------------------------------------------- counting

def decisions(t, sp, step_s, what):
    """The setpoint in force at t0, t0 + step, ... (the latest sample at or before each)."""
    t, sp = np.asarray(t, dtype=float), np.asarray(sp, dtype=float)
    for name, a in (("time", t), ("roll setpoint", sp)):
        bad = np.flatnonzero(~np.isfinite(a))
        if bad.size:
            raise FitError("%s: non-finite %s at sample %d" % (what, name, bad[0]))
    d = np.diff(t)
    back = np.flatnonzero(d <= 0)
    if back.size:
        i = back[0] + 1
        raise FitError("%s: time does not increase at sample %d (t = %.6f s after %.6f s)" % (what, i, t[i], t[i - 1]))
    gap = np.flatnonzero(d > step_s * (1 + 1e-6))
    if gap.size:
        i = gap[0]
        raise FitError("%s: gap of %.3f s at t = %.3f s, longer than the decision step %.3g s" % (what, d[i], t[i],
                                                                                                 step_s))
    k = np.arange(int(math.floor((t[-1] - t[0]) / step_s + 1e-6)) + 1)
    at = np.searchsorted(t, t[0] + k * step_s + 1e-6 * step_s, side="right") - 1
    return sp[at]


def count(series, commands):
    """counts[c][o + 1] of the transitions per command and offset, jumps of 2+ steps (filed as
    one step), setpoints outside the set (taken as the nearest end)."""
    first, step, n = commands
    counts = np.zeros((n, 3), dtype=np.int64)
    jumps, outside = 0, 0
    for s in series:
        x = (s - first) / step
        outside += int(np.count_nonzero((x < -0.5) | (x > n - 0.5)))
        idx = np.clip(np.rint(x), 0, n - 1).astype(int)
        for a, b in zip(idx[:-1], idx[1:]):
            o = int(b - a)
            if abs(o) >= 2:
                jumps += 1
                o = 1 if o > 0 else -1
            counts[a, o + 1] += 1
    return counts, jumps, outside


def available(c, n):
    return np.array([0 <= c + o < n for o in OFFSETS])


# ----------------------------------------------------------------------------- estimate

def _betacf(a, b, x):
    """Continued fraction of the regularized incomplete beta function (modified Lentz)."""
    tiny = 1e-300
    qab, qap, qam = a + b, a + 1.0, a - 1.0
    c, d = 1.0, 1.0 - qab * x / qap
    d = 1.0 / (d if abs(d) > tiny else tiny)
    h = d
    for m in range(1, 500):
        m2 = 2 * m
        aa = m * (b - m) * x / ((qam + m2) * (a + m2))
        d = 1.0 + aa * d
        d = 1.0 / (d if abs(d) > tiny else tiny)
        c = 1.0 + aa / c
        c = c if abs(c) > tiny else tiny
        h *= d * c
        aa = -(a + m) * (qab + m) * x / ((a + m2) * (qap + m2))
        d = 1.0 + aa * d
        d = 1.0 / (d if abs(d) > tiny else tiny)
        c = 1.0 + aa / c
        c = c if abs(c) > tiny else tiny
        de = d * c
        h *= de
        if abs(de - 1.0) < 1e-15:
            break
    return h


def beta_cdf(x, a, b):
    if x <= 0:
        return 0.0
    if x >= 1:
        return 1.0
    lbt = math.lgamma(a + b) - math.lgamma(a) - math.lgamma(b) + a * math.log(x) + b * math.log1p(-x)
    if x < (a + 1) / (a + b + 2):
        return math.exp(lbt) * _betacf(a, b, x) / a
    return 1.0 - math.exp(lbt) * _betacf(b, a, 1.0 - x) / b


def beta_quantile(q, a, b):
    """Quantile of Beta(a, b) by bisection (a, b > 0); degenerate ends for a or b = 0."""
    if a <= 0:
        return 0.0
    if b <= 0:
        return 1.0
    lo, hi = 0.0, 1.0
    for _ in range(100):
        mid = 0.5 * (lo + hi)
        if beta_cdf(mid, a, b) < q:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


def estimate(counts, strength):
    """Posterior means and 95% intervals per row: Dirichlet(counts + strength * pi_c), pi_c the
    pooled per-offset frequencies over the offsets available from c (uniform over them where the
    pooled data have none)."""
    n = counts.shape[0]
    pooled = counts.sum(axis=0).astype(float)
    rows, lo, hi, prior = np.zeros((n, 3)), np.zeros((n, 3)), np.zeros((n, 3)), np.zeros((n, 3))
    for c in range(n):
        av = available(c, n)
        pi = np.where(av, pooled, 0.0)
        pi = pi / pi.sum() if pi.sum() > 0 else av / av.sum()
        alpha = np.where(av, counts[c] + strength * pi, 0.0)
        total = alpha.sum()
        prior[c] = pi
        if total <= 0:  # no data and no prior strength: the pooled frequencies
            rows[c], lo[c], hi[c] = pi, pi, pi
            continue
        rows[c] = alpha / total
        for k in range(3):
            if av[k]:
                lo[c, k] = beta_quantile(0.025, alpha[k], total - alpha[k])
                hi[c, k] = beta_quantile(0.975, alpha[k], total - alpha[k])
    return rows, lo, hi, prior


# ----------------------------------------------------------------------------- output

def fragment(rows, counts, commands, args, jumps, sources):
    first, step, n = commands
    out = ["# flock-fit-leader: the leader's command chain, for flockgen (docs/model.md, \"Leader command model\")",
           "# from %s %s" % (args.source, ", ".join(os.path.basename(s) for s in sources) if len(sources) <= 3 else
                             "%d files, %s .. %s" % (len(sources), os.path.basename(sources[0]),
                                                     os.path.basename(sources[-1]))),
           "# decision step %g s, commands %g + %g * i deg (i < %d), Dirichlet prior strength %g centred on the"
           % (args.step_s, first, step, n, args.prior_strength),
           "# pooled per-offset frequencies; %d transitions, %d jumps of 2+ steps filed as one step"
           % (int(counts.sum()), jumps),
           "# use: flockgen solve -c THIS_FILE (with the same grid.commands), see docs/generator.md",
           "[leader]", "command_transitions = ["]
    for c in range(n):
        vals = ", ".join(repr(float(v)) for v in rows[c])
        out.append("    [%s],%s# %g deg: %d transitions (decrease, hold, increase) = (%d, %d, %d)"
                   % (vals, " " * max(1, 60 - len(vals)), first + c * step, int(counts[c].sum()), *counts[c]))
    out.append("]")
    return "\n".join(out) + "\n"


def report(rows, lo, hi, counts, commands, jumps, outside, no_cmd, out):
    first, step, n = commands
    w = sys.stdout.write
    w("command   N   counts (dec, hold, inc)   p(dec) [95%]          p(hold) [95%]         p(inc) [95%]\n")
    for c in range(n):
        av = available(c, n)
        cells = []
        for k in range(3):
            cells.append("%.3f [%.3f, %.3f]" % (rows[c, k], lo[c, k], hi[c, k]) if av[k] else "      -            ")
        w("%+5g %5d   %5d %5d %5d        %s\n" % (first + c * step, counts[c].sum(), *counts[c], "   ".join(cells)))
    pooled = counts.sum(axis=0)
    w("pooled: %d transitions, decrease %.3f, hold %.3f, increase %.3f; %d jumps of 2+ steps filed as one step; "
      "%d setpoints outside the command set taken as its nearest end%s\n"
      % (pooled.sum(), *(pooled / max(1, pooled.sum())), jumps, outside,
         "; %d messages without a roll setpoint skipped" % no_cmd if no_cmd else ""))
    w("wrote %s\n" % out)


def parse(argv):
    ap = cli.Parser(prog="flock-fit-leader", description=__doc__.split("\n\n")[0],
                                 epilog="docs/model.md (\"Leader command model\") and docs/man/flock-fit-leader.1")
    ap.add_argument("source", choices=("lcm", "dataflash", "csv"), help="kind of the input files")
    ap.add_argument("files", nargs="+", help="input files, all of that kind")
    ap.add_argument("-o", "--output", required=True, help="TOML fragment ([leader]) to write")
    ap.add_argument("--id", type=cli.integer(0, 2**31 - 1), default=0, help="the leader's aircraft id (lcm; 0)")
    ap.add_argument("--step-s", type=cli.number(0.1, 60), default=2.0, help="decision step, s (2)")
    g = ap.add_mutually_exclusive_group()
    g.add_argument("--config", help="flockgen config (TOML) whose grid.commands is the command set")
    g.add_argument("--table", help="policy table (.flkt) whose command axis is the command set")
    ap.add_argument("--prior-strength", type=cli.number(0, 1e6), default=2.0,
                    help="Dirichlet prior strength, transitions (2)")
    ap.add_argument("--min-transitions", type=cli.integer(1, 10**9), default=20,
                    help="refuse fewer transitions in all (20)")
    return ap.parse_args(argv)


def read_series(args, path):
    """Times and setpoints (deg) of one input file; messages without a setpoint (lcm)."""
    if args.source == "lcm":
        return read_lcm(path, args.id)
    if args.source == "dataflash":
        try:
            t, sp, _ = fr.read_dataflash(path)
        except fr.RollIdError as e:
            raise FitError(str(e)) from None
        return t, sp, 0
    what = "csv '%s'" % path
    try:
        with open(path, "rb") as f:
            data = f.read()
        t, sp, _ = fr.read_csv_bytes(data, what, need_roll=False)
    except OSError as e:
        raise FitError("%s: %s" % (what, e.strerror)) from None
    except fr.RollIdError as e:
        raise FitError(str(e)) from None
    return t, sp, 0


def run(argv):
    args = parse(argv)
    commands = PAPER_COMMANDS
    if args.config:
        commands = commands_from_toml(args.config)
    elif args.table:
        try:
            with open(args.table, "rb") as f:
                commands = commands_from_table(f.read(table.MAX_TABLE_BYTES + 1), "table '%s'" % args.table)
        except OSError as e:
            raise FitError("table '%s': %s" % (args.table, e.strerror)) from None
    series, no_cmd = [], 0
    for path in args.files:
        t, sp, skipped = read_series(args, path)
        no_cmd += skipped
        kind = {"lcm": "lcm log", "dataflash": "dataflash log", "csv": "csv"}[args.source]
        series.append(decisions(t, sp, args.step_s, "%s '%s'" % (kind, path)))
    counts, jumps, outside = count(series, commands)
    if counts.sum() < args.min_transitions:
        raise FitError("%d transitions at %g s steps in %s, fewer than --min-transitions %d"
                       % (counts.sum(), args.step_s, ", ".join(args.files), args.min_transitions))
    rows, lo, hi, _ = estimate(counts, args.prior_strength)
    text = fragment(rows, counts, commands, args, jumps, args.files)
    try:
        files.write_text(args.output, text)
    except OSError as e:
        raise FitError("cannot write '%s': %s" % (args.output, e.strerror), cli.EXIT_IO) from None
    report(rows, lo, hi, counts, commands, jumps, outside, no_cmd, args.output)
    return 0


def main(argv=None):
    return cli.run_main("flock-fit-leader", run, argv)


if __name__ == "__main__":
    sys.exit(main())
