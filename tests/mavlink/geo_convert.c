/* geo_convert - flock-mavlink's geodetic conversion as a filter, for test_geodetic.py:
 * argv: LAT,LON,ALT origin; stdin lines "lat lon h yaw_deg"; stdout "east north up heading_deg"
 * (heading: flock's, counter-clockwise from the origin frame's east, from MAVLink's yaw). */
#include <stdio.h>

#include "bridge_core.h"
#include "flock/host/angle.h"

int main(int argc, char **argv)
{
    geo_origin_t o;
    double lat, lon, h, yaw;
    if (argc != 2 || geo_origin_parse(&o, argv[1]) != 0) {
        fprintf(stderr, "usage: geo_convert LAT,LON,ALT < points\n");
        return 2;
    }
    while (scanf("%lf %lf %lf %lf", &lat, &lon, &h, &yaw) == 4) {
        double e, n, u;
        const double hd = (double)bridge_heading_from_yaw((float)host_deg_to_rad(yaw),
                                                          geo_north_rotation(&o, lat, lon));
        geo_to_enu(&o, lat, lon, h, &e, &n, &u);
        printf("%.6f %.6f %.6f %.6f\n", e, n, u, host_rad_to_deg(hd));
    }
    return 0;
}
