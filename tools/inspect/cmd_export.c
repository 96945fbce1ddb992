/*
 * cmd_export.c - `flock-inspect export FILE`: one slice or the whole table
 * as CSV or HDF5.
 */
#include <errno.h>
#include <getopt.h>
#include <stdlib.h>
#include <string.h>

#include "flock/atomic_file.h"
#include "inspect.h"
#include "hdf5_export.h"

static void usage(FILE *out)
{
    fputs("usage: flock-inspect export [--format csv|hdf5] -o OUT [--z3 DEG] [--z4 DEG] [--z5 DEG]\n"
          "                            [--z6 DEG] FILE\n"
          "\n"
          "Writes the table's actions. With any of --z3..--z6, only the (z1, z2) slice at\n"
          "the grid values nearest to them (the others default to 0); otherwise the whole\n"
          "table.\n"
          "\n"
          "CSV: a header line, then one line per state:\n"
          "  flat,z1_m,z2_m,z3_deg,z4_deg,z5_deg,z6_deg,action,roll_cmd_deg\n"
          "in flat-index order (z1 fastest). action is the table's offset -1/0/+1 on the\n"
          "command axis from z4; roll_cmd_deg the command it gives. The paper grid has\n"
          "120.5 million states: about 4.5 GB of CSV.\n"
          "HDF5, whole table: the policy.h5 layout (root attributes format =\n"
          "\"flock-table-export\", format_version = 1; /grid, /params; /F0 int8\n"
          "[n6, n5, n4, n3, n2, n1]), so 'verify --against' and h5py read it like a policy.\n"
          "HDF5, slice: /slice int8 [n2, n1], /roll_cmd_rad float32 [n2, n1], /z1_m, /z2_m,\n"
          "root attributes format = \"flock-slice-export\", slice, z3_rad .. z6_rad.\n"
          "\n"
          "  -o, --output F   output file ('-' for standard output, CSV only)\n"
          "  --format FMT     csv or hdf5 (default: hdf5 if F ends in .h5 or .hdf5, else csv)\n"
          "  --z3 .. --z6 DEG select one slice (degrees)\n"
          "  -h, --help       show this help\n"
          "\n"
          "Exit status: 0 ok, 2 usage error, 3 unreadable or corrupt file, or the output\n"
          "cannot be written.\n",
          out);
}

static int ends_with(const char *s, const char *suffix)
{
    size_t n = strlen(s), m = strlen(suffix);
    return n >= m && strcmp(s + n - m, suffix) == 0;
}

/* Writes CSV lines for slices [s0, s1). Returns 0 or -1 (write error). */
static int write_csv(FILE *out, const flock_table_t *t, uint32_t s0, uint32_t s1, int8_t *buf)
{
    const uint32_t n1 = t->grid.axis[0].count, n2 = t->grid.axis[1].count;
    uint32_t s, i1, i2, idx[FLOCK_DIMS];
    if (fputs("flat,z1_m,z2_m,z3_deg,z4_deg,z5_deg,z6_deg,action,roll_cmd_deg\n", out) < 0) {
        return -1;
    }
    for (s = s0; s < s1; s++) {
        double zd[4];
        int i;
        if (inspect_slice_decode(t, s, buf) != FLOCK_OK) {
            return -2;
        }
        inspect_slice_indices(&t->grid, s, idx);
        for (i = 0; i < 4; i++) {
            zd[i] = inspect_axis_to_human(i + 2, inspect_axis_value(&t->grid, i + 2, idx[i + 2]));
        }
        for (i2 = 0; i2 < n2; i2++) {
            const double z2 = inspect_axis_value(&t->grid, 1, i2);
            for (i1 = 0; i1 < n1; i1++) {
                const int a = buf[i1 + n1 * i2];
                double cmd = 0.0;
                inspect_action_command(&t->grid, idx[3], a, &cmd);
                if (fprintf(out, "%lu,%.7g,%.7g,%.6g,%.6g,%.6g,%.6g,%d,%.6g\n",
                            (unsigned long)(s * t->slice_states + i1 + n1 * i2), inspect_axis_value(&t->grid, 0, i1),
                            z2, zd[0], zd[1], zd[2], zd[3], a, inspect_axis_to_human(FLOCK_Z4, cmd)) < 0) {
                    return -1;
                }
            }
        }
    }
    return 0;
}

/* What to export and where. */
typedef struct export_args {
    double zh[FLOCK_DIMS]; /* --z3..--z6 in degrees (z1, z2 unused) */
    int have_slice;
    int hdf5;
    const char *out_path;
    const char *file;
} export_args_t;

