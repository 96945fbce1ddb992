#!/usr/bin/env python3
"""The gust field against its model (docs/jsbsim.md, "The gust field"): the two-point correlations
of the sampled components at 0..300 m along and across the wind and their spectra along a path,
with the Dryden formulas, printed and drawn.

usage: .venv/bin/python benchmarks/flight/gust_field_figure.py [PNG] (default docs/jsbsim-gust-field.png)"""
import os
import sys

import numpy as np

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from flock import gust_field as gf  # noqa: E402 (PYTHONPATH: python/)


def main(argv):
    png = argv[0] if argv else os.path.join(REPO, "docs", "jsbsim-gust-field.png")
    seps = np.array([0, 10, 25, 50, 75, 100, 150, 200, 300, 450, 600], float)
    c, f = gf.measured_correlations(range(8), 2000, separations_m=seps)
    lu, lw = f.scale_uv_m, f.scale_w_m
    su, sw = f.sigmas(200.0)
    print("moderate, 200 m: sigma_u = sigma_v %.2f m/s, sigma_w %.2f m/s, L_u = L_v %.0f m, L_w %.0f m; 8 fields x 2000 points"
          % (su, sw, lu, lw))
    print("%6s | %-23s | %-23s | %s" % ("r, m", "along: u (f) v (g) w (g)", "across: u (g) v (f) w (g)", "model f, g, g_w"))
    for r in gf.SEPARATIONS_M:
        a, b = c[("along", r)], c[("across", r)]
        print("%6.0f | %6.3f %6.3f %6.3f    | %6.3f %6.3f %6.3f    | %.3f %.3f %.3f" % (
            r, a[0], a[1], a[2], b[0], b[1], b[2], gf.dryden_f(r, lu), gf.dryden_g(r, lu), gf.dryden_g(r, lw)))
    omega, psd, _ = gf.measured_spectra(range(8))
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(11, 4.2))
    rr = np.linspace(0, seps[-1], 200)
    ax.plot(rr, gf.dryden_f(rr, lu), "k-", lw=1, label="f(r) = exp(-r/L_u)")
    ax.plot(rr, gf.dryden_g(rr, lu), "k--", lw=1, label="g(r), L_u")
    ax.plot(rr, gf.dryden_g(rr, lw), "k:", lw=1, label="g(r), L_w")
    for key, comp, mk, lab in ((("along", 0), 0, "o", "u along the wind"), (("across", 1), 1, "s", "v across the wind"),
                               (("along", 1), 1, "^", "v along the wind"), (("across", 0), 0, "v", "u across the wind"),
                               (("along", 2), 2, "x", "w along the wind")):
        ax.plot(seps, [c[(key[0], r)][comp] for r in seps], mk, label=lab)
    ax.set_xlabel("separation r, m")
    ax.set_ylabel("correlation coefficient")
    ax.set_title("two-point correlation (moderate, 200 m)")
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3)
    m = omega > 0
    for i, (name, model) in enumerate((("u", gf.dryden_psd_u(omega, su, lu)), ("v", gf.dryden_psd_v(omega, su, lu)),
                                       ("w", gf.dryden_psd_v(omega, sw, lw)))):
        line, = bx.loglog(omega[m], psd[i][m], lw=0.5, alpha=0.6, label="%s sampled" % name)
        bx.loglog(omega[m], model[m], "-", color=line.get_color(), lw=1.5, label="%s Dryden" % name)
    bx.set_xlim(1e-3, 0.8)
    bx.set_xlabel("spatial frequency, rad/m")
    bx.set_ylabel("one-sided PSD, (m/s)^2 / (rad/m)")
    bx.set_title("spectra along a straight path")
    bx.legend(fontsize=7)
    bx.grid(alpha=0.3, which="both")
    fig.tight_layout()
    fig.savefig(png, dpi=100)
    print("wrote %s" % png)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
