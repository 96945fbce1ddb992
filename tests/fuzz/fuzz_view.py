"""Fuzz target (atheris, libFuzzer's engine): flock-view's intake (python/flock/view: intake.py,
logfile.py) on arbitrary bytes. The first byte picks the input: even, a whole LCM log (the walker,
the decoding of every event, the state folded from all of them, a seek's replay); odd, one message
on the channel the second byte picks among those flock-view knows and a few it does not. Every
frame the page would get must encode as strict JSON. Only a one-line LogError may come out;
anything else is a finding. The message classes are the build's flock.lcmtypes (the build tree's
python/ on PYTHONPATH) or, without a build, made here by lcm-gen --python. Seeds in
tests/fuzz/corpus/fuzz_view/."""
import json
import sys

import atheris
import generated_types

generated_types.ensure("fuzz_view_types_")
with atheris.instrument_imports(include=["flock.view"]):
    from flock.view import intake, logfile

CHANNELS = ["FLOCK_STATE_0", "FLOCK_STATE_1", "FLOCK_TRUTH_2", "FLOCK_CMD_1", "FLOCK_SECURITY_1", "FLOCK_BRIDGE_1",
            "FLOCK_TARGET", "FLOCK_TICK", "FLOCK_BENCH_INFO", "FLOCK_BENCH_FLOCK", "FLOCK_BENCH_EVENT",
            "FLOCK_STATE_x", "FLOCK_CMD_99999999999", "LCM_SELF_TEST", "OTHER"]


def frames_are_json(flock):
    for frame in (flock.take_delta(), flock.full()):
        if frame is not None:
            json.dumps(frame, allow_nan=False)


def one_input(data):
    if len(data) < 2:
        return
    flock = intake.Flock(leader_id=0, annulus=[40.0, 65.0])
    if data[0] % 2 == 0:
        try:
            rec = logfile.Recording.from_bytes(data[1:])
        except logfile.LogError as e:
            if "\n" in str(e):
                raise AssertionError("error message of more than one line: %r" % str(e))
            return
        if rec.problem is not None and "\n" in rec.problem:
            raise AssertionError("problem of more than one line: %r" % rec.problem)
        half = rec.index_at((rec.t0 + rec.t1) / 2)
        rec.feed(flock, 0, half)
        frames_are_json(flock)
        rec.feed(flock, half, len(rec.events))
        frames_are_json(flock)
    else:
        flock.ingest(CHANNELS[data[1] % len(CHANNELS)], data[2:])
        frames_are_json(flock)


if __name__ == "__main__":
    atheris.Setup(sys.argv, one_input)
    atheris.Fuzz()
