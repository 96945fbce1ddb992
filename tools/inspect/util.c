/*
 * util.c - loading and explaining table files, number parsing, axis naming
 * and slice helpers shared by the flock-inspect subcommands.
 */
#include <errno.h>
#include <float.h>
#include <getopt.h>
#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "flock/crc32.h"
#include "flock/host/parse.h"
#include "flock/host/table_file.h"
#include "flock/table_format.h"
#include "inspect.h"

/* Where diagnostics go: NULL means stderr (the fuzz target silences them). */
static FILE *diagnostics = NULL;

void inspect_set_diagnostics(FILE *out)
{
    diagnostics = out;
}

void inspect_error(const char *subcommand, const char *fmt, ...)
{
    FILE *out = diagnostics != NULL ? diagnostics : stderr;
    va_list ap;
    fprintf(out, "%s: ", FLOCK_INSPECT_NAME);
    if (subcommand != NULL) {
        fprintf(out, "%s: ", subcommand);
    }
    va_start(ap, fmt);
    vfprintf(out, fmt, ap);
    va_end(ap);
    fputc('\n', out);
}

static uint32_t get_u32(const uint8_t *p)
{
    return (uint32_t)p[0] | ((uint32_t)p[1] << 8) | ((uint32_t)p[2] << 16) | ((uint32_t)p[3] << 24);
}

void inspect_explain(int status, const uint8_t *bytes, size_t size, char *msg, size_t msg_size)
{
    static const uint8_t hdf5_sig[8] = {0x89, 'H', 'D', 'F', '\r', '\n', 0x1a, '\n'};
    static const uint8_t magic[FLOCK_TBL_MAGIC_BYTES] = {
        FLOCK_TBL_MAGIC_0, FLOCK_TBL_MAGIC_1, FLOCK_TBL_MAGIC_2, FLOCK_TBL_MAGIC_3,
        FLOCK_TBL_MAGIC_4, FLOCK_TBL_MAGIC_5, FLOCK_TBL_MAGIC_6, FLOCK_TBL_MAGIC_7};
    int has_magic = size >= FLOCK_TBL_MAGIC_BYTES && memcmp(bytes, magic, FLOCK_TBL_MAGIC_BYTES) == 0;

    if (size == 0) {
        snprintf(msg, msg_size, "empty file (0 bytes), not a flock policy table");
        return;
    }
    if (!has_magic) {
        if (size >= 8 && memcmp(bytes, hdf5_sig, 8) == 0) {
            snprintf(msg, msg_size,
                     "not a flock policy table: this is an HDF5 file (a policy.h5? pack it with "
                     "'flockgen pack', or pass it to 'verify TABLE --against')");
        } else if (size < FLOCK_TBL_MAGIC_BYTES && memcmp(bytes, magic, size) == 0) {
            snprintf(msg, msg_size, "truncated: only %zu bytes, shorter than the table's magic number", size);
        } else {
            snprintf(msg, msg_size, "not a flock policy table (bad magic number)");
        }
        return;
    }
    switch (status) {
    case FLOCK_ETRUNC:
        if (size < FLOCK_TBL_HEADER_BYTES) {
            snprintf(msg, msg_size, "truncated: %zu bytes, shorter than the %u-byte table header", size,
                     FLOCK_TBL_HEADER_BYTES);
        } else {
            snprintf(msg, msg_size, "truncated: the header says the table has %lu bytes, the file has %zu",
                     (unsigned long)get_u32(bytes + FLOCK_TBL_OFF_FILE_BYTES), size);
        }
        return;
    case FLOCK_EVERSION:
        snprintf(msg, msg_size, "table format version %lu is not supported (this flock-inspect reads version %u)",
                 size >= 12 ? (unsigned long)get_u32(bytes + FLOCK_TBL_OFF_FORMAT_VERSION) : 0ul,
                 FLOCK_TBL_FORMAT_VERSION);
        return;
    case FLOCK_ECRC: {
        uint32_t n = size >= FLOCK_TBL_HEADER_BYTES ? get_u32(bytes + FLOCK_TBL_OFF_FILE_BYTES) : 0u;
        uint32_t crc = 0;
        if (n >= FLOCK_TBL_HEADER_BYTES + FLOCK_TBL_CRC_BYTES && n <= size) {
            flock_crc32(&crc, bytes, n - FLOCK_TBL_CRC_BYTES);
            snprintf(msg, msg_size,
                     "corrupt: checksum mismatch (stored CRC-32 0x%08lx, computed 0x%08lx over bytes 0..%lu)",
                     (unsigned long)get_u32(bytes + n - FLOCK_TBL_CRC_BYTES), (unsigned long)crc,
                     (unsigned long)(n - FLOCK_TBL_CRC_BYTES - 1u));
        } else {
            snprintf(msg, msg_size, "corrupt: checksum mismatch");
        }
        return;
    }
    case FLOCK_EHEADER:
    case FLOCK_EGRID:
    case FLOCK_EPARAM:
    case FLOCK_EOFFSET:
    case FLOCK_EPAYLOAD:
        snprintf(msg, msg_size, "corrupt table (checksum ok, but %s)", flock_strerror(status));
        return;
    default:
        snprintf(msg, msg_size, "cannot open table: %s", flock_strerror(status));
        return;
    }
}

