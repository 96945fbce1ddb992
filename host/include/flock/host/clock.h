/*
 * clock.h - the two clocks of the host programs, in microseconds.
 *
 * host_wall_us(): UNIX time (CLOCK_REALTIME), the time base of every LCM
 * message's utime. host_mono_us(): CLOCK_MONOTONIC, for timeouts and
 * periods (it never jumps when the wall clock is set).
 */
#ifndef FLOCK_HOST_CLOCK_H
#define FLOCK_HOST_CLOCK_H

#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

int64_t host_wall_us(void);
int64_t host_mono_us(void);

#ifdef __cplusplus
}
#endif

#endif /* FLOCK_HOST_CLOCK_H */
