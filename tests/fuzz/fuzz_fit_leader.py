"""Fuzz target (atheris, libFuzzer's engine): flock-fit-leader's readers
(tools/fitleader/flock_fit_leader.py) and the counting behind them, on arbitrary bytes. The first
byte picks the reader: 0 the CSV (flock-rollid's reader with need_roll False), 1 an LCM log (the
framing check, then LCM's own EventLog on a file of the bytes and the message decoding), 2 one
FLOCK_STATE payload (aircraft_state_t or signed_state_t by fingerprint), 3 a policy table header
(the command set). Only a one-line FitError or RollIdError may come out; anything else is a
finding. The message classes come from FLOCK_LCM_PYTHON (the build's tools/fitleader) or, without
it, from lcm-gen --python run here. Seeds in tests/fuzz/corpus/fuzz_fit_leader/."""
import glob
import os
import subprocess
import sys
import tempfile

import atheris

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.join(HERE, "..", "..")
types = os.environ.get("FLOCK_LCM_PYTHON")
if not types:
    types = tempfile.mkdtemp(prefix="fuzz_fit_leader_types_")
    subprocess.run(["lcm-gen", "--python", "--ppath", types] + sorted(glob.glob(os.path.join(REPO, "lcmtypes", "flock",
                                                                                         "*.lcm"))), check=True,
                   stdout=subprocess.DEVNULL)
sys.path.insert(0, types)
sys.path.insert(0, os.path.join(REPO, "tools", "rollid"))
sys.path.insert(0, os.path.join(REPO, "tools", "fitleader"))
with atheris.instrument_imports(include=["flock_fit_leader", "flock_rollid"]):
    import flock_fit_leader as fl
    import flock_rollid as fr

LOG = os.path.join(tempfile.mkdtemp(prefix="fuzz_fit_leader_"), "in.lcmlog")


def one_input(data):
    if not data:
        return
    mode, body = data[0] % 4, data[1:]
    try:
        if mode == 0:
            t, sp, _ = fr.read_csv_bytes(body, "fuzz", need_roll=False)
            fl.count([fl.decisions(t, sp, 2.0, "fuzz")], fl.PAPER_COMMANDS)
        elif mode == 1:
            fl.check_lcm_framing(body, "fuzz")
            with open(LOG, "wb") as f:
                f.write(body)
            t, sp, _ = fl.read_lcm(LOG, 3)
            counts, _, _ = fl.count([fl.decisions(t, sp, 2.0, "fuzz")], fl.PAPER_COMMANDS)
            fl.estimate(counts, 2.0)
        elif mode == 2:
            fl.decode_state(body, 3, "fuzz")
        else:
            fl.commands_from_table(body, "fuzz")
    except (fl.FitError, fr.RollIdError) as e:
        if "\n" in str(e):
            raise AssertionError("error message of more than one line: %r" % str(e))


if __name__ == "__main__":
    atheris.Setup(sys.argv, one_input)
    atheris.Fuzz()
