/* Built against a runtime configured with FLOCK_NO_ERRSTR=ON: the definition reaches this
 * file through the package, and flock_strerror() returns "" for every code. */
#include <stdio.h>
#include <string.h>

#include <flock/flock.h>

#ifndef FLOCK_NO_ERRSTR
#error "FLOCK_NO_ERRSTR was not passed on to a user of a runtime built with it"
#endif

int main(void)
{
    const int codes[] = {FLOCK_OK, FLOCK_CLAMPED, FLOCK_EINVAL, FLOCK_ENONFINITE, FLOCK_ERANGE, FLOCK_EGRID,
                         FLOCK_EPARAM, FLOCK_ETRUNC, FLOCK_EMAGIC, FLOCK_EVERSION, FLOCK_EHEADER, FLOCK_ECRC,
                         FLOCK_EOFFSET, FLOCK_EPAYLOAD, -999, 12345};
    size_t i;
    for (i = 0; i < sizeof codes / sizeof codes[0]; ++i) {
        const char *s = flock_strerror(codes[i]);
        if (s == NULL || strcmp(s, "") != 0) {
            fprintf(stderr, "no_errstr: flock_strerror(%d) = \"%s\", want \"\"\n", codes[i], s ? s : "(null)");
            return 1;
        }
    }
    printf("no_errstr: flock %s without message texts: flock_strerror() is \"\" for all %zu codes\n",
           FLOCK_VERSION_STRING, sizeof codes / sizeof codes[0]);
    return 0;
}
