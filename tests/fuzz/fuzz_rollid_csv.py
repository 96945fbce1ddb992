"""Fuzz target (atheris, libFuzzer's engine): flock-rollid's csv reader
(python/flock/rollid.py) and the window cutting behind it, on arbitrary bytes. Only a
one-line RollIdError may come out; anything else is a finding. Run by scripts/fuzz.sh with the
project's venv python; seeds in tests/fuzz/corpus/fuzz_rollid_csv/."""
import sys
import tempfile

import atheris

with atheris.instrument_imports(include=["flock.rollid"]):
    from flock import rollid as fr


def one_input(data):
    try:
        t, sp, roll = fr.read_csv_bytes(data, "fuzz")
        fr.check_series(t, sp, roll, 0.05, "fuzz")
        fams, _ = fr.cut_windows(t, sp, roll, 2.0, 0.05)
        fr.check_counts(fams, 1, "fuzz")
    except fr.RollIdError as e:
        if "\n" in str(e):
            raise AssertionError("error message of more than one line: %r" % str(e))


if __name__ == "__main__":
    atheris.Setup(sys.argv, one_input)
    atheris.Fuzz()
