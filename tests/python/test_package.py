"""The package flock (python/flock) and its programs: the generated modules are there and agree
with their sources, the one table-header reader checks magic, version, size and CRC and reads
the command set as integers times the step, the angle helper wraps, and every Python program
refuses a bad number (or a bad command line) with one line and the exit code of
docs/architecture.md ("Exit status"). The expected values are written from
docs/table-format.md and docs/architecture.md, not taken from the package.

Environment (tests/python/CMakeLists.txt): PYTHONPATH with the package and the build's
generated modules; FLOCK_PYTHON_BUILD_DIR, the build tree's python/ with the program wrappers."""
import math
import os
import re
import struct
import subprocess
import tempfile
import unittest
import zlib

import numpy as np

from flock import angles, cli, host, table
from flock import table_format as tf
from flock.lcmtypes import aircraft_state_t, roll_command_t

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
BUILD = os.environ["FLOCK_PYTHON_BUILD_DIR"]


def f32(x):
    return struct.unpack("<f", struct.pack("<f", x))[0]


def make_table(commands_first_deg=-30.0, step_deg=10.0, count=7, version=1, payload=b"\0" * 40):
    """A file with a header as docs/table-format.md lays it out (magic, version at 8, header
    size at 12, file size at 16, six grid axes of 16 bytes from byte 64) and a CRC-32 at its end."""
    n = 256 + len(payload) + 4
    h = bytearray(256)
    h[0:8] = b"\x89FLK\r\n\x1a\n"
    struct.pack_into("<III", h, 8, version, 256, n)
    for k in range(6):
        first, step, cnt = (math.radians(commands_first_deg), math.radians(step_deg), count) if k >= 3 else \
            (-300.0, 5.0, 121)
        struct.pack_into("<ffII", h, 64 + 16 * k, first, step, cnt, 0)
    body = bytes(h) + payload
    return body + struct.pack("<I", zlib.crc32(body))


class Generated(unittest.TestCase):
    def test_table_format_is_the_header(self):
        # Every numeric FLOCK_TBL_ constant of table_format.h is in the module, with its value.
        with open(os.path.join(REPO, "runtime", "include", "flock", "table_format.h")) as f:
            defs = re.findall(r"^#define FLOCK_TBL_(\w+) +(0x[0-9A-Fa-f]+|[0-9.]+)u?\b", f.read(), re.M)
        self.assertGreater(len(defs), 30)
        for name, value in defs:
            want = int(value, 16) if value.startswith("0x") else (float(value) if "." in value else int(value))
            self.assertEqual(getattr(tf, name), want, name)
        self.assertEqual(tf.MAGIC, b"\x89FLK\r\n\x1a\n")
        self.assertEqual((tf.OFF_GRID, tf.HEADER_BYTES, tf.CRC_BYTES), (64, 256, 4))

    def test_host_is_the_headers(self):
        # The exit codes and channel names of host/ (exit.h, channels.h), as the C programs use them.
        for name in ("exit.h", "channels.h"):
            with open(os.path.join(REPO, "host", "include", "flock", "host", name)) as f:
                defs = re.findall(r'^#define HOST_(\w+) +([0-9]+|"[^"]*")$', f.read(), re.M)
            self.assertGreater(len(defs), 4, name)
            for k, v in defs:
                self.assertEqual(getattr(host, k), v.strip('"') if v.startswith('"') else int(v), k)
        self.assertEqual((host.EXIT_USAGE, host.EXIT_BAD_INPUT, host.EXIT_IO), (2, 3, 4))
        self.assertEqual(cli.EXIT_USAGE, 2)
        self.assertEqual(host.CH_STATE, "FLOCK_STATE_")

    def test_lcm_types(self):
        m = aircraft_state_t()
        m.aircraft_id, m.roll_cmd_rad, m.valid = 3, 0.25, aircraft_state_t.VALID_ALL
        d = aircraft_state_t.decode(m.encode())
        self.assertEqual((d.aircraft_id, d.roll_cmd_rad, d.valid), (3, 0.25, 31))
        self.assertEqual(roll_command_t.MODE_FLOCK, 1)


class TableHeader(unittest.TestCase):
    def refused(self, data, needle):
        with self.assertRaises(table.TableError) as c:
            table.read_header(data, "t")
        self.assertIn(needle, str(c.exception))
        self.assertEqual(c.exception.code, 3)

    def test_commands_are_integers_times_step(self):
        h = table.read_header(make_table(), "t")
        self.assertEqual(h.format_version, 1)
        self.assertEqual(h.axes[5].count, 7)
        deg = h.command_degrees()
        self.assertEqual(deg[3], 0.0)  # wings level exactly, not float32 first + 3 steps
        step = math.degrees(f32(math.radians(10.0)))
        self.assertEqual(deg, [k * step for k in range(-3, 4)])
        np.testing.assert_allclose(deg, [-30, -20, -10, 0, 10, 20, 30], atol=1e-5)
        naive = math.degrees(f32(math.radians(-30.0))) + 3 * step
        self.assertNotEqual(naive, 0.0)  # what the rebuilt set said (-1.70755e-06)

    def test_refusals(self):
        good = make_table()
        self.refused(good[:100], "not a flock policy table")
        self.refused(b"\x89FLK\r\n\x1a\x0b" + good[8:], "not a flock policy table")
        self.refused(make_table(version=2), "table format version 2")
        self.refused(good[:-1], "but the header says")
        self.refused(good + b"\0", "but the header says")
        bad = bytearray(good)
        bad[280] ^= 1
        self.refused(bytes(bad), "CRC-32 mismatch")
        with self.assertRaises(table.TableError) as c:
            table.read_header_file(os.path.join(BUILD, "no-such.flkt"))
        self.assertIn("No such file", str(c.exception))


