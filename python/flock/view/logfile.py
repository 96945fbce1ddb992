"""Reading an LCM event log for flock-view: the events as the format frames them (sync word
0xEDA1DA01, event number, timestamp in microseconds, channel and data lengths, big-endian), up
to the first byte that does not frame. A damaged or truncated log gives the events before the
damage and one line saying where it is, so the page can play what there is and say so."""
import struct

from flock import cli
from flock.view.intake import decode

SYNC = 0xEDA1DA01
HEADER = struct.Struct(">IqqII")
MAX_CHANNEL = 256
MAX_LOG_BYTES = 2 ** 31


class LogError(cli.Refusal):
    """A log that cannot be read at all (one line; EXIT_BAD_INPUT)."""


def walk(data):
    """(events, problem): events as (timestamp_us, channel, payload), in file order, and None or
    one line on why the walk stopped before the end of the bytes."""
    events, off, n = [], 0, len(data)
    while off < n:
        if n - off < HEADER.size:
            return events, "truncated: %d bytes after event %d, at byte %d" % (n - off, len(events), off)
        sync, _num, ts, clen, dlen = HEADER.unpack_from(data, off)
        if sync != SYNC:
            return events, "damaged: no event header at byte %d (after %d events)" % (off, len(events))
        if clen == 0 or clen > MAX_CHANNEL:
            return events, "damaged: channel name of %d bytes at byte %d" % (clen, off)
        end = off + HEADER.size + clen + dlen
        if end > n:
            return events, "truncated: ends inside event %d at byte %d" % (len(events), off)
        try:
            channel = data[off + HEADER.size:off + HEADER.size + clen].decode("utf-8")
        except UnicodeDecodeError:
            return events, "damaged: the channel name at byte %d is not UTF-8 text" % off
        events.append((ts, channel, data[off + HEADER.size + clen:end]))
        off = end
    return events, None


# Kinds whose utime is the bench's simulated clock (the states on FLOCK_STATE_ may be faulted).
CLOCK_KINDS = ("tick", "truth", "target", "cmd", "event")


def bench_clock(decoded, stamps):
    """Each event's time on the bench's clock, for a lock-step log: its event timestamps are the
    wall clock of a run that took a fraction of a second, while the messages carry the simulated
    time. An event takes the utime of its message where that is the bench's (within the ticks'
    span), else the time of the event before; None if the log has no such clock."""
    ticks = [d.msg.utime for d in decoded if d is not None and d.kind == "tick" and d.msg is not None]
    if len(ticks) < 2:
        return None
    lo, hi = min(ticks), max(ticks)
    if stamps[-1] - stamps[0] >= 0.5 * (hi - lo):
        return None  # a real-time log: its timestamps are the clock
    times, t = [], lo
    for d in decoded:
        if d is not None and d.msg is not None and d.kind in CLOCK_KINDS and lo <= d.msg.utime <= hi:
            t = max(t, d.msg.utime)
        times.append(t)
    return times


class Recording:
    """A whole log, decoded once: (time_us, channel, Decoded or None) in time order. The time is
    the event's timestamp, or for a lock-step bench log the bench's simulated clock (bench_clock);
    a stable sort keeps events of equal time in file order."""

    def __init__(self, events, problem):
        self.problem = problem
        decoded = [decode(ch, payload) for _ts, ch, payload in events]
        stamps = [ts for ts, _ch, _payload in events]
        times = bench_clock(decoded, stamps) or stamps
        self.events = sorted(zip(times, (ch for _ts, ch, _p in events), decoded), key=lambda e: e[0])
        self.t0 = self.events[0][0] if self.events else 0
        self.t1 = self.events[-1][0] if self.events else 0

    @classmethod
    def from_bytes(cls, data):
        events, problem = walk(data)
        if not events:
            raise LogError("not an LCM log, or empty: " + (problem or "no events"))
        return cls(events, problem)

    @classmethod
    def from_file(cls, path):
        try:
            with open(path, "rb") as f:
                data = f.read(MAX_LOG_BYTES + 1)
        except OSError as e:
            raise LogError("cannot read '%s': %s" % (path, e.strerror)) from None
        if len(data) > MAX_LOG_BYTES:
            raise LogError("'%s': larger than 2 GiB" % path)
        try:
            return cls.from_bytes(data)
        except LogError as e:
            raise LogError("'%s': %s" % (path, e)) from None

    def index_at(self, t_us):
        """Number of events with timestamp <= t_us (binary search)."""
        lo, hi = 0, len(self.events)
        while lo < hi:
            mid = (lo + hi) // 2
            if self.events[mid][0] <= t_us:
                lo = mid + 1
            else:
                hi = mid
        return lo

    def feed(self, flock, start, stop):
        """Applies events start..stop-1 to the flock."""
        for _ts, channel, d in self.events[start:stop]:
            if d is None:
                flock.unknown(channel)
            else:
                flock.apply(d)
