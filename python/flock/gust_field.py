"""One spatial turbulence field for the whole flock (docs/jsbsim.md, "The gust field").

A frozen Dryden field of the MIL-F-8785C low-altitude model (below 1000 ft), carried by the mean
wind and sampled at each aircraft's position and altitude, so that aircraft a few tens of metres
apart fly through partly the same gusts.

Construction: a sum of random Fourier modes (Kraichnan), each a plane wave
A_n s_n cos(k_n . x + phi_n) with its wave vector k_n uniform in direction, its magnitude
stratified over a log-spaced band, its polarisation s_n a unit vector normal to k_n (the field is
divergence free) and A_n = 2 sqrt(E(k_n) k_n dln k), where E is the Dryden energy spectrum

    E(k) = (8 / pi) sigma^2 L (k L)^4 / (1 + (k L)^2)^3.

An isotropic field with this spectrum has the Dryden correlations along a separation r:
longitudinal f(r) = exp(-r/L) and transverse g(r) = (1 - r / (2 L)) exp(-r/L), and along a
straight path the Dryden spectra of MIL-F-8785C. The low-altitude model is not isotropic: the
horizontal components (sigma_u = sigma_v, L_u = L_v) come from one such field, the vertical
component (sigma_w, L_w = h) from a second, independent one. Scale lengths are taken at the
flock's reference altitude (they change by 3 % between 170 and 230 m), intensities at each
sample's own altitude. Everything is deterministic from the seed.
"""
import math

import numpy as np

FT = 0.3048
KT = 0.514444
# Wind speed at 20 ft that sets the low-altitude intensity (sigma_w = 0.1 W20), MIL-F-8785C.
W20_KT = {"light": 15.0, "moderate": 30.0, "severe": 45.0}
MODES = 1000                 # plane waves per field
BAND = (1e-2, 300.0)         # k L range of the modes: 99.4 % of the variance (the rest above k L = 300)


def low_altitude(h_m, w20_kt):
    """MIL-F-8785C below 1000 ft: (sigma_u, sigma_w) in m/s and (L_u, L_w) in m at altitude h_m.
    sigma_v = sigma_u, L_v = L_u."""
    h_ft = min(max(h_m / FT, 10.0), 1000.0)
    c = 0.177 + 0.000823 * h_ft
    sigma_w = 0.1 * w20_kt * KT
    return sigma_w / c**0.4, sigma_w, h_ft / c**1.2 * FT, h_ft * FT


def dryden_energy(k, sigma, scale_m):
    """Dryden 3-D energy spectrum E(k), m^3/s^2 (integral over k: 1.5 sigma^2)."""
    kl = k * scale_m
    return 8.0 / math.pi * sigma**2 * scale_m * kl**4 / (1.0 + kl**2) ** 3


def dryden_f(r, scale_m):
    """Longitudinal correlation coefficient at separation r (component along the separation)."""
    return np.exp(-np.asarray(r, float) / scale_m)


def dryden_g(r, scale_m):
    """Transverse correlation coefficient at separation r (component across the separation)."""
    r = np.asarray(r, float)
    return (1.0 - r / (2.0 * scale_m)) * np.exp(-r / scale_m)


def dryden_psd_u(omega, sigma, scale_m):
    """One-sided spatial spectrum of the longitudinal component along a path, m^3/s^2 per rad/m
    (MIL-F-8785C Phi_u; its integral over omega in [0, inf) is sigma^2)."""
    ol = np.asarray(omega, float) * scale_m
    return sigma**2 * 2.0 * scale_m / math.pi / (1.0 + ol**2)


def dryden_psd_v(omega, sigma, scale_m):
    """As dryden_psd_u for a component across the path (MIL-F-8785C Phi_v, Phi_w)."""
    ol = np.asarray(omega, float) * scale_m
    return sigma**2 * scale_m / math.pi * (1.0 + 3.0 * ol**2) / (1.0 + ol**2) ** 2


class _Modes:
    """Unit-variance isotropic Dryden field of scale length scale_m (per component variance 1)."""

    def __init__(self, rng, scale_m, modes=MODES):
        lo, hi = math.log(BAND[0] / scale_m), math.log(BAND[1] / scale_m)
        dlnk = (hi - lo) / modes
        k = np.exp(lo + (np.arange(modes) + rng.random(modes)) * dlnk)
        cos_t = rng.uniform(-1.0, 1.0, modes)
        phi = rng.uniform(0.0, 2.0 * math.pi, modes)
        sin_t = np.sqrt(1.0 - cos_t**2)
        khat = np.stack([sin_t * np.cos(phi), sin_t * np.sin(phi), cos_t], axis=1)
        # Two unit vectors normal to khat, and a random polarisation between them.
        e1 = np.stack([-np.sin(phi), np.cos(phi), np.zeros(modes)], axis=1)
        e2 = np.cross(khat, e1)
        alpha = rng.uniform(0.0, 2.0 * math.pi, modes)
        pol = np.cos(alpha)[:, None] * e1 + np.sin(alpha)[:, None] * e2
        amp = 2.0 * np.sqrt(dryden_energy(k, 1.0, scale_m) * k * dlnk)
        self.wave = khat * k[:, None]                    # (modes, 3) rad/m
        self.phase = rng.uniform(0.0, 2.0 * math.pi, modes)
        self.vec = pol * amp[:, None]                    # (modes, 3) m/s

    def __call__(self, points):
        """Velocity (n, 3) at points (n, 3), m."""
        return np.cos(points @ self.wave.T + self.phase) @ self.vec


