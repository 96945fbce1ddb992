/* clock.c - see flock/host/clock.h. */
#include "flock/host/clock.h"

#include <time.h>

static int64_t clock_us(clockid_t id)
{
    struct timespec ts;
    clock_gettime(id, &ts);
    return (int64_t)ts.tv_sec * 1000000 + ts.tv_nsec / 1000;
}

int64_t host_wall_us(void)
{
    return clock_us(CLOCK_REALTIME);
}

int64_t host_mono_us(void)
{
    return clock_us(CLOCK_MONOTONIC);
}