int inspect_load_memory(inspect_file_t *f, const char *name, const uint8_t *bytes, size_t size)
{
    char msg[256];
    int st;
    memset(f, 0, sizeof *f);
    f->path = name;
    f->size = size;
    if (size == 0) {
        inspect_explain(FLOCK_ETRUNC, bytes, size, msg, sizeof msg);
        inspect_error(NULL, "%s: %s", name, msg);
        return HOST_EXIT_BAD_INPUT;
    }
    st = flock_table_open(&f->table, bytes, size);
    if (st != FLOCK_OK) {
        inspect_explain(st, bytes, size, msg, sizeof msg);
        inspect_error(NULL, "%s: %s", name, msg);
        return HOST_EXIT_BAD_INPUT;
    }
    return HOST_EXIT_OK;
}

int inspect_load(inspect_file_t *f, const char *path)
{
    uint8_t *buf = NULL;
    size_t size = 0;
    char err[4200];
    int rc;

    memset(f, 0, sizeof *f);
    if (host_read_file(path, (size_t)HOST_TABLE_MAX_BYTES, &buf, &size, err, sizeof err) != 0) {
        inspect_error(NULL, "%s", err);
        return HOST_EXIT_BAD_INPUT;
    }
    rc = inspect_load_memory(f, path, buf, size);
    if (rc != HOST_EXIT_OK) {
        free(buf);
        memset(f, 0, sizeof *f);
        return rc;
    }
    f->bytes = buf;
    return HOST_EXIT_OK;
}

void inspect_unload(inspect_file_t *f)
{
    free(f->bytes);
    memset(f, 0, sizeof *f);
}

void inspect_remove_partial(const char *path)
{
    struct stat sb;
    if (lstat(path, &sb) == 0 && S_ISREG(sb.st_mode)) {
        remove(path);
    }
}

int inspect_parse_double(const char *text, double *value)
{
    return host_parse_double(text, -DBL_MAX, DBL_MAX, value) == HOST_PARSE_OK ? 0 : -1;
}

int inspect_parse_uint(const char *text, unsigned long lo, unsigned long hi, unsigned long *value)
{
    char *end;
    unsigned long v;
    if (text == NULL || *text < '0' || *text > '9') {
        return -1;
    }
    errno = 0;
    v = strtoul(text, &end, 10);
    if (*end != '\0' || errno == ERANGE || v < lo || v > hi) {
        return -1;
    }
    *value = v;
    return 0;
}

int inspect_parse_list(const char *text, double *values, int n)
{
    char buf[512];
    char *p, *comma;
    int i;
    if (text == NULL || strlen(text) >= sizeof buf) {
        return -1;
    }
    memcpy(buf, text, strlen(text) + 1);
    p = buf;
    for (i = 0; i < n; i++) {
        comma = strchr(p, ',');
        if ((comma == NULL) != (i == n - 1)) {
            return -1;
        }
        if (comma != NULL) {
            *comma = '\0';
        }
        if (inspect_parse_double(p, &values[i]) != 0) {
            return -1;
        }
        p = comma != NULL ? comma + 1 : p;
    }
    return 0;
}

static const char *const axis_names[FLOCK_DIMS] = {"z1", "z2", "z3", "z4", "z5", "z6"};
static const char *const axis_meanings[FLOCK_DIMS] = {
    "ahead of the leader", "left of the leader", "heading difference psi_f - psi_l",
    "follower roll",       "leader roll",        "leader roll command"};

const char *inspect_axis_name(int axis) { return axis >= 0 && axis < FLOCK_DIMS ? axis_names[axis] : "?"; }
const char *inspect_axis_meaning(int axis) { return axis >= 0 && axis < FLOCK_DIMS ? axis_meanings[axis] : "?"; }
int inspect_axis_is_angle(int axis) { return axis >= FLOCK_Z3; }
const char *inspect_axis_unit(int axis) { return inspect_axis_is_angle(axis) ? "deg" : "m"; }

double inspect_axis_to_human(int axis, double si)
{
    double h = inspect_axis_is_angle(axis) ? si * HOST_RAD_TO_DEG : si;
    /* Grid values are float: -30 deg is -30.0000008 after conversion. Show 1e-4 resolution. */
    if (fabs(h) < 1e12) {
        h = floor(h * 1e4 + 0.5) / 1e4;
    }
    return h == 0.0 ? 0.0 : h;
}

const char *inspect_action_str(int action)
{
    return action < 0 ? "-1" : action > 0 ? "+1" : "0";
}

double inspect_axis_from_human(int axis, double human)
{
    return inspect_axis_is_angle(axis) ? human * HOST_DEG_TO_RAD : human;
}

