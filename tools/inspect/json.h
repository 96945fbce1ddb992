/*
 * json.h - a small streaming JSON writer for flock-inspect's --json output.
 *
 * Keys are given with each value inside objects and are NULL inside arrays.
 * Commas and indentation are handled by the writer. Non-finite numbers are
 * written as null (JSON has no NaN).
 *
 * Example:
 *   flock_json_t j;
 *   flock_json_init(&j, stdout);
 *   flock_json_object_begin(&j, NULL);
 *   flock_json_uint(&j, "entries", 42);
 *   flock_json_object_end(&j);
 *   flock_json_finish(&j);
 */
#ifndef FLOCK_INSPECT_JSON_H
#define FLOCK_INSPECT_JSON_H

#include <stdint.h>
#include <stdio.h>

#define FLOCK_JSON_MAX_DEPTH 32

typedef struct flock_json {
    FILE *out;
    int depth;
    int count[FLOCK_JSON_MAX_DEPTH]; /* values written so far at each depth */
} flock_json_t;

void flock_json_init(flock_json_t *j, FILE *out);
void flock_json_object_begin(flock_json_t *j, const char *key);
void flock_json_object_end(flock_json_t *j);
void flock_json_array_begin(flock_json_t *j, const char *key);
void flock_json_array_end(flock_json_t *j);
void flock_json_string(flock_json_t *j, const char *key, const char *value);
void flock_json_int(flock_json_t *j, const char *key, int64_t value);
void flock_json_uint(flock_json_t *j, const char *key, uint64_t value);
/* Number with up to 9 significant digits (exact for float inputs). */
void flock_json_number(flock_json_t *j, const char *key, double value);
void flock_json_bool(flock_json_t *j, const char *key, int value);
void flock_json_null(flock_json_t *j, const char *key);
/* Ends the document with a newline. */
void flock_json_finish(flock_json_t *j);

#endif /* FLOCK_INSPECT_JSON_H */
