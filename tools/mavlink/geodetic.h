/*
 * geodetic.h - WGS-84 latitude/longitude/height to the flock's local east-north-up frame
 * around a geodetic origin (docs/mavlink.md, "Frames"). Exact (through earth-centred,
 * earth-fixed coordinates), no flat-earth approximation.
 */
#ifndef FLOCK_GEODETIC_H
#define FLOCK_GEODETIC_H

#ifdef __cplusplus
extern "C" {
#endif

typedef struct geo_origin {
    double lat_deg, lon_deg, alt_m;
    double ecef[3];
    double sin_lat, cos_lat, sin_lon, cos_lon;
} geo_origin_t;

/* 0 on success, -1 if the origin is out of range (|lat| > 90, |lon| > 180, |alt| > 1e5, NaN). */
int geo_origin_init(geo_origin_t *o, double lat_deg, double lon_deg, double alt_m);
/* "lat,lon,alt" (degrees, degrees, m) -> origin; -1 on a malformed or out-of-range text. */
int geo_origin_parse(geo_origin_t *o, const char *text);
void geo_to_ecef(double lat_deg, double lon_deg, double h_m, double ecef[3]);
void geo_to_enu(const geo_origin_t *o, double lat_deg, double lon_deg, double h_m,
                double *east_m, double *north_m, double *up_m);
/* Angle from the origin frame's north to true north at (lat, lon), counter-clockwise, rad
 * (the meridian convergence; about dlon sin(lat), 0.0016 rad 10 km east at 45 deg). */
double geo_north_rotation(const geo_origin_t *o, double lat_deg, double lon_deg);

#ifdef __cplusplus
}
#endif
#endif
