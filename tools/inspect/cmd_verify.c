/*
 * cmd_verify.c - `flock-inspect verify FILE [--against policy.h5]`: full
 * decode of every entry, checksum, and optionally every entry against F0.
 */
#include <getopt.h>
#include <stdlib.h>
#include <string.h>

#include "flock/crc32.h"
#include "flock/policy_files.h"
#include "flock/table_format.h"
#include "inspect.h"

static void usage(FILE *out)
{
    fputs("usage: flock-inspect verify [--against POLICY.h5] [--max-report N] FILE\n"
          "\n"
          "Checks a policy table completely: recomputes its CRC-32, decodes every entry\n"
          "of every slice and checks that each is -1, 0 or +1 and keeps the roll command\n"
          "on the command axis. With --against, also checks that the grid and parameters\n"
          "equal those of the generator's policy.h5 and that every entry equals F0 there.\n"
          "Says what failed and where (grid point in metres and degrees).\n"
          "\n"
          "  --against POLICY.h5  compare with F0 of this policy.h5 (or an 'export' HDF5)\n"
          "  --max-report N       list at most N differing entries (default 10)\n"
          "  -h, --help           show this help\n"
          "\n"
          "Exit status: 0 all is well, 1 a check failed, 2 usage error,\n"
          "3 unreadable or corrupt file.\n",
          out);
}

static void describe_point(const flock_grid_t *g, uint32_t flat, char *buf, size_t size)
{
    uint32_t idx[FLOCK_DIMS];
    size_t used = 0;
    int i;
    if (flock_grid_unflatten(g, flat, idx) != FLOCK_OK) {
        snprintf(buf, size, "flat %lu", (unsigned long)flat);
        return;
    }
    used += (size_t)snprintf(buf, size, "flat %lu (", (unsigned long)flat);
    for (i = 0; i < FLOCK_DIMS && used < size; i++) {
        char v[32];
        inspect_format_value(v, sizeof v, inspect_axis_to_human(i, inspect_axis_value(g, i, idx[i])));
        used += (size_t)snprintf(buf + used, size - used, "%s%s = %s %s", i ? ", " : "", inspect_axis_name(i), v,
                                 inspect_axis_unit(i));
    }
    if (used < size) {
        snprintf(buf + used, size - used, ")");
    }
}

/*
 * Compares the table's grid and parameters with those of policy.h5 (every
 * field the table carries, flock/policy_meta.h); prints each difference.
 * Returns the number found.
 */
static int compare_header(const flock_table_t *t, const flock_policy_meta_t *p, int *grid_differs)
{
    flock_policy_meta_t m;
    char x[96], y[96];
    size_t k;
    int n = 0, i;
    *grid_differs = 0;
    for (i = 0; i < FLOCK_DIMS; i++) {
        if (!flock_pf_axis_equal(&t->grid.axis[i], &p->grid.axis[i])) {
            flock_pf_axis_format(&t->grid, i, x, sizeof x);
            flock_pf_axis_format(&p->grid, i, y, sizeof y);
            printf("  FAILED  grid axis %s differs: table %s, policy %s\n", inspect_axis_name(i), x, y);
            *grid_differs = 1;
            n++;
        }
    }
    flock_pf_meta_from_table(&m, t);
    for (k = 0; k < flock_pf_field_count; k++) {
        const flock_pf_field_t *f = &flock_pf_fields[k];
        if (f->in_table && !flock_pf_field_equal(f, &m, p)) {
            flock_pf_field_format(f, &m, x, sizeof x);
            flock_pf_field_format(f, p, y, sizeof y);
            printf("  FAILED  parameter %s differs: table %s, policy %s\n", f->name, x, y);
            n++;
        }
    }
    return n;
}

