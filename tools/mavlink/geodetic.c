/* geodetic.c - see geodetic.h. WGS-84: a = 6378137 m, f = 1/298.257223563. */
#include "geodetic.h"
#include "flock/host/angle.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#define GEO_A 6378137.0
#define GEO_F (1.0 / 298.257223563)
#define GEO_E2 (GEO_F * (2.0 - GEO_F))

static double rad(double deg) { return host_deg_to_rad(deg); }

void geo_to_ecef(double lat_deg, double lon_deg, double h_m, double ecef[3])
{
    const double sl = sin(rad(lat_deg)), cl = cos(rad(lat_deg));
    const double n = GEO_A / sqrt(1.0 - GEO_E2 * sl * sl);
    ecef[0] = (n + h_m) * cl * cos(rad(lon_deg));
    ecef[1] = (n + h_m) * cl * sin(rad(lon_deg));
    ecef[2] = (n * (1.0 - GEO_E2) + h_m) * sl;
}

int geo_origin_init(geo_origin_t *o, double lat_deg, double lon_deg, double alt_m)
{
    if (!(fabs(lat_deg) <= 90.0 && fabs(lon_deg) <= 180.0 && fabs(alt_m) <= 1e5)) {
        return -1;
    }
    o->lat_deg = lat_deg;
    o->lon_deg = lon_deg;
    o->alt_m = alt_m;
    o->sin_lat = sin(rad(lat_deg));
    o->cos_lat = cos(rad(lat_deg));
    o->sin_lon = sin(rad(lon_deg));
    o->cos_lon = cos(rad(lon_deg));
    geo_to_ecef(lat_deg, lon_deg, alt_m, o->ecef);
    return 0;
}

int geo_origin_parse(geo_origin_t *o, const char *text)
{
    double v[3];
    char *end = NULL;
    const char *p = text;
    int i;
    for (i = 0; i < 3; i++) {
        v[i] = strtod(p, &end);
        if (end == p || (i < 2 && *end != ',') || (i == 2 && *end != '\0')) {
            return -1;
        }
        p = end + 1;
    }
    return geo_origin_init(o, v[0], v[1], v[2]);
}

/* ECEF vector -> origin ENU components. */
static void rotate_enu(const geo_origin_t *o, const double d[3], double *e, double *n, double *u)
{
    *e = -o->sin_lon * d[0] + o->cos_lon * d[1];
    *n = -o->sin_lat * o->cos_lon * d[0] - o->sin_lat * o->sin_lon * d[1] + o->cos_lat * d[2];
    *u = o->cos_lat * o->cos_lon * d[0] + o->cos_lat * o->sin_lon * d[1] + o->sin_lat * d[2];
}

void geo_to_enu(const geo_origin_t *o, double lat_deg, double lon_deg, double h_m,
                double *east_m, double *north_m, double *up_m)
{
    double p[3], d[3];
    geo_to_ecef(lat_deg, lon_deg, h_m, p);
    d[0] = p[0] - o->ecef[0];
    d[1] = p[1] - o->ecef[1];
    d[2] = p[2] - o->ecef[2];
    rotate_enu(o, d, east_m, north_m, up_m);
}

double geo_north_rotation(const geo_origin_t *o, double lat_deg, double lon_deg)
{
    /* true north at (lat, lon) as an ECEF unit vector, seen in the origin's frame */
    const double sl = sin(rad(lat_deg)), cl = cos(rad(lat_deg));
    const double so = sin(rad(lon_deg)), co = cos(rad(lon_deg));
    const double north[3] = {-sl * co, -sl * so, cl};
    double e, n, u;
    rotate_enu(o, north, &e, &n, &u);
    (void)u;
    return atan2(-e, n); /* counter-clockwise from the origin's north */
}
