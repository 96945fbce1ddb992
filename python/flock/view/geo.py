"""Latitude and longitude of the flock's local frame for flock-view, through flock-mavlink's own
geodetic code (tools/mavlink/geodetic.c, built into libflock_view_geodetic.so: python/CMakeLists.txt
puts it in the build tree's python/flock/view/ and installs it in share/flock/python/flock/view/;
it is looked for along flock.view's __path__, FLOCK_VIEW_GEODETIC overrides it):
the origin is parsed as the bridge parses its --origin, and a local east/north/up point is
mapped back by Newton's method on the bridge's geo_to_enu, so the page and the bridge agree to
well under a millimetre."""
import ctypes
import math
import os

import flock.view
from flock import cli

LIB_NAME = "libflock_view_geodetic.so"


def find_lib():
    """The library's path: FLOCK_VIEW_GEODETIC, else the first flock.view directory that holds it; None."""
    if os.environ.get("FLOCK_VIEW_GEODETIC"):
        return os.environ["FLOCK_VIEW_GEODETIC"]
    for d in flock.view.__path__:
        if os.path.isfile(os.path.join(d, LIB_NAME)):
            return os.path.join(d, LIB_NAME)
    return None


M_PER_DEG = 111320.0  # first guess only; Newton's steps use the exact mapping


class GeoOrigin(ctypes.Structure):
    _fields_ = [("lat_deg", ctypes.c_double), ("lon_deg", ctypes.c_double), ("alt_m", ctypes.c_double),
                ("ecef", ctypes.c_double * 3), ("sin_lat", ctypes.c_double), ("cos_lat", ctypes.c_double),
                ("sin_lon", ctypes.c_double), ("cos_lon", ctypes.c_double)]


class GeoError(cli.Refusal):
    """A bad --origin (EXIT_USAGE), or no geodetic library to read it with (EXIT_IO, the environment)."""

    def __init__(self, message, code=cli.EXIT_USAGE):
        super().__init__(message, code)


class Origin:
    def __init__(self, text):
        lib = find_lib()
        if lib is None:
            raise GeoError("--origin needs %s (flock-mavlink's geodetic code, built with flock-view) in one of %s"
                           % (LIB_NAME, ", ".join(flock.view.__path__)), cli.EXIT_IO)
        try:
            self.lib = ctypes.CDLL(lib)
        except OSError as e:
            raise GeoError("--origin needs %s (built with flock-mavlink's geodetic code): %s" % (lib, e),
                           cli.EXIT_IO) from None
        self.lib.geo_origin_parse.argtypes = [ctypes.POINTER(GeoOrigin), ctypes.c_char_p]
        d = ctypes.c_double
        self.lib.geo_to_enu.argtypes = [ctypes.POINTER(GeoOrigin), d, d, d] + [ctypes.POINTER(d)] * 3
        self.o = GeoOrigin()
        if self.lib.geo_origin_parse(ctypes.byref(self.o), text.encode()) != 0:
            raise GeoError("--origin '%s': expected LAT,LON,ALT (deg, deg, m) in range, as flock-mavlink's" % text)
        self.text = "%.7f,%.7f,%.1f" % (self.o.lat_deg, self.o.lon_deg, self.o.alt_m)

    def enu(self, lat, lon, h):
        e, n, u = ctypes.c_double(), ctypes.c_double(), ctypes.c_double()
        self.lib.geo_to_enu(ctypes.byref(self.o), lat, lon, h, ctypes.byref(e), ctypes.byref(n), ctypes.byref(u))
        return e.value, n.value, u.value

    def latlon(self, east, north, up):
        """(lat, lon) in degrees of a local point; None where it does not converge (far outside)."""
        if not all(math.isfinite(v) for v in (east, north, up)) or max(abs(east), abs(north)) > 1e6:
            return None
        lat = self.o.lat_deg + north / M_PER_DEG
        lon = self.o.lon_deg + east / (M_PER_DEG * max(math.cos(math.radians(self.o.lat_deg)), 1e-6))
        h = self.o.alt_m + up
        step = 1e-6  # deg, for the Jacobian
        for _ in range(8):
            e, n, u = self.enu(lat, lon, h)
            re, rn = east - e, north - n
            if abs(re) < 1e-6 and abs(rn) < 1e-6:
                return [lat, lon]
            e1, n1, _u = self.enu(lat + step, lon, h)
            e2, n2, _u = self.enu(lat, lon + step, h)
            a, b, c, dd = (e1 - e) / step, (e2 - e) / step, (n1 - n) / step, (n2 - n) / step
            det = a * dd - b * c
            if det == 0 or not math.isfinite(det):
                return None
            lat += (dd * re - b * rn) / det
            lon += (a * rn - c * re) / det
            h += up - u
        return None
