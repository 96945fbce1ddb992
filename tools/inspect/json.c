/*
 * json.c - streaming JSON writer (see json.h).
 */
#include "json.h"

#include <inttypes.h>
#include <math.h>

void json_init(json_t *j, FILE *out)
{
    int i;
    j->out = out;
    j->depth = 0;
    for (i = 0; i < FLOCK_JSON_MAX_DEPTH; i++) {
        j->count[i] = 0;
    }
}

static void put_string(FILE *out, const char *s)
{
    const unsigned char *p = (const unsigned char *)s;
    fputc('"', out);
    for (; *p != '\0'; p++) {
        switch (*p) {
        case '"': fputs("\\\"", out); break;
        case '\\': fputs("\\\\", out); break;
        case '\n': fputs("\\n", out); break;
        case '\r': fputs("\\r", out); break;
        case '\t': fputs("\\t", out); break;
        default:
            if (*p < 0x20 || *p == 0x7f) {
                fprintf(out, "\\u%04x", (unsigned)*p);
            } else {
                fputc(*p, out);
            }
        }
    }
    fputc('"', out);
}

static void indent(const json_t *j)
{
    int i;
    for (i = 0; i < j->depth; i++) {
        fputs("  ", j->out);
    }
}

/* Separator, newline, indentation and key before a value. */
static void prefix(json_t *j, const char *key)
{
    if (j->depth > 0) {
        if (j->count[j->depth] > 0) {
            fputc(',', j->out);
        }
        fputc('\n', j->out);
        indent(j);
        j->count[j->depth]++;
    }
    if (key != NULL) {
        put_string(j->out, key);
        fputs(": ", j->out);
    }
}

static void open_(json_t *j, const char *key, char c)
{
    prefix(j, key);
    fputc(c, j->out);
    if (j->depth + 1 < FLOCK_JSON_MAX_DEPTH) {
        j->depth++;
        j->count[j->depth] = 0;
    }
}

static void close_(json_t *j, char c)
{
    const int had = j->count[j->depth];
    if (j->depth > 0) {
        j->depth--;
    }
    if (had > 0) {
        fputc('\n', j->out);
        indent(j);
    }
    fputc(c, j->out);
}

void json_object_begin(json_t *j, const char *key) { open_(j, key, '{'); }
void json_object_end(json_t *j) { close_(j, '}'); }
void json_array_begin(json_t *j, const char *key) { open_(j, key, '['); }
void json_array_end(json_t *j) { close_(j, ']'); }

void json_string(json_t *j, const char *key, const char *value)
{
    prefix(j, key);
    put_string(j->out, value);
}

void json_int(json_t *j, const char *key, int64_t value)
{
    prefix(j, key);
    fprintf(j->out, "%" PRId64, value);
}

void json_uint(json_t *j, const char *key, uint64_t value)
{
    prefix(j, key);
    fprintf(j->out, "%" PRIu64, value);
}

void json_number(json_t *j, const char *key, double value)
{
    prefix(j, key);
    if (isfinite(value)) {
        fprintf(j->out, "%.9g", value);
    } else {
        fputs("null", j->out);
    }
}

void json_bool(json_t *j, const char *key, int value)
{
    prefix(j, key);
    fputs(value ? "true" : "false", j->out);
}

void json_null(json_t *j, const char *key)
{
    prefix(j, key);
    fputs("null", j->out);
}

void json_finish(json_t *j)
{
    fputc('\n', j->out);
    fflush(j->out);
}
