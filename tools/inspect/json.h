/*
 * json.h - a small streaming JSON writer for flock-inspect's --json output.
 *
 * Keys are given with each value inside objects and are NULL inside arrays.
 * Commas and indentation are handled by the writer. Non-finite numbers are
 * written as null (JSON has no NaN).
 *
 * Example:
 *   json_t j;
 *   json_init(&j, stdout);
 *   json_object_begin(&j, NULL);
 *   json_uint(&j, "entries", 42);
 *   json_object_end(&j);
 *   json_finish(&j);
 */
#ifndef FLOCK_INSPECT_JSON_H
#define FLOCK_INSPECT_JSON_H

#include <stdint.h>
#include <stdio.h>

#define FLOCK_JSON_MAX_DEPTH 32

typedef struct json {
    FILE *out;
    int depth;
    int count[FLOCK_JSON_MAX_DEPTH]; /* values written so far at each depth */
} json_t;

void json_init(json_t *j, FILE *out);
void json_object_begin(json_t *j, const char *key);
void json_object_end(json_t *j);
void json_array_begin(json_t *j, const char *key);
void json_array_end(json_t *j);
void json_string(json_t *j, const char *key, const char *value);
void json_int(json_t *j, const char *key, int64_t value);
void json_uint(json_t *j, const char *key, uint64_t value);
/* Number with up to 9 significant digits (exact for float inputs). */
void json_number(json_t *j, const char *key, double value);
void json_bool(json_t *j, const char *key, int value);
void json_null(json_t *j, const char *key);
/* Ends the document with a newline. */
void json_finish(json_t *j);

#endif /* FLOCK_INSPECT_JSON_H */