class GustField:
    """The flock's gust field for one intensity, wind and seed.

    sample(x_m, y_m, altitude_m, t_s) is the gust (east, north, up) in m/s at that place and
    time: the frozen field moves with the mean wind (wind = (speed m/s, from deg clockwise from
    north), as the plant's)."""

    def __init__(self, intensity, seed, reference_altitude_m=200.0, wind=(0.0, 0.0), modes=MODES):
        if intensity not in W20_KT:
            raise ValueError("gust field intensity must be one of %s" % "/".join(W20_KT))
        self.w20_kt = W20_KT[intensity]
        _, _, self.scale_uv_m, self.scale_w_m = low_altitude(reference_altitude_m, self.w20_kt)
        rng = np.random.default_rng([0x6757, seed])
        self._uv = _Modes(rng, self.scale_uv_m, modes)
        self._w = _Modes(rng, self.scale_w_m, modes)
        speed, from_deg = wind
        to = math.radians(from_deg + 180.0)   # where the air goes, clockwise from north
        self.wind_en = np.array([speed * math.sin(to), speed * math.cos(to)])

    def sigmas(self, altitude_m):
        """(sigma_u = sigma_v, sigma_w) in m/s at an altitude."""
        su, sw, _, _ = low_altitude(altitude_m, self.w20_kt)
        return su, sw

    def sample_many(self, points_m, t_s=0.0):
        """Gusts (n, 3: east, north, up) at points (n, 3: x east, y north, altitude)."""
        p = np.array(points_m, float, ndmin=2)
        alt = p[:, 2].copy()
        p[:, :2] -= self.wind_en * t_s             # the point's place in the moving air
        su, sw = zip(*(self.sigmas(h) for h in alt))
        out = np.empty_like(p)
        out[:, :2] = self._uv(p)[:, :2] * np.array(su)[:, None]
        out[:, 2] = self._w(p)[:, 2] * np.array(sw)
        return out

    def sample(self, x_m, y_m, altitude_m, t_s):
        g = self.sample_many([(x_m, y_m, altitude_m)], t_s)[0]
        return float(g[0]), float(g[1]), float(g[2])


# ----------------------------------------------------------------------------- checks

SEPARATIONS_M = (0.0, 25.0, 50.0, 100.0, 300.0)


def measured_correlations(seeds, points, intensity="moderate", altitude_m=200.0, wind=(5.0, 270.0),
                          separations_m=SEPARATIONS_M):
    """Spatial correlation coefficients of the sampled (along-wind, across-wind, up) gusts at
    separations along and across the wind, averaged over fields of the given seeds, each sampled
    at `points` random places: ({("along"|"across", r): array(3)}, the last field)."""
    to = math.radians(wind[1] + 180.0)
    along = np.array([math.sin(to), math.cos(to)])      # unit vector (east, north)
    across = np.array([-along[1], along[0]])
    rot = np.array([[along[0], along[1], 0], [across[0], across[1], 0], [0, 0, 1]])
    acc = {}
    for seed in seeds:
        f = GustField(intensity, seed, altitude_m, wind)
        rng = np.random.default_rng(100 + seed)
        base = np.column_stack([rng.uniform(-3e4, 3e4, (points, 2)), np.full(points, altitude_m)])
        su, sw = f.sigmas(altitude_m)
        norm = np.array([su**2, su**2, sw**2])
        g0 = f.sample_many(base) @ rot.T
        for name, d in (("along", along), ("across", across)):
            for r in separations_m:
                p = base.copy()
                p[:, :2] += r * d
                acc.setdefault((name, r), []).append((g0 * (f.sample_many(p) @ rot.T)).mean(0) / norm)
    return {k: np.mean(v, 0) for k, v in acc.items()}, f


def measured_spectra(seeds, n=8192, dx_m=4.0, intensity="moderate", altitude_m=200.0):
    """One-sided spectra (rad/m) of the (u, v, w) gusts along straight east-going paths (u along
    the path), averaged over two paths in each field of the given seeds: (omega, psd (3, m), field)."""
    psd = np.zeros((3, n // 2 + 1))
    s = np.arange(n) * dx_m
    count = 0
    for seed in seeds:
        f = GustField(intensity, seed, altitude_m)
        for lane in range(2):
            g = f.sample_many(np.column_stack([s, np.full(n, 5000.0 * lane), np.full(n, altitude_m)]))
            psd += (np.abs(np.fft.rfft(g - g.mean(0), axis=0)) ** 2 * dx_m / (math.pi * n)).T
            count += 1
    return 2 * math.pi * np.fft.rfftfreq(n, dx_m), psd / count, f
