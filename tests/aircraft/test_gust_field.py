"""The flock's gust field (python/flock/gust_field.py) against the model's formulas: its two-point
correlations at 0, 25, 50, 100 and 300 m along and across the wind, its spectra along a straight
path, its intensities and scale lengths (MIL-F-8785C below 1000 ft), its advection by the wind,
and the plant's three ways of sharing turbulence (field, shared, independent). Run by ctest
(tests/aircraft/CMakeLists.txt) with the project's venv python."""
import json
import math
import unittest

import numpy as np

from flock import gust_field as gf


class GustField(unittest.TestCase):
    def test_intensities_and_scale_lengths(self):
        # MIL-F-8785C at 200 m (656 ft), moderate (W20 = 30 kt): sigma_w = 1.54 m/s,
        # sigma_u = sigma_w / (0.177 + 0.000823 h)^0.4, L_u = h / (0.177 + 0.000823 h)^1.2, L_w = h.
        su, sw, lu, lw = gf.low_altitude(200.0, 30.0)
        self.assertAlmostEqual(sw, 1.5433, places=3)
        self.assertAlmostEqual(su, 1.763, places=3)
        self.assertAlmostEqual(lu, 298.1, delta=0.2)
        self.assertAlmostEqual(lw, 200.0, places=6)
        # the energy spectrum holds 1.5 sigma^2 and the modes' band 99 % of it
        k = np.exp(np.linspace(math.log(1e-6), math.log(1e3), 200001))
        e = gf.dryden_energy(k, 2.0, 300.0)
        self.assertAlmostEqual(np.trapz(e * k, np.log(k)), 1.5 * 4.0, delta=0.01)
        band = (k * 300.0 >= gf.BAND[0]) & (k * 300.0 <= gf.BAND[1])
        self.assertGreater(np.trapz((e * k)[band], np.log(k)[band]) / 6.0, 0.99)

    def test_two_point_correlations(self):
        c, f = gf.measured_correlations(range(6), 1500)
        lu, lw = f.scale_uv_m, f.scale_w_m
        for r in gf.SEPARATIONS_M:
            fu, gu, gw = float(gf.dryden_f(r, lu)), float(gf.dryden_g(r, lu)), float(gf.dryden_g(r, lw))
            # along the wind: u longitudinal, v transverse; across: u transverse, v longitudinal;
            # w transverse in both.
            for name, want in (("along", (fu, gu, gw)), ("across", (gu, fu, gw))):
                got = c[(name, r)]
                for comp, w, g in zip("uvw", want, got):
                    self.assertAlmostEqual(g, w, delta=0.08, msg="%s %s at %g m: %.3f, model %.3f" % (comp, name, r, g, w))
        # aircraft 25 m apart share most of the gust; 300 m apart far less
        self.assertGreater(c[("along", 25.0)][0], 0.85)
        self.assertLess(c[("along", 300.0)][1], 0.35)

    def test_spectra_along_a_path(self):
        omega, psd, f = gf.measured_spectra(range(4))
        su, sw = f.sigmas(200.0)
        lu, lw = f.scale_uv_m, f.scale_w_m
        models = (gf.dryden_psd_u(omega, su, lu), gf.dryden_psd_v(omega, su, lu), gf.dryden_psd_v(omega, sw, lw))
        # compare in octave bands from omega = 0.01 to 0.5 rad/m (wavelengths 600 m to 13 m)
        edges = 0.01 * 2.0 ** np.arange(0, 6.5)
        for i, (comp, model) in enumerate(zip("uvw", models)):
            for lo, hi in zip(edges[:-1], edges[1:]):
                m = (omega >= lo) & (omega < hi)
                ratio = psd[i][m].sum() / model[m].sum()
                self.assertGreater(ratio, 0.6, "%s spectrum %.3f..%.3f rad/m: %.2f of the model's" % (comp, lo, hi, ratio))
                self.assertLess(ratio, 1.6, "%s spectrum %.3f..%.3f rad/m: %.2f of the model's" % (comp, lo, hi, ratio))

    def test_frozen_field_moves_with_the_wind(self):
        f = gf.GustField("light", 3, 200.0, (5.0, 270.0))   # from the west: the air moves east
        a = f.sample(100.0, 50.0, 200.0, 0.0)
        b = f.sample(100.0 + 5.0 * 12.0, 50.0, 200.0, 12.0)
        for x, y in zip(a, b):
            self.assertAlmostEqual(x, y, places=12)
        self.assertNotEqual(a, f.sample(100.0, 50.0, 200.0, 12.0))
        self.assertEqual(a, gf.GustField("light", 3, 200.0, (5.0, 270.0)).sample(100.0, 50.0, 200.0, 0.0))
        # the intensity scales with the level and the altitude (MIL-F-8785C: sigma_u falls with h)
        self.assertAlmostEqual(gf.GustField("severe", 3).sigmas(200.0)[1] / f.sigmas(200.0)[1], 3.0, places=9)
        self.assertGreater(f.sigmas(170.0)[0], f.sigmas(230.0)[0])

class PlantSharing(unittest.TestCase):
    """The plant's turbulence_field: field samples the field at each aircraft (JSBSim's own
    turbulence off); shared gives every aircraft the first one's stream; independent is as before."""

    @classmethod
    def setUpClass(cls):
        from flock import jsbsim as fj
        cls.fj = fj
        cls.pair = [{"id": 0, "x_m": 0.0, "y_m": 0.0, "altitude_m": 200.0, "heading_rad": 0.0},
                    {"id": 1, "x_m": 0.0, "y_m": 0.0, "altitude_m": 200.0, "heading_rad": 0.0}]

    def fly(self, field, aircraft=None, steps=4):
        p = self.fj.Plant(aircraft or self.pair, seed=5, turbulence="moderate", turbulence_field=field)
        for _ in range(steps):
            s = p.step([0.0] * len(p.aircraft))
        return p, s[-1]

    def test_field_and_limits(self):
        p, s = self.fly("field")
        self.assertIsNotNone(p.field)
        self.assertEqual(p.aircraft[0].fdm["atmosphere/turbulence/milspec/severity"], 0)
        g = p.aircraft[0].fdm["atmosphere/gust-north-fps"]
        self.assertNotEqual(g, 0.0)
        # two aircraft at the same place fly through the same gusts: the same flight
        self.assertEqual(json.dumps({k: v for k, v in s[0].items() if k != "id"}),
                         json.dumps({k: v for k, v in s[1].items() if k != "id"}))
        _, sh = self.fly("shared")
        self.assertEqual(sh[0]["roll_rad"], sh[1]["roll_rad"])
        _, ind = self.fly("independent")
        self.assertNotEqual(ind[0]["roll_rad"], ind[1]["roll_rad"])
        # independent is the plant's default and the streams of before
        q = self.fj.Plant(self.pair, seed=5, turbulence="moderate")
        for _ in range(4):
            t = q.step([0.0, 0.0])
        self.assertEqual(json.dumps(t[-1]), json.dumps(ind))
        with self.assertRaises(self.fj.PlantError):
            self.fj.Plant(self.pair, turbulence="moderate", turbulence_field="global")

if __name__ == "__main__":
    unittest.main()
