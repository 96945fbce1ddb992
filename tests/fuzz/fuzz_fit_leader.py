"""Fuzz target (atheris, libFuzzer's engine): flock-fit-leader's readers
(python/flock/fit_leader.py) and the counting behind them, on arbitrary bytes. The first
byte picks the reader: 0 the CSV (flock-rollid's reader with need_roll False), 1 an LCM log (the
framing check, then LCM's own EventLog on a file of the bytes and the message decoding), 2 one
FLOCK_STATE payload (aircraft_state_t or signed_state_t by fingerprint), 3 a policy table header
(the command set, through the table-header reader). Only a one-line refusal (flock.cli.Refusal:
FitError, RollIdError, TableError) may come out; anything else is a
finding. The message classes are the build's flock.lcmtypes (the build tree's python/ on PYTHONPATH) or,
without a build, made here by lcm-gen --python. Seeds in tests/fuzz/corpus/fuzz_fit_leader/."""
import os
import sys
import tempfile

import atheris
import generated_types

generated_types.ensure("fuzz_fit_leader_types_")
with atheris.instrument_imports(include=["flock.fit_leader", "flock.rollid"]):
    from flock import fit_leader as fl
    from flock import rollid as fr
from flock import cli  # noqa: E402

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
    except cli.Refusal as e:
        if "\n" in str(e):
            raise AssertionError("error message of more than one line: %r" % str(e))


if __name__ == "__main__":
    atheris.Setup(sys.argv, one_input)
    atheris.Fuzz()
