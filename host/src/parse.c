/* parse.c - see flock/host/parse.h. */
#include "flock/host/parse.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "flock/host/exit.h"

/* Text that strto* may take whole: not empty, not starting with a blank. */
static int plausible(const char *text)
{
    return text != NULL && text[0] != '\0' && !isspace((unsigned char)text[0]);
}

host_parse_status_t host_parse_double(const char *text, double lo, double hi, double *out)
{
    char *end = NULL;
    double v;
    if (!plausible(text)) {
        return HOST_PARSE_SYNTAX;
    }
    errno = 0;
    v = strtod(text, &end);
    if (end == text || *end != '\0') {
        return HOST_PARSE_SYNTAX;
    }
    /* ERANGE on underflow still gives a usable (tiny) value; on overflow v is +-HUGE_VAL */
    if (!isfinite(v) || (errno == ERANGE && fabs(v) > 1.0) || !(v >= lo && v <= hi)) {
        return HOST_PARSE_RANGE;
    }
    *out = v;
    return HOST_PARSE_OK;
}

host_parse_status_t host_parse_int64(const char *text, int64_t lo, int64_t hi, int64_t *out)
{
    char *end = NULL;
    long long v;
    if (!plausible(text)) {
        return HOST_PARSE_SYNTAX;
    }
    errno = 0;
    v = strtoll(text, &end, 10);
    if (end == text || *end != '\0') {
        return HOST_PARSE_SYNTAX;
    }
    if (errno == ERANGE || (int64_t)v < lo || (int64_t)v > hi) {
        return HOST_PARSE_RANGE;
    }
    *out = (int64_t)v;
    return HOST_PARSE_OK;
}

host_parse_status_t host_seconds_to_us(double seconds, int64_t *us)
{
    /* 2^63 is exact in double; every double below it in magnitude converts */
    const double limit = 9223372036854775808.0;
    const double v = seconds * 1e6;
    if (!isfinite(v)) {
        return HOST_PARSE_RANGE;
    }
    {
        const double r = v < 0.0 ? ceil(v - 0.5) : floor(v + 0.5);
        if (!(r > -limit && r < limit)) {
            return HOST_PARSE_RANGE;
        }
        *us = (int64_t)r;
    }
    return HOST_PARSE_OK;
}

host_parse_status_t host_parse_seconds_us(const char *text, double lo_s, double hi_s, int64_t *us)
{
    double s = 0.0;
    const host_parse_status_t st = host_parse_double(text, lo_s, hi_s, &s);
    if (st != HOST_PARSE_OK) {
        return st;
    }
    return host_seconds_to_us(s, us);
}

const char *host_parse_status_text(host_parse_status_t status)
{
    switch (status) {
    case HOST_PARSE_OK: return "is a valid number";
    case HOST_PARSE_SYNTAX: return "is not a number";
    case HOST_PARSE_RANGE: return "is out of range";
    }
    return "is not a number";
}

int host_option_error(const char *program, const char *option, const char *text, host_parse_status_t status,
                      double lo, double hi)
{
    if (status == HOST_PARSE_RANGE && lo <= hi) {
        fprintf(stderr, "%s: %s: '%s' %s (%g .. %g)\n", program, option, text ? text : "",
                host_parse_status_text(status), lo, hi);
    } else {
        fprintf(stderr, "%s: %s: '%s' %s\n", program, option, text ? text : "", host_parse_status_text(status));
    }
    return HOST_EXIT_USAGE;
}