/* Parses the options. Returns -1 to go on, or the exit code. */
static int parse_args(int argc, char **argv, export_args_t *a)
{
    static const struct option opts[] = {
        {"z3", required_argument, NULL, '3'},     {"z4", required_argument, NULL, '4'},
        {"z5", required_argument, NULL, '5'},     {"z6", required_argument, NULL, '6'},
        {"output", required_argument, NULL, 'o'}, {"format", required_argument, NULL, 'f'},
        {"help", no_argument, NULL, 'h'},         {NULL, 0, NULL, 0}};
    const char *format = NULL;
    int c;
    memset(a, 0, sizeof *a);
    optind = 0;
    opterr = 0;
    while ((c = getopt_long(argc, argv, ":ho:", opts, NULL)) != -1) {
        switch (c) {
        case '3': case '4': case '5': case '6':
            if (inspect_parse_double(optarg, &a->zh[c - '1']) != 0) {
                inspect_error("export", "--z%c needs a number of degrees, not '%s'", c, optarg);
                return HOST_EXIT_USAGE;
            }
            a->have_slice = 1;
            break;
        case 'o': a->out_path = optarg; break;
        case 'f': format = optarg; break;
        case 'h': usage(stdout); return HOST_EXIT_OK;
        default: return inspect_bad_option("export", c, argv);
        }
    }
    if (argc - optind != 1) {
        inspect_error("export", "expected one FILE (see 'flock-inspect export --help')");
        return HOST_EXIT_USAGE;
    }
    a->file = argv[optind];
    if (a->out_path == NULL) {
        inspect_error("export", "say where the export goes: -o OUT ('-' for standard output)");
        return HOST_EXIT_USAGE;
    }
    if (format == NULL) {
        a->hdf5 = ends_with(a->out_path, ".h5") || ends_with(a->out_path, ".hdf5");
    } else if (strcmp(format, "csv") == 0) {
        a->hdf5 = 0;
    } else if (strcmp(format, "hdf5") == 0 || strcmp(format, "h5") == 0) {
        a->hdf5 = 1;
    } else {
        inspect_error("export", "--format is csv or hdf5, not '%s'", format);
        return HOST_EXIT_USAGE;
    }
    if (a->hdf5 && strcmp(a->out_path, "-") == 0) {
        inspect_error("export", "HDF5 cannot go to standard output; give a file name");
        return HOST_EXIT_USAGE;
    }
    return -1;
}

/* The slice nearest to --z3..--z6. Returns -1 to go on, or the exit code. */
static int select_slice(const flock_table_t *t, const export_args_t *a, uint32_t *slice)
{
    double zsi[FLOCK_DIMS];
    uint32_t idx[FLOCK_DIMS], mask = 0;
    int i;
    for (i = 0; i < FLOCK_DIMS; i++) {
        zsi[i] = inspect_axis_from_human(i, a->zh[i]);
    }
    if (inspect_slice_select(&t->grid, zsi, idx, slice, &mask) < 0) {
        inspect_error("export", "slice values out of range");
        return HOST_EXIT_USAGE;
    }
    if (mask != 0) {
        inspect_error("export", "note: some of z3..z6 lie outside the grid; the nearest edge values are used");
    }
    return -1;
}

static int export_hdf5(const flock_table_t *t, const export_args_t *a, uint32_t slice, const char *source,
                       int8_t *buf)
{
    char err[FLOCK_ATOMIC_PATH_BYTES + 512];
    int st;
    if (a->have_slice) {
        st = inspect_slice_decode(t, slice, buf) != FLOCK_OK
                 ? (snprintf(err, sizeof err, "cannot decode slice %lu", (unsigned long)slice), -1)
                 : inspect_export_slice_h5(t, slice, buf, a->out_path, source, err, sizeof err);
    } else {
        st = inspect_export_table_h5(t, a->out_path, source, err, sizeof err);
    }
    if (st != 0) {
        inspect_error("export", "%s", err);
        return HOST_EXIT_IO;
    }
    return HOST_EXIT_OK;
}

static int export_csv(const flock_table_t *t, const export_args_t *a, uint32_t slice, int8_t *buf)
{
    const int to_stdout = strcmp(a->out_path, "-") == 0;
    FILE *out = to_stdout ? stdout : fopen(a->out_path, "w");
    int st;
    if (out == NULL) {
        inspect_error("export", "cannot create %s: %s", a->out_path, strerror(errno));
        return HOST_EXIT_IO;
    }
    st = write_csv(out, t, a->have_slice ? slice : 0u, a->have_slice ? slice + 1u : t->slice_count, buf);
    if (fflush(out) != 0 || ferror(out)) {
        st = -1;
    }
    if (!to_stdout && fclose(out) != 0) {
        st = -1;
    }
    if (st != 0) {
        inspect_error("export", "cannot write %s%s", to_stdout ? "standard output" : a->out_path,
                            st == -2 ? " (a slice did not decode)" : " (disk full?)");
        if (!to_stdout) {
            inspect_remove_partial(a->out_path);
        }
        return HOST_EXIT_IO;
    }
    return HOST_EXIT_OK;
}

int cmd_export(int argc, char **argv)
{
    export_args_t a;
    inspect_file_t f;
    uint32_t slice = 0;
    char source[512];
    int8_t *buf;
    int rc;

    rc = parse_args(argc, argv, &a);
    if (rc >= 0) {
        return rc;
    }
    rc = inspect_load(&f, a.file);
    if (rc != HOST_EXIT_OK) {
        return rc;
    }
    if (a.have_slice && (rc = select_slice(&f.table, &a, &slice)) >= 0) {
        inspect_unload(&f);
        return rc;
    }
    snprintf(source, sizeof source, "flock-inspect %s export of %s", FLOCK_VERSION_STRING, f.path);
    buf = malloc(f.table.slice_states);
    if (buf == NULL) {
        inspect_error("export", "out of memory");
        inspect_unload(&f);
        return HOST_EXIT_FAILURE;
    }
    rc = a.hdf5 ? export_hdf5(&f.table, &a, slice, source, buf) : export_csv(&f.table, &a, slice, buf);
    free(buf);
    inspect_unload(&f);
    return rc;
}