int inspect_slot_text(const flock_cost_params_t *cost, char *buf, size_t size)
{
    const double deg = HOST_RAD_TO_DEG;
    const double b = (double)cost->slot_bearing_rad * deg, w = (double)cost->slot_width_rad * deg;
    char bs[32], ws[32], lo[32], hi[32], a[32], bb[32];
    if (!flock_cost_has_slot(cost)) {
        snprintf(buf, size, cost->slot_width_rad > 0.0f ? "the whole annulus (width 360 deg)" : "none");
        return 0;
    }
    inspect_format_value(bs, sizeof bs, b);
    inspect_format_value(ws, sizeof ws, w);
    inspect_format_value(lo, sizeof lo, b - 0.5 * w);
    inspect_format_value(hi, sizeof hi, b + 0.5 * w);
    inspect_format_value(a, sizeof a, (double)cost->a_m);
    inspect_format_value(bb, sizeof bb, (double)cost->b_m);
    snprintf(buf, size, "bearing %s deg (+ is the leader's left), width %s deg: %s .. %s deg, radii %s .. %s m", bs,
             ws, lo, hi, a, bb);
    return 1;
}

void inspect_format_value(char *buf, size_t size, double human)
{
    double r = floor(human * 1000.0 + 0.5) / 1000.0; /* table values are float: show 3 decimals at most */
    if (r == 0.0) {
        r = 0.0; /* no "-0" */
    }
    snprintf(buf, size, "%.3f", r);
    /* trim trailing zeros and a trailing point */
    {
        size_t n = strlen(buf);
        if (strchr(buf, '.') != NULL) {
            while (n > 0 && buf[n - 1] == '0') {
                buf[--n] = '\0';
            }
            if (n > 0 && buf[n - 1] == '.') {
                buf[--n] = '\0';
            }
        }
    }
}

double inspect_axis_value(const flock_grid_t *grid, int axis, uint32_t i)
{
    const flock_axis_t *a = &grid->axis[axis];
    return (double)a->first + (double)i * (double)a->step;
}

int inspect_slice_select(const flock_grid_t *grid, const double z_si[FLOCK_DIMS], uint32_t idx[FLOCK_DIMS],
                       uint32_t *slice, uint32_t *clamped_mask)
{
    float z[FLOCK_DIMS];
    uint32_t mask = 0;
    int i, st;
    for (i = 0; i < FLOCK_DIMS; i++) {
        z[i] = (float)z_si[i];
    }
    z[FLOCK_Z1] = grid->axis[FLOCK_Z1].first;
    z[FLOCK_Z2] = grid->axis[FLOCK_Z2].first;
    st = flock_quantize(grid, z, idx, &mask);
    if (st < 0) {
        return st;
    }
    *slice = idx[2] + grid->axis[2].count * (idx[3] + grid->axis[3].count * (idx[4] + grid->axis[4].count * idx[5]));
    *clamped_mask = mask;
    return st;
}

void inspect_slice_indices(const flock_grid_t *grid, uint32_t s, uint32_t idx[FLOCK_DIMS])
{
    int i;
    idx[0] = 0;
    idx[1] = 0;
    for (i = 2; i < FLOCK_DIMS; i++) {
        idx[i] = s % grid->axis[i].count;
        s /= grid->axis[i].count;
    }
}

int inspect_action_command(const flock_grid_t *grid, uint32_t i4, int a, double *cmd_rad)
{
    long j = (long)i4 + a;
    if (j < 0 || j >= (long)grid->axis[FLOCK_Z4].count) {
        return -1;
    }
    *cmd_rad = inspect_axis_value(grid, FLOCK_Z4, (uint32_t)j);
    return 0;
}

int inspect_slice_decode(const flock_table_t *t, uint32_t s, int8_t *out)
{
    return flock_table_block_decode(t, s, out);
}

int inspect_bad_option(const char *subcommand, int c, char **argv)
{
    const char *opt = optind > 0 ? argv[optind - 1] : "?";
    if (c == ':') {
        inspect_error(subcommand, "option '%s' needs a value (see 'flock-inspect %s --help')", opt,
                            subcommand);
    } else {
        inspect_error(subcommand, "unknown option '%s' (see 'flock-inspect %s --help')", opt, subcommand);
    }
    return HOST_EXIT_USAGE;
}

void flock_codec_describe(const flock_table_t *t, char *buf, size_t size)
{
    if (t->codec == FLOCK_TBL_CODEC_EDGE) {
        snprintf(buf, size, "codec %lu (edge model + range coder), at most %lu decisions per lookup",
                 (unsigned long)t->codec, (unsigned long)t->codec_words.edge.decision_budget);
    } else {
        snprintf(buf, size, "codec %lu (row runs), checkpoint every %lu rows", (unsigned long)t->codec,
                 (unsigned long)t->codec_words.rowrun.checkpoint_rows);
    }
}
