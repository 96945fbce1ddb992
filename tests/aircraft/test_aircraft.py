"""The JSBSim Zagi and its autopilot (aircraft/zagi) and the plant (python/flock/jsbsim.py):
step responses within the bounds docs/jsbsim.md states, wind and turbulence doing what they
should, determinism for a seed, and the stdin/stdout protocol including its refusals.
Run by ctest (tests/aircraft/CMakeLists.txt) with the project's venv python."""
import contextlib
import io
import json
import math
import random
import subprocess
import sys
import unittest

from flock import autopilot_steps  # noqa: E402
from flock import jsbsim as fj  # noqa: E402



class StepResponses(unittest.TestCase):
    """The figures of docs/jsbsim.md, "Step responses", with margins."""

    @classmethod
    def setUpClass(cls):
        cls.res = autopilot_steps.run()

    def test_roll_steps(self):
        for s in self.res["steps"]:
            name = "%g -> %g" % (s["from_deg"], s["to_deg"])
            self.assertAlmostEqual(s["roll_before_step_deg"], s["from_deg"], delta=0.2, msg=name)
            self.assertGreater(s["rise_time_s"], 0.3, name)
            self.assertLess(s["rise_time_s"], 0.7, name)
            self.assertLess(s["overshoot_pct"], 6.0, name)
            self.assertLess(s["settling_time_s"], 1.0, name)
            self.assertAlmostEqual(s["roll_at_2s_deg"], s["to_deg"], delta=0.5, msg=name)
            self.assertAlmostEqual(s["final_deg"], s["to_deg"], delta=0.4, msg=name)

    def test_bank_holds_altitude_and_airspeed(self):
        b = self.res["bank"]
        self.assertLess(b["max_altitude_deviation_m"], 1.5)
        self.assertLess(b["steady_altitude_deviation_m"], 0.2)
        self.assertLess(b["max_airspeed_deviation_mps"], 0.6)
        roll = [p[3] for p in b["series"]]
        self.assertAlmostEqual(roll[-1], 30.0, delta=0.3)


def two_aircraft():
    return [{"id": 0, "x_m": 0.0, "y_m": 0.0, "altitude_m": 170.0, "heading_rad": 0.5, "airspeed_mps": 18.0},
            {"id": 3, "x_m": 150.0, "y_m": -80.0, "altitude_m": 200.0, "heading_rad": 2.0, "airspeed_mps": 18.0}]


def fly(plant, steps, setpoints):
    return [plant.step(setpoints(k)) for k in range(steps)]


