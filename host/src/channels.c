/* channels.c - see flock/host/channels.h. */
#include "flock/host/channels.h"

#include <stdio.h>
#include <string.h>

int host_channel(char *buf, size_t size, const char *prefix, int32_t id)
{
    const int n = snprintf(buf, size, "%s%ld", prefix, (long)id);
    if (n < 0 || (size_t)n >= size) {
        if (size > 0) {
            buf[0] = '\0';
        }
        return -1;
    }
    return 0;
}

int host_channel_id(const char *channel, const char *prefix, int32_t *id)
{
    const size_t n = strlen(prefix);
    const char *p;
    int64_t v = 0;
    if (strncmp(channel, prefix, n) != 0) {
        return 0;
    }
    p = channel + n;
    if (*p == '\0' || (p[0] == '0' && p[1] != '\0')) {
        return 0;
    }
    for (; *p != '\0'; p++) {
        if (*p < '0' || *p > '9') {
            return 0;
        }
        v = v * 10 + (*p - '0');
        if (v > 2147483647) {
            return 0;
        }
    }
    *id = (int32_t)v;
    return 1;
}

int host_lcm_url_is_contained(const char *url)
{
    const char *q;
    if (url == NULL) {
        return 0;
    }
    if (strncmp(url, "udpm://", 7) != 0) {
        return 1;
    }
    /* options follow '?', separated by '&' */
    q = strchr(url, '?');
    while (q != NULL) {
        q++;
        if (strncmp(q, "ttl=0", 5) == 0 && (q[5] == '\0' || q[5] == '&')) {
            return 1;
        }
        q = strchr(q, '&');
    }
    return 0;
}
