/* Links the installed runtime and checks one hand-worked relative state. */
#include <stdio.h>

#include <flock/model.h>

int main(void)
{
    flock_aircraft_t leader = {0.0f, 0.0f, 0.5f * FLOCK_PI_F, 0.0f, 18.0f, 0.0f};
    flock_aircraft_t follower = {50.0f, 0.0f, 0.0f, 0.0f, 18.0f, 0.0f};
    float z[FLOCK_DIMS];
    int status = flock_relative_state(&leader, &follower, z);
    if (status != FLOCK_OK || fabsf(z[FLOCK_Z2] + 50.0f) > 1e-3f) {
        fprintf(stderr, "consumer: unexpected result %d (%s), z2 = %g\n", status, flock_strerror(status),
                (double)z[FLOCK_Z2]);
        return 1;
    }
    printf("consumer: flock %s linked, z2 = %.1f m\n", FLOCK_VERSION_STRING, (double)z[FLOCK_Z2]);
    return 0;
}