class Plant(unittest.TestCase):
    def test_deterministic_for_a_seed(self):
        sched = lambda k: [math.radians(10 * ((k // 3) % 4 - 1)), math.radians(-10)]
        a = fly(fj.Plant(two_aircraft(), seed=7, wind=(5.0, 270.0), turbulence="moderate"), 15, sched)
        b = fly(fj.Plant(two_aircraft(), seed=7, wind=(5.0, 270.0), turbulence="moderate"), 15, sched)
        c = fly(fj.Plant(two_aircraft(), seed=8, wind=(5.0, 270.0), turbulence="moderate"), 15, sched)
        self.assertEqual(json.dumps(a), json.dumps(b))
        self.assertNotEqual(json.dumps(a), json.dumps(c))
        # the two aircraft have their own turbulence: same setpoints, different roll noise
        p = fj.Plant([two_aircraft()[1], dict(two_aircraft()[1], id=4)], seed=7, turbulence="moderate")
        s = fly(p, 3, lambda k: [0.0, 0.0])[-1][-1]
        self.assertNotEqual(s[0]["roll_rad"], s[1]["roll_rad"])

    def test_state_frames_and_turn_direction(self):
        p = fj.Plant([{"heading_rad": 0.0, "altitude_m": 200.0}], seed=1)
        s0 = p.states()[0]
        self.assertAlmostEqual(s0["heading_rad"], 0.0, places=9)    # east
        self.assertAlmostEqual(s0["airspeed_mps"], 18.0, places=3)
        s = fly(p, 5, lambda k: [math.radians(20.0)])[-1][-1][0]
        self.assertGreater(s["roll_rad"], math.radians(19))        # right wing down
        self.assertLess(s["heading_rad"], -0.5)                     # turning right: clockwise
        self.assertAlmostEqual(s["t_s"], 10.0, places=12)
        # roughly the coordinated-turn rate g tan(phi) / V after the roll-in
        p2 = fj.Plant([{"heading_rad": 0.0}], seed=1)
        h = [st[-1][0]["heading_rad"] for st in fly(p2, 4, lambda k: [math.radians(20.0)])]
        rate = fj.wrap_pi(h[3] - h[2]) / 2.0
        self.assertAlmostEqual(rate, -9.81 * math.tan(math.radians(20)) / 18.0, delta=0.02)

    def test_wind_moves_the_ground_track_not_the_heading(self):
        calm = fly(fj.Plant([{"heading_rad": math.pi / 2}], seed=2), 10, lambda k: [0.0])[-1][-1][0]
        windy = fly(fj.Plant([{"heading_rad": math.pi / 2}], seed=2, wind=(5.0, 270.0)), 10, lambda k: [0.0])[-1][-1][0]
        self.assertAlmostEqual(windy["heading_rad"], calm["heading_rad"], delta=1e-3)
        self.assertAlmostEqual(windy["x_m"] - calm["x_m"], 5.0 * 20.0, delta=1.0)   # blown east 5 m/s
        self.assertAlmostEqual(windy["y_m"], calm["y_m"], delta=1.0)
        self.assertAlmostEqual(windy["course_rad"], math.atan2(18.0, 5.0), delta=0.01)
        self.assertAlmostEqual(windy["airspeed_mps"], 18.0, delta=0.1)
        self.assertAlmostEqual(windy["groundspeed_mps"], math.hypot(18.0, 5.0), delta=0.1)

    def test_turbulence_moves_the_aircraft(self):
        def rolls(turbulence):
            p = fj.Plant([{}], seed=2, turbulence=turbulence, samples_per_step=8)
            return [s[0]["roll_rad"] for st in fly(p, 15, lambda k: [0.0]) for s in st]
        rms = lambda v: math.sqrt(sum(x * x for x in v) / len(v))
        calm, light, moderate = rolls("none"), rolls("light"), rolls("moderate")
        self.assertLess(rms(calm), math.radians(0.05))
        self.assertGreater(rms(light), math.radians(0.1))
        self.assertGreater(rms(moderate), 1.5 * rms(light))
        self.assertLess(rms(moderate), math.radians(5))

    def test_samples_per_step(self):
        p = fj.Plant([{}], seed=1, samples_per_step=4)
        s = p.step([0.1])
        self.assertEqual([x[0]["t_s"] for x in s], [0.5, 1.0, 1.5, 2.0])


def serve(lines):
    r = subprocess.run([sys.executable, "-P", "-m", "flock.jsbsim"], input="".join(json.dumps(x) + "\n" if not isinstance(x, str) else x
                                                           for x in lines),
                       capture_output=True, text=True, timeout=120)
    return r.returncode, [json.loads(x) for x in r.stdout.splitlines()], r.stderr


class Protocol(unittest.TestCase):
    def test_session(self):
        init = {"op": "init", "seed": 3, "wind": {"speed_mps": 5, "from_deg": 270}, "turbulence": "light",
                "aircraft": two_aircraft()}
        rc, out, err = serve([init, {"op": "step", "roll_setpoints_rad": [0.1745, -0.1745]},
                              {"op": "step", "roll_setpoints_rad": [0.0, 0.0]}, {"op": "quit"}])
        self.assertEqual(rc, 0, err)
        self.assertEqual(len(out), 4)
        self.assertTrue(all(o["ok"] for o in out))
        self.assertEqual([o["t_s"] for o in out[:3]], [0.0, 2.0, 4.0])
        self.assertEqual([a["id"] for a in out[1]["aircraft"]], [0, 3])
        for k in ("x_m", "y_m", "altitude_m", "heading_rad", "course_rad", "roll_rad", "airspeed_mps",
                  "groundspeed_mps", "roll_setpoint_rad", "t_s"):
            self.assertIn(k, out[1]["aircraft"][0])
        # the library gives the same numbers
        p = fj.Plant(two_aircraft(), seed=3, wind=(5.0, 270.0), turbulence="light")
        p.step([0.1745, -0.1745])
        self.assertEqual(json.dumps(p.step([0.0, 0.0])[-1]), json.dumps(out[2]["aircraft"]))

    def test_refusals(self):
        good = {"op": "init", "aircraft": [{}]}
        cases = [
            (["not json\n"], "not JSON"),
            ([{"op": "step", "roll_setpoints_rad": [0.0]}], "step before init"),
            ([good, {"op": "step", "roll_setpoints_rad": [0.0, 0.1]}], "list of 1 numbers"),
            ([good, {"op": "step", "roll_setpoints_rad": [float("nan")]}], "not JSON|must be a number"),
            ([good, {"op": "step", "roll_setpoints_rad": [3.0]}], r"in \[-1, 1\] rad"),
            ([{"op": "init", "aircraft": [{"altitude_m": "high"}]}], "altitude_m must be a number"),
            ([{"op": "init", "aircraft": [{"speed": 18}]}], "unknown field 'speed'"),
            ([{"op": "init", "aircraft": [{}], "turbulence": "hurricane"}], "turbulence must be one of"),
            ([{"op": "init", "aircraft": [{}], "wind": {"speed_mps": 50, "from_deg": 0}}], "wind speed"),
            ([{"op": "init", "aircraft": [{}], "step_s": 0.1234}], "whole number of JSBSim steps"),
            ([{"op": "fly"}], "unknown op 'fly'"),
            (["[1, 2]\n"], "object with a string field op"),
        ]
        for lines, pattern in cases:
            rc, out, err = serve(lines)
            self.assertEqual(rc, 3, (lines, err))  # a bad input (docs/architecture.md)
            self.assertFalse(out[-1]["ok"])
            self.assertRegex(out[-1]["error"], pattern)
            self.assertEqual(len(err.strip().splitlines()), 1, err)
            self.assertTrue(err.startswith("flock-jsbsim: error: "), err)

    def test_mutated_requests_give_clean_errors(self):
        """Requests with fields replaced by odd values: a reply and status 0 or 2, never a traceback."""
        rng = random.Random(1)
        odd = [None, True, 1, -1, 0.5, 1e308, 10**400, "x", [], {}, [1], {"a": 1}, -5, 3000, "moderate", [0.1]]

        def mutate(o):
            if isinstance(o, dict):
                o = dict(o)
                if o and rng.random() < 0.7:
                    k = rng.choice(list(o))
                    o[k] = mutate(o[k]) if rng.random() < 0.5 else rng.choice(odd)
                if rng.random() < 0.1:
                    o[rng.choice(["zz", "op", "x_m"])] = rng.choice(odd)
                return o
            if isinstance(o, list):
                o = list(o)
                if o and rng.random() < 0.7:
                    i = rng.randrange(len(o))
                    o[i] = mutate(o[i])
                if rng.random() < 0.1:
                    o.append(rng.choice(odd))
                return o
            return rng.choice(odd)

        init = {"op": "init", "seed": 1, "wind": {"speed_mps": 5, "from_deg": 270}, "turbulence": "light",
                "step_s": 2.0, "samples_per_step": 2, "aircraft": [dict(two_aircraft()[0], roll_rad=0.0)]}
        refused = 0
        for _ in range(150):
            lines = json.dumps(mutate(init)) + "\n" + json.dumps(mutate({"op": "step", "roll_setpoints_rad": [0.1]})) + "\n"
            out, err = io.StringIO(), io.StringIO()
            with contextlib.redirect_stderr(err):
                rc = fj.serve(io.StringIO(lines), out)
            self.assertIn(rc, (0, 3))
            replies = [json.loads(x) for x in out.getvalue().splitlines()]
            self.assertTrue(replies)
            if rc == 3:
                refused += 1
                self.assertFalse(replies[-1]["ok"])
                self.assertEqual(len(err.getvalue().splitlines()), 1)
        self.assertGreater(refused, 50)


if __name__ == "__main__":
    unittest.main(verbosity=2)