class Helpers(unittest.TestCase):
    def test_wrap_pi(self):
        for a, want in [(0.0, 0.0), (math.pi / 2, math.pi / 2), (math.pi, -math.pi), (-math.pi, -math.pi),
                        (3 * math.pi / 2, -math.pi / 2), (-5 * math.pi / 2, -math.pi / 2), (7.0, 7.0 - 2 * math.pi)]:
            self.assertAlmostEqual(angles.wrap_pi(a), want, places=12, msg=a)

    def test_one_line(self):
        self.assertEqual(cli.one_line("a\nb\tc\x01"), "a b c?")
        self.assertEqual(len(cli.one_line("x" * 1000, 50)), 50)


def run(program, *args, env=None):
    return subprocess.run([os.path.join(BUILD, program)] + list(args), capture_output=True, text=True,
                          timeout=120, env=env, stdin=subprocess.DEVNULL)


class AtomicWriter(unittest.TestCase):
    """flock.files: the old content or the new, never a part; nothing left beside it."""

    def test_replaces_whole_and_leaves_nothing(self):
        from flock import files
        with tempfile.TemporaryDirectory() as d:
            p = os.path.join(d, "out.toml")
            files.write_text(p, "old\n")
            files.write_text(p, "new\n")
            self.assertEqual(open(p).read(), "new\n")
            self.assertEqual(os.listdir(d), ["out.toml"])
            mask = os.umask(0)
            os.umask(mask)
            self.assertEqual(os.stat(p).st_mode & 0o777, 0o666 & ~mask)

    def test_a_failed_write_keeps_the_old_file(self):
        from flock import files
        with tempfile.TemporaryDirectory() as d:
            p = os.path.join(d, "out.h5")
            files.write_text(p, "old\n")
            with self.assertRaises(RuntimeError):
                with files.atomic_path(p) as tmp:
                    with open(tmp, "w") as f:
                        f.write("half")
                    raise RuntimeError("the writer failed")
            self.assertEqual(open(p).read(), "old\n")
            self.assertEqual(os.listdir(d), ["out.h5"])
        with self.assertRaises(OSError):
            files.write_text("/nonexistent-folder/x", "x")


class Programs(unittest.TestCase):
    """Each program's bad command line: one line on stderr, nothing on stdout, exit status 2."""

    def refused(self, program, args, line):
        r = run(program, *args)
        self.assertEqual(r.returncode, 2, (program, args, r.stdout, r.stderr))
        self.assertEqual(r.stderr.splitlines(), [line], (program, args))
        self.assertEqual(r.stdout, "", (program, args))

    def test_bad_numbers(self):
        cases = [
            ("flock-rollid", ["csv", "x.csv", "-o", "o.h5", "--step", "2s"], "flock-rollid: --step: '2s' is not a number"),
            ("flock-fit-leader", ["csv", "x.csv", "-o", "o.toml", "--step-s", "-1"],
             "flock-fit-leader: --step-s: '-1' is out of range (0.1 .. 60)"),
            ("flock-fit-leader", ["lcm", "x.lcmlog", "-o", "o.toml", "--id", "one"],
             "flock-fit-leader: --id: 'one' is not a number"),
            ("flock-sim-autopilot", ["--out", "127.0.0.1:1", "--origin", "47,8,400", "--airspeed", "fast"],
             "flock-sim-autopilot: --airspeed: 'fast' is not a number"),
            ("flock-sim-autopilot", ["--out", "127.0.0.1:1", "--origin", "47,x,400"],
             "flock-sim-autopilot: --origin: 'x' is not a number"),
            ("flock-jsbsim", ["--steps", "3"], "flock-jsbsim: unrecognized arguments: --steps 3"),
            ("flock-bench-plot", [], "flock-bench-plot: the following arguments are required: dir"),
            ("flock-view", ["--port", "70000"], "flock-view: --port: '70000' is out of range (0 .. 65535)"),
            ("flock-view", ["--speed", "fast"], "flock-view: --speed: 'fast' is not a number"),
        ]
        for program, args, line in cases:
            self.refused(program, args, line)

    def test_plot_failure(self):
        r = run("flock-bench-plot", BUILD)  # a directory without an analysis in it
        self.assertEqual(r.returncode, 1, r.stderr)
        self.assertEqual(len(r.stderr.splitlines()), 1, r.stderr)
        self.assertTrue(r.stderr.startswith("flock-bench-plot: error: cannot plot '%s': " % BUILD), r.stderr)

    def test_no_environment(self):
        env = dict(os.environ, FLOCK_PYTHON="/nonexistent/python")
        for program in ("flock-rollid", "flock-fit-leader", "flock-jsbsim", "flock-sim-autopilot", "flock-bench-plot",
                        "flock-view", "flock-launch"):
            r = run(program, "--help", env=env)
            self.assertEqual(r.returncode, 4, program)
            self.assertEqual(r.stderr.splitlines(),
                             ["%s: error: no Python environment at /nonexistent/python (run scripts/setup.sh or "
                              "set FLOCK_PYTHON)" % program])


if __name__ == "__main__":
    unittest.main()
