/*
 * table_file.h - a policy table read from a file into memory and opened
 * with the runtime's flock_table_open() (every program that loads a .flkt).
 *
 * Example:
 *   host_table_file_t tf;
 *   char err[512];
 *   if (host_table_load(&tf, "policy.flkt", err, sizeof err) != HOST_EXIT_OK) {
 *       fprintf(stderr, "flock-follower: %s\n", err);
 *       return HOST_EXIT_BAD_INPUT;
 *   }
 *   ... flock_table_lookup(&tf.table, ...) ...
 *   host_table_free(&tf);
 */
#ifndef FLOCK_HOST_TABLE_FILE_H
#define FLOCK_HOST_TABLE_FILE_H

#include <stddef.h>
#include <stdint.h>

#include "flock/table.h"

#ifdef __cplusplus
extern "C" {
#endif

/* The largest table file accepted: the header's sizes are 32-bit. */
#define HOST_TABLE_MAX_BYTES 0xFFFFFFFFull

typedef struct host_table_file {
    uint8_t *bytes;      /* the whole file (malloc); the table points into it */
    size_t size;         /* bytes */
    flock_table_t table; /* opened over bytes */
} host_table_file_t;

/*
 * Reads a whole regular file (at most max_size bytes) into a malloc'd
 * buffer (*bytes, *size; a 0-byte file gives a 1-byte buffer). Returns 0,
 * or -1 with "<path>: <reason>" in err.
 */
int host_read_file(const char *path, size_t max_size, uint8_t **bytes, size_t *size, char *err, size_t err_size);

/*
 * Reads path and opens the table over its bytes. Returns HOST_EXIT_OK, or
 * HOST_EXIT_BAD_INPUT with "<path>: <reason>" in err (cannot read, not a
 * regular file, too large, or flock_table_open()'s error text); *t is then
 * empty (host_table_free() is harmless).
 */
int host_table_load(host_table_file_t *t, const char *path, char *err, size_t err_size);

/* Frees the bytes and empties *t. */
void host_table_free(host_table_file_t *t);

#ifdef __cplusplus
}
#endif

#endif /* FLOCK_HOST_TABLE_FILE_H */
