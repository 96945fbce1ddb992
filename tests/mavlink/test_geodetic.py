"""flock-mavlink's WGS-84 -> local ENU conversion and heading (tools/mavlink/geodetic.c, through
geo_convert) against PROJ (pyproj, an independent implementation: cart + topocentric). Points
up to 10 km from origins on both hemispheres, near the poles and the antimeridian; error in
position < 0.1 m (in fact ~1e-6 m), heading < 0.01 deg. usage: test_geodetic.py GEO_CONVERT"""
import math
import random
import subprocess
import sys

import pyproj

conv = sys.argv[1]
geod = pyproj.Geod(ellps="WGS84")
origins = [(46.5197, 6.6323, 380.0), (-33.86, 151.21, 20.0), (0.0, 0.0, 0.0), (78.2, 15.6, 10.0),
           (-54.8, -68.3, 5.0), (64.1, -179.9, 50.0), (35.0, 139.0, 1500.0)]
rng = random.Random(11)
worst_m, worst_deg, n = 0.0, 0.0, 0
for lat0, lon0, h0 in origins:
    topo = pyproj.Transformer.from_pipeline(
        "+proj=pipeline +step +proj=cart +ellps=WGS84 "
        "+step +proj=topocentric +ellps=WGS84 +lat_0=%r +lon_0=%r +h_0=%r" % (lat0, lon0, h0))
    pts = []
    for _ in range(200):
        az, dist = rng.uniform(-180, 180), rng.uniform(0, 10000)
        lon, lat, _ = geod.fwd(lon0, lat0, az, dist)
        pts.append((lat, lon, h0 + rng.uniform(-100, 600), rng.uniform(-180, 180)))
    inp = "".join("%.10f %.10f %.4f %.6f\n" % p for p in pts)
    out = subprocess.run([conv, "%r,%r,%r" % (lat0, lon0, h0)], input=inp, capture_output=True, text=True,
                         check=True).stdout.split("\n")
    for (lat, lon, h, yaw), line in zip(pts, out):
        e, nn, u, hd = (float(v) for v in line.split())
        re, rn, ru = topo.transform(lon, lat, h)
        err = math.sqrt((e - re) ** 2 + (nn - rn) ** 2 + (u - ru) ** 2)
        # the heading: a point 1 m along the yaw (clockwise from true north), seen in the frame
        lon2, lat2, _ = geod.fwd(lon, lat, yaw, 1.0)
        e2, n2, _ = topo.transform(lon2, lat2, h)
        ref = math.degrees(math.atan2(n2 - rn, e2 - re))
        dh = abs((hd - ref + 180.0) % 360.0 - 180.0)
        worst_m, worst_deg, n = max(worst_m, err), max(worst_deg, dh), n + 1
print("geodetic: %d points, worst position error %.2e m, worst heading error %.2e deg" % (n, worst_m, worst_deg))
if n != 200 * len(origins) or worst_m >= 0.1 or worst_deg >= 0.01:
    print("FAILED: position error < 0.1 m and heading error < 0.01 deg within 10 km")
    sys.exit(1)
