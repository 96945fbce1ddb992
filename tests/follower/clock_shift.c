/*
 * clock_shift.c - an LD_PRELOAD shim for follower.clock_step: shifts what
 * clock_gettime(CLOCK_REALTIME) returns, as a companion computer's clock that is stepped
 * (GPS time arriving) or slews, while CLOCK_MONOTONIC and every other process keep the true
 * time. FLOCK_CLOCK_SHIFT="T:OFFSET[~RATE],..." (seconds since the process first read a
 * clock, increasing T): from T on the offset is OFFSET plus RATE s per s since T.
 * Example: "3:30,6:0,15:0~1" steps the clock 30 s ahead at 3 s, back at 6 s, and from 15 s
 * makes it run 1 s per s fast.
 */
#define _GNU_SOURCE
#include <dlfcn.h>
#include <stdlib.h>
#include <time.h>

#define MAX_SEGMENTS 16

typedef int (*clock_gettime_fn)(clockid_t, struct timespec *);

static clock_gettime_fn g_real;
static struct timespec g_t0;
static int g_ready;
static int g_n;
static double g_at[MAX_SEGMENTS], g_offset[MAX_SEGMENTS], g_rate[MAX_SEGMENTS];

static void parse(const char *s)
{
    char *end;
    while (s != NULL && *s != '\0' && g_n < MAX_SEGMENTS) {
        g_at[g_n] = strtod(s, &end);
        if (*end != ':') return;
        g_offset[g_n] = strtod(end + 1, &end);
        g_rate[g_n] = *end == '~' ? strtod(end + 1, &end) : 0.0;
        g_n++;
        s = *end == ',' ? end + 1 : NULL;
    }
}

static double offset_at(double t)
{
    int i;
    for (i = g_n - 1; i >= 0; i--) {
        if (t >= g_at[i]) return g_offset[i] + g_rate[i] * (t - g_at[i]);
    }
    return 0.0;
}

int clock_gettime(clockid_t id, struct timespec *ts)
{
    struct timespec m;
    double t, off;
    long long ns;
    int rc;
    if (g_real == NULL) g_real = (clock_gettime_fn)dlsym(RTLD_NEXT, "clock_gettime");
    if (!g_ready) {
        g_real(CLOCK_MONOTONIC, &g_t0);
        parse(getenv("FLOCK_CLOCK_SHIFT"));
        g_ready = 1;
    }
    rc = g_real(id, ts);
    if (rc != 0 || id != CLOCK_REALTIME) return rc;
    g_real(CLOCK_MONOTONIC, &m);
    t = (double)(m.tv_sec - g_t0.tv_sec) + (double)(m.tv_nsec - g_t0.tv_nsec) * 1e-9;
    off = offset_at(t);
    ns = (long long)ts->tv_nsec + (long long)(off * 1e9);
    ts->tv_sec += (time_t)(ns / 1000000000LL);
    ns %= 1000000000LL;
    if (ns < 0) {
        ns += 1000000000LL;
        ts->tv_sec -= 1;
    }
    ts->tv_nsec = (long)ns;
    return 0;
}