static int verify_entries(const flock_table_t *t, unsigned long max_report, uint32_t counts[3])
{
    const uint32_t n4 = t->grid.axis[FLOCK_Z4].count;
    int8_t *buf = malloc(t->slice_states);
    uint32_t s, k, idx[FLOCK_DIMS], bad = 0, first_flat, n;
    char where[256];
    if (buf == NULL) {
        printf("  FAILED  out of memory\n");
        return -1;
    }
    counts[0] = counts[1] = counts[2] = 0;
    for (s = 0; s < t->slice_count; s++) {
        int st = flock_table_block_info(t, s, &first_flat, &n, NULL, NULL);
        if (st == FLOCK_OK && (first_flat != s * t->slice_states || n != t->slice_states)) {
            st = FLOCK_EOFFSET;
        }
        if (st == FLOCK_OK) {
            st = inspect_slice_decode(t, s, buf);
        }
        if (st != FLOCK_OK) {
            printf("  FAILED  slice %lu does not decode: %s\n", (unsigned long)s, flock_strerror(st));
            free(buf);
            return -1;
        }
        inspect_slice_indices(&t->grid, s, idx);
        for (k = 0; k < n; k++) {
            const int a = buf[k];
            const long cmd = (long)idx[3] + a;
            if (a < -1 || a > 1 || cmd < 0 || cmd >= (long)n4) {
                if (bad < max_report) {
                    describe_point(&t->grid, first_flat + k, where, sizeof where);
                    printf("  FAILED  entry %d at %s is not a valid action there\n", a, where);
                }
                bad++;
            } else {
                counts[a + 1]++;
            }
        }
    }
    free(buf);
    return (int)(bad > 0);
}

static int verify_against(const flock_table_t *t, flock_pf_reader_t *p, unsigned long max_report,
                          uint32_t *differ_out)
{
    int8_t *a = malloc(t->slice_states), *b = malloc(t->slice_states);
    uint32_t s, k, differ = 0, worst_slice = 0, worst = 0, slices_differ = 0;
    char err[256], where[256];
    int rc = 0;
    if (a == NULL || b == NULL) {
        free(a);
        free(b);
        printf("  FAILED  out of memory\n");
        return -1;
    }
    for (s = 0; s < t->slice_count; s++) {
        uint32_t here = 0;
        if (inspect_slice_decode(t, s, a) != FLOCK_OK) {
            rc = -1;
            break;
        }
        if (flock_pf_read_slice(p, "F0", FLOCK_PF_INT8, s, b, err, sizeof err) != 0) {
            inspect_error("verify", "%s", err);
            rc = -2;
            break;
        }
        for (k = 0; k < t->slice_states; k++) {
            if (a[k] != b[k]) {
                if (differ < max_report) {
                    describe_point(&t->grid, s * t->slice_states + k, where, sizeof where);
                    printf("  FAILED  %s: table %s, F0 %s\n", where, inspect_action_str(a[k]), inspect_action_str(b[k]));
                }
                differ++;
                here++;
            }
        }
        if (here > 0) {
            slices_differ++;
        }
        if (here > worst) {
            worst = here;
            worst_slice = s;
        }
    }
    free(a);
    free(b);
    *differ_out = differ;
    if (rc == 0 && differ > 0) {
        uint32_t idx[FLOCK_DIMS];
        char v[4][32];
        int i;
        inspect_slice_indices(&t->grid, worst_slice, idx);
        for (i = 0; i < 4; i++) {
            inspect_format_value(v[i], sizeof v[i], inspect_axis_to_human(i + 2, inspect_axis_value(&t->grid, i + 2, idx[i + 2])));
        }
        if (differ > max_report) {
            printf("          ... and %lu more\n", (unsigned long)(differ - max_report));
        }
        printf("  FAILED  %lu of %lu entries differ from F0, in %lu of %lu slices; most in slice %lu "
               "(z3 = %s, z4 = %s, z5 = %s, z6 = %s deg: %lu entries)\n",
               (unsigned long)differ, (unsigned long)t->n_states, (unsigned long)slices_differ,
               (unsigned long)t->slice_count, (unsigned long)worst_slice, v[0], v[1], v[2], v[3],
               (unsigned long)worst);
    }
    return rc;
}

