"""flock-view's server without a browser: a page that is slow to take its frames never makes
frames queue up (they are skipped and counted, then it gets the whole state, with every trail
point), a page that keeps up gets every change as deltas whose trail points add up to the whole
trail, and the log player's clock, seek and end behave; its refusals end with the exit codes of
docs/architecture.md. Environment: PYTHONPATH (the package flock with the build's generated
modules)."""
import asyncio
import json
import os
import sys
import tempfile

from flock.host import EXIT_BAD_INPUT, EXIT_USAGE
from flock.lcmtypes import aircraft_state_t, bench_tick_t
from flock.view.intake import Flock
from flock.view.logfile import HEADER, SYNC, Recording
from flock.view.server import Player, View, main


def fail(msg):
    print("FAIL: " + msg)
    sys.exit(1)


def check(cond, msg):
    if not cond:
        fail(msg)


def state(ident, seq):
    m = aircraft_state_t()
    m.utime, m.aircraft_id, m.seq = 1000000 * seq, ident, seq
    m.x_m, m.y_m = float(seq), float(-seq)
    m.valid = aircraft_state_t.VALID_ALL
    return m.encode()


class FakePage:
    """A WebSocket whose send takes as long as the test lets it."""

    def __init__(self, slow):
        self.frames, self.slow = [], slow
        self.gate = asyncio.Event()
        if not slow:
            self.gate.set()

    async def send(self, text):
        await self.gate.wait()
        self.frames.append(json.loads(text))


async def slow_and_fast_pages():
    flock = Flock(leader_id=0, annulus=[40.0, 65.0])
    view = View(flock, 1000.0)
    view.loop = asyncio.get_running_loop()
    slow, fast = FakePage(True), FakePage(False)
    for page in (slow, fast):
        view.clients.add(page)
        view.needs_full.add(page)
    view.flush()
    await asyncio.sleep(0)
    for seq in range(1, 51):  # 50 bursts of 3 states each, one frame after each
        for ident in range(3):
            flock.ingest("FLOCK_STATE_%d" % ident, state(ident, seq))
        flock.ingest("FLOCK_STATE_1", state(1, seq))  # twice: coalesced into the frame
        view.flush()
        await asyncio.sleep(0)
    check(slow.frames == [] and view.skipped == 50, "the slow page: %d frames, %d skipped (expected 0, 50)"
          % (len(slow.frames), view.skipped))
    check(len(fast.frames) == 51 and fast.frames[0]["type"] == "full" and
          all(f["type"] == "delta" for f in fast.frames[1:]), "the fast page did not get one full frame and 50 deltas")
    trail = [p for f in fast.frames[1:] for p in f["aircraft"]["2"]["trail"]]
    check(trail == [[float(s), float(-s)] for s in range(1, 51)], "the deltas' trail points do not add up to the trail")
    check(fast.frames[-1]["counts"]["coalesced"] == 50, "coalesced %d, expected 50" % fast.frames[-1]["counts"]["coalesced"])
    slow.gate.set()  # the slow page takes its first frame: then it gets the whole state
    await asyncio.sleep(0.05)
    check(len(slow.frames) == 2 and slow.frames[1]["type"] == "full", "the slow page, once ready, got %s"
          % [f["type"] for f in slow.frames])
    last = slow.frames[1]
    check(last["aircraft"]["0"]["state"]["seq"] == 50 and len(last["aircraft"]["0"]["trail"]) == 50 and
          last["skipped"] == 50, "the slow page's full frame lacks the latest state, the trail or the skip count")


def tick(step):
    m = bench_tick_t()
    m.utime, m.step, m.last = 1600000000000000 + 2000000 * step, step, 0
    return m.encode()


def event(ts, channel, payload):
    ch = channel.encode()
    return HEADER.pack(SYNC, 0, ts, len(ch), len(payload)) + ch + payload


def player():
    # A lock-step log: wall-clock stamps 1 ms apart, ticks 2 s apart on the bench's clock.
    data = b"".join(event(5000000 + 1000 * k, "FLOCK_TICK", tick(k)) for k in range(10))
    rec = Recording.from_bytes(data + b"\xed\xa1")
    check(rec.t0 == 1600000000000000 and rec.t1 == 1600000018000000, "a lock-step log not on the bench's clock")
    check(rec.problem and rec.problem.startswith("truncated"), "a truncated log not said so: %r" % rec.problem)
    flock = Flock()
    p = Player(rec, flock, speed=1.0, playing=False)
    check(flock.tick["step"] == 0 and not p.ended, "a paused log does not start at its first tick")
    p.seek(1600000007000000)
    check(flock.tick["step"] == 3 and p.index == 4, "seek to 7 s shows step %d" % flock.tick["step"])
    p.playing, p.speed = True, 2.0
    p.advance(1.0)  # 2 s of the log
    check(flock.tick["step"] == 4, "playing 1 s at 2x from 7 s shows step %d" % flock.tick["step"])
    p.advance(100.0)
    check(p.ended and flock.events[-1]["text"].startswith("end of log; the log is truncated"),
          "the end of a truncated log not said so")


def refusals():
    missing = os.path.join(tempfile.mkdtemp(prefix="view_server_"), "no-such.lcmlog")
    check(main([missing, "--port", "0"]) == EXIT_BAD_INPUT, "a missing log does not end with EXIT_BAD_INPUT")
    # the geodetic library is found in the build tree (flock.view's __path__) and refuses the origin
    check(main(["--origin", "91,0,0", "--port", "0"]) == EXIT_USAGE, "an origin out of range does not end with EXIT_USAGE")


if __name__ == "__main__":
    asyncio.run(slow_and_fast_pages())
    player()
    refusals()
    print("ok")
