/* table_file.c - see flock/host/table_file.h. */
#include "flock/host/table_file.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "flock/flock.h"
#include "flock/host/exit.h"

int host_read_file(const char *path, size_t max_size, uint8_t **bytes, size_t *size, char *err, size_t err_size)
{
    struct stat sb;
    FILE *in;
    uint8_t *buf;
    size_t n, got;
    *bytes = NULL;
    *size = 0;
    in = fopen(path, "rb");
    if (in == NULL) {
        snprintf(err, err_size, "%s: cannot read: %s", path, strerror(errno));
        return -1;
    }
    if (fstat(fileno(in), &sb) != 0 || !S_ISREG(sb.st_mode)) {
        snprintf(err, err_size, "%s: not a regular file", path);
        fclose(in);
        return -1;
    }
    if ((unsigned long long)sb.st_size > (unsigned long long)max_size) {
        snprintf(err, err_size, "%s: %lld bytes, more than the %llu accepted", path, (long long)sb.st_size,
                 (unsigned long long)max_size);
        fclose(in);
        return -1;
    }
    n = (size_t)sb.st_size;
    buf = malloc(n > 0 ? n : 1u);
    if (buf == NULL) {
        snprintf(err, err_size, "%s: out of memory reading %zu bytes", path, n);
        fclose(in);
        return -1;
    }
    got = fread(buf, 1, n, in);
    if (got != n || ferror(in)) {
        snprintf(err, err_size, "%s: read error after %zu of %zu bytes", path, got, n);
        fclose(in);
        free(buf);
        return -1;
    }
    fclose(in);
    *bytes = buf;
    *size = n;
    return 0;
}

int host_table_load(host_table_file_t *t, const char *path, char *err, size_t err_size)
{
    int rc;
    memset(t, 0, sizeof *t);
    if (host_read_file(path, (size_t)HOST_TABLE_MAX_BYTES, &t->bytes, &t->size, err, err_size) != 0) {
        return HOST_EXIT_BAD_INPUT;
    }
    rc = flock_table_open(&t->table, t->bytes, t->size);
    if (rc < 0) {
        snprintf(err, err_size, "%s: not a usable policy table: %s", path, flock_strerror(rc));
        host_table_free(t);
        return HOST_EXIT_BAD_INPUT;
    }
    return HOST_EXIT_OK;
}

void host_table_free(host_table_file_t *t)
{
    free(t->bytes);
    memset(t, 0, sizeof *t);
}
