/*
 * parse.h - checked number parsing for command-line options and text files.
 *
 * A number is accepted only when the whole text is the number (no leading
 * or trailing blanks or characters), it is finite, it did not overflow and
 * it lies in [lo, hi]. Each function returns a host_parse_status_t and
 * leaves *out untouched on error.
 *
 * host_option_error() prints the one refusal line every program uses,
 *   "flock-follower: --step-s: 'abc' is not a number"
 *   "flock-follower: --step-s: '9000' is out of range (0 .. 3600)"
 * and returns HOST_EXIT_USAGE, so that an option parser can say
 *   return host_option_error("flock-follower", "--step-s", optarg, st, 0, 3600);
 */
#ifndef FLOCK_HOST_PARSE_H
#define FLOCK_HOST_PARSE_H

#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

typedef enum host_parse_status {
    HOST_PARSE_OK = 0,
    HOST_PARSE_SYNTAX = 1, /* not a number: empty, blanks, trailing characters */
    HOST_PARSE_RANGE = 2   /* a number, but not finite, overflowed or outside [lo, hi] */
} host_parse_status_t;

/* A finite double in [lo, hi] (strtod syntax: decimal or hex, exponent). */
host_parse_status_t host_parse_double(const char *text, double lo, double hi, double *out);

/* A decimal integer in [lo, hi] (strtoll, base 10, optional sign). */
host_parse_status_t host_parse_int64(const char *text, int64_t lo, int64_t hi, int64_t *out);

/*
 * seconds -> microseconds, rounded to the nearest microsecond; refuses
 * (HOST_PARSE_RANGE) a non-finite value and one whose microseconds do not
 * fit int64_t, where a plain (int64_t)(s * 1e6) would be undefined.
 */
host_parse_status_t host_seconds_to_us(double seconds, int64_t *us);

/* A seconds option in [lo_s, hi_s], converted with host_seconds_to_us(). */
host_parse_status_t host_parse_seconds_us(const char *text, double lo_s, double hi_s, int64_t *us);

/* "is not a number" / "is out of range" / "is a valid number". */
const char *host_parse_status_text(host_parse_status_t status);

/*
 * Prints "<program>: <option>: '<text>' <status text>[ (lo .. hi)]" on stderr
 * (the range only for HOST_PARSE_RANGE with lo <= hi) and returns
 * HOST_EXIT_USAGE.
 */
int host_option_error(const char *program, const char *option, const char *text, host_parse_status_t status,
                      double lo, double hi);

#ifdef __cplusplus
}
#endif

#endif /* FLOCK_HOST_PARSE_H */
