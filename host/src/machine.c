/* machine.c - the processor's model name and flags from /proc/cpuinfo (flock/host/machine.h). */
#include "flock/host/machine.h"

#include <stdio.h>
#include <string.h>

/* The value of the first "KEY<blanks>: value" line of /proc/cpuinfo in out[n], without its
 * newline; 0 when found, -1 otherwise (out untouched). */
static int cpuinfo_value(const char *key, char *out, size_t n)
{
    char line[4096];
    const size_t k = strlen(key);
    int found = -1;
    FILE *fp = fopen("/proc/cpuinfo", "r");
    if (fp == NULL) return -1;
    while (found != 0 && fgets(line, sizeof line, fp) != NULL) {
        const char *colon = strchr(line, ':');
        if (strncmp(line, key, k) != 0 || colon == NULL || strspn(line + k, " \t") != (size_t)(colon - line) - k)
            continue;
        colon += colon[1] == ' ' ? 2 : 1;
        snprintf(out, n, "%s", colon);
        out[strcspn(out, "\n")] = '\0';
        found = 0;
    }
    fclose(fp);
    return found;
}

void host_cpu_model(char *out, size_t n)
{
    if (n == 0) return;
    if (cpuinfo_value("model name", out, n) != 0 || out[0] == '\0') snprintf(out, n, "unknown CPU");
}

int host_cpu_has_flag(const char *flag)
{
    char flags[4096];
    const size_t k = strlen(flag);
    const char *p;
    if (k == 0 || cpuinfo_value("flags", flags, sizeof flags) != 0) return 0;
    for (p = flags; (p = strstr(p, flag)) != NULL; p += k)
        if ((p == flags || p[-1] == ' ') && (p[k] == ' ' || p[k] == '\0')) return 1;
    return 0;
}
