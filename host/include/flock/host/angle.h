/*
 * angle.h - double-precision angle helpers of the host programs. The one pi
 * is the runtime's FLOCK_PI (flock/model.h); the runtime's float constants
 * are derived from it.
 */
#ifndef FLOCK_HOST_ANGLE_H
#define FLOCK_HOST_ANGLE_H

#include "flock/model.h"

#define HOST_PI FLOCK_PI
#define HOST_TWO_PI (2.0 * FLOCK_PI)
#define HOST_DEG_TO_RAD (FLOCK_PI / 180.0)
#define HOST_RAD_TO_DEG (180.0 / FLOCK_PI)

static inline double host_deg_to_rad(double deg)
{
    return deg * HOST_DEG_TO_RAD;
}

static inline double host_rad_to_deg(double rad)
{
    return rad * HOST_RAD_TO_DEG;
}

/* Wraps to [-pi, pi): the runtime's flock_wrap_angle_d(). */
static inline double host_wrap_pi(double rad)
{
    return flock_wrap_angle_d(rad);
}

/* Wraps degrees to [-180, 180). */
static inline double host_wrap_180(double deg)
{
    double d = fmod(deg + 180.0, 360.0);
    if (d < 0.0) {
        d += 360.0;
    }
    return d - 180.0;
}

#endif /* FLOCK_HOST_ANGLE_H */
