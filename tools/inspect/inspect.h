/*
 * inspect.h - internals shared by the flock-inspect subcommands.
 *
 * flock-inspect reads a policy table file into memory, opens it with the
 * runtime (flock_table_open(), which validates everything), and then only
 * uses the runtime's public API (table.h, model.h) to look into it. Raw
 * header bytes are read (with the constants of flock/table_format.h) only to
 * explain why a file failed to open.
 *
 * Exit codes of every subcommand (HOST_EXIT_*, flock/host/exit.h):
 *   0  ok
 *   1  a check failed (verify) or differences were found (diff)
 *   2  usage error (bad option or value)
 *   3  an input file is unreadable, not a table, truncated or corrupt
 *   4  an output file cannot be written
 */
#ifndef FLOCK_INSPECT_H
#define FLOCK_INSPECT_H

#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#include "flock/flock.h"
#include "flock/host/angle.h"
#include "flock/model.h"
#include "flock/table.h"

#include "flock/host/exit.h"

#define FLOCK_INSPECT_NAME "flock-inspect"

/* A table file read into memory and opened. */
typedef struct inspect_file {
    const char *path;
    uint8_t *bytes;     /* whole file, owned (malloc) */
    size_t size;        /* file size, bytes */
    flock_table_t table;
} inspect_file_t;

/*
 * Reads path into memory and opens it as a table. On failure prints a clear
 * message naming the file and what is wrong to stderr and returns
 * HOST_EXIT_BAD_INPUT (nothing to free then); on success returns HOST_EXIT_OK.
 */
int inspect_load(inspect_file_t *f, const char *path);
/* Same, from bytes the caller owns (not freed by inspect_unload()). */
int inspect_load_memory(inspect_file_t *f, const char *name, const uint8_t *bytes, size_t size);
void inspect_unload(inspect_file_t *f);

/*
 * Explains why bytes[0, size) did not open as a table (status from
 * flock_table_open()) in one line written to msg.
 */
void inspect_explain(int status, const uint8_t *bytes, size_t size, char *msg, size_t msg_size);

/* Sends diagnostics to out instead of stderr (NULL: back to stderr). */
void inspect_set_diagnostics(FILE *out);

/* Prints "flock-inspect: <subcommand>: <message>\n" to stderr. */
void inspect_error(const char *subcommand, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;

/*
 * Reports a getopt_long() failure (c is '?' or ':', optind as left by it)
 * and returns HOST_EXIT_USAGE.
 */
int inspect_bad_option(const char *subcommand, int c, char **argv);

/* Removes a partly written output file, but only a regular file (never /dev/null). */
void inspect_remove_partial(const char *path);

/* Parses a finite decimal number (whole string). Returns 0 or -1. */
int inspect_parse_double(const char *text, double *value);
/* Parses an unsigned integer in [lo, hi] (whole string). Returns 0 or -1. */
int inspect_parse_uint(const char *text, unsigned long lo, unsigned long hi, unsigned long *value);
/* Parses n comma-separated finite numbers. Returns 0 or -1. */
int inspect_parse_list(const char *text, double *values, int n);

/* Axis naming and units: axes 0, 1 are metres, 2..5 angles shown in degrees. */
const char *inspect_axis_name(int axis);        /* "z1" .. "z6" */
const char *inspect_axis_meaning(int axis);     /* "ahead of the leader", ... */
const char *inspect_axis_unit(int axis);        /* "m" or "deg" */
int inspect_axis_is_angle(int axis);
/* "-1", "0" or "+1". */
const char *inspect_action_str(int action);
/*
 * SI value to human units (m stay m, rad become deg; rounded to 1e-4, since
 * grid values are float) and back.
 */
double inspect_axis_to_human(int axis, double si);
double inspect_axis_from_human(int axis, double human);
/* Formats a human value compactly ("-300", "15", "2.5"). */
void inspect_format_value(char *buf, size_t size, double human);

/*
 * The slot of a cost (docs/model.md, "The cost") for people, in degrees:
 * "bearing 90 deg (+ is the leader's left), width 60 deg: 60 .. 120 deg,
 * radii 40 .. 65 m"; "none" without a slot, "the whole annulus (width 360 deg)"
 * for width 2 pi. Returns 1 if the cost has a slot (flock_cost_has_slot()).
 */
int inspect_slot_text(const flock_cost_params_t *cost, char *buf, size_t size);

/* Value of grid index i on axis (first + i * step), SI. */
double inspect_axis_value(const flock_grid_t *grid, int axis, uint32_t i);

/*
 * Quantizes the slice selector (z3..z6 in SI; z1 = z2 = 0) to the slice
 * number (i3 + n3 * (i4 + n4 * (i5 + n5 * i6))) and idx[2..5]. Returns the
 * flock_quantize() status (>= 0 ok, FLOCK_CLAMPED when a value was outside).
 */
int inspect_slice_select(const flock_grid_t *grid, const double z_si[FLOCK_DIMS], uint32_t idx[FLOCK_DIMS],
                       uint32_t *slice, uint32_t *clamped_mask);
/* idx[2..5] of slice number s. */
void inspect_slice_indices(const flock_grid_t *grid, uint32_t s, uint32_t idx[FLOCK_DIMS]);

/*
 * Roll command (rad) that action a gives at follower roll index i4: the
 * value of command-axis index i4 + a. Returns 0, or -1 when i4 + a is off
 * the axis.
 */
int inspect_action_command(const flock_grid_t *grid, uint32_t i4, int a, double *cmd_rad);

/*
 * Decodes slice s into out[n1 * n2] (index i1 + n1 * i2). Returns FLOCK_OK
 * or the runtime's error.
 */
int inspect_slice_decode(const flock_table_t *t, uint32_t s, int8_t *out);

/* The table's codec in words, e.g. "codec 2 (edge model + range coder), at most 128 decisions per lookup". */
void flock_codec_describe(const flock_table_t *t, char *buf, size_t size);

/* Subcommands: argv[0] is the subcommand name. Return an exit code. */
int cmd_info(int argc, char **argv);
int cmd_verify(int argc, char **argv);
int cmd_query(int argc, char **argv);
int cmd_slice(int argc, char **argv);
int cmd_stats(int argc, char **argv);
int cmd_diff(int argc, char **argv);
int cmd_export(int argc, char **argv);


#endif /* FLOCK_INSPECT_H */