int cmd_verify(int argc, char **argv)
{
    static const struct option opts[] = {{"against", required_argument, NULL, 'a'},
                                         {"max-report", required_argument, NULL, 'm'},
                                         {"help", no_argument, NULL, 'h'},
                                         {NULL, 0, NULL, 0}};
    const char *against = NULL;
    unsigned long max_report = 10;
    inspect_file_t f;
    flock_pf_reader_t *p = NULL;
    uint32_t crc = 0, counts[3];
    int c, rc, failed = 0;
    char err[512];

    optind = 0;
    opterr = 0;
    while ((c = getopt_long(argc, argv, ":h", opts, NULL)) != -1) {
        switch (c) {
        case 'a': against = optarg; break;
        case 'm':
            if (inspect_parse_uint(optarg, 0, 1000000000ul, &max_report) != 0) {
                inspect_error("verify", "--max-report needs a count, not '%s'", optarg);
                return HOST_EXIT_USAGE;
            }
            break;
        case 'h': usage(stdout); return HOST_EXIT_OK;
        default: return inspect_bad_option("verify", c, argv);
        }
    }
    if (argc - optind != 1) {
        inspect_error("verify", "expected one FILE (see 'flock-inspect verify --help')");
        return HOST_EXIT_USAGE;
    }
    rc = inspect_load(&f, argv[optind]);
    if (rc != HOST_EXIT_OK) {
        printf("verify %s: FAILED (unreadable or corrupt, see the message above)\n", argv[optind]);
        return rc;
    }
    if (against != NULL && (flock_pf_open(&p, against, FLOCK_PF_ACCEPT_EXPORT, err, sizeof err) != 0 ||
                            flock_pf_check_grid_dataset(p, "F0", FLOCK_PF_INT8, err, sizeof err) != 0)) {
        inspect_error("verify", "%s", err);
        flock_pf_close(p);
        inspect_unload(&f);
        return HOST_EXIT_BAD_INPUT;
    }
    printf("verify %s\n", f.path);

    flock_crc32(&crc, f.table.base, f.table.file_bytes - FLOCK_TBL_CRC_BYTES);
    if (crc != f.table.crc32) {
        printf("  FAILED  checksum: stored 0x%08lx, computed 0x%08lx\n", (unsigned long)f.table.crc32,
               (unsigned long)crc);
        failed = 1;
    } else {
        printf("  ok      checksum CRC-32 0x%08lx over %lu bytes\n", (unsigned long)crc,
               (unsigned long)(f.table.file_bytes - FLOCK_TBL_CRC_BYTES));
    }
    if (f.size > f.table.file_bytes) {
        printf("  warning %zu bytes after the end of the table (ignored by the runtime)\n",
               f.size - f.table.file_bytes);
    }
    rc = verify_entries(&f.table, max_report, counts);
    if (rc != 0) {
        failed = 1;
    } else {
        printf("  ok      %lu entries decoded in %lu slices (%lu records): %lu x -1, %lu x 0, %lu x +1, "
               "all on the command axis\n",
               (unsigned long)f.table.n_states, (unsigned long)f.table.slice_count,
               (unsigned long)f.table.record_count, (unsigned long)counts[0], (unsigned long)counts[1],
               (unsigned long)counts[2]);
    }
    if (against != NULL) {
        int grid_differs = 0;
        int nh = compare_header(&f.table, flock_pf_meta(p), &grid_differs);
        if (nh > 0) {
            failed = 1;
        } else {
            printf("  ok      grid and parameters equal those of %s\n", against);
        }
        if (grid_differs) {
            printf("  FAILED  entries not compared: the grids differ\n");
        } else {
            uint32_t differ = 0;
            rc = verify_against(&f.table, p, max_report, &differ);
            if (rc == -2) {
                flock_pf_close(p);
                inspect_unload(&f);
                return HOST_EXIT_BAD_INPUT;
            }
            if (rc != 0 || differ > 0) {
                failed = 1;
            } else {
                printf("  ok      all %lu entries equal F0 of %s\n", (unsigned long)f.table.n_states, against);
            }
        }
        flock_pf_close(p);
    }
    printf("verify %s: %s\n", f.path, failed ? "FAILED" : "OK");
    inspect_unload(&f);
    return failed ? HOST_EXIT_FAILURE : HOST_EXIT_OK;
}
