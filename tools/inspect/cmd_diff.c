/*
 * cmd_diff.c - `flock-inspect diff A B`: how many and which states two
 * tables on the same grid decide differently, and where.
 */
#include <getopt.h>
#include <stdlib.h>
#include <string.h>

#include "flock/policy_fields.h"
#include "inspect.h"
#include "json.h"

static void usage(FILE *out)
{
    fputs("usage: flock-inspect diff [--json] [--top N] A B\n"
          "\n"
          "Compares two tables on the same grid entry by entry: how many and what share\n"
          "of the states have a different action, how the actions changed (A -> B), how\n"
          "the differences spread over z3..z6, and the slices that differ most. Header\n"
          "differences (parameters, seed, config hash) are listed too.\n"
          "\n"
          "  --json      print one JSON object instead of text\n"
          "  --top N     list the N most different slices (default 10)\n"
          "  -h, --help  show this help\n"
          "\n"
          "Exit status: 0 identical decisions, 1 differences found (or the grids differ),\n"
          "2 usage error, 3 unreadable or corrupt file.\n",
          out);
}

/* Differences between two records, cached by the (record A, record B) pair. */
typedef struct pair_entry {
    uint64_t key; /* (ra << 32 | rb) + 1; 0 = empty */
    uint32_t m[9]; /* m[3 * (a + 1) + (b + 1)] = entries with action a in A and b in B */
} pair_entry_t;

typedef struct diff_result {
    uint64_t m[9];
    uint64_t differ;
    uint32_t *slice_differ; /* per slice */
    uint64_t *by_axis[FLOCK_DIMS]; /* per value of axes z3..z6 */
    uint32_t slices_differ;
} diff_result_t;

/*
 * Lists the parameters (every field the table header carries,
 * flock/policy_meta.h) that differ: as text lines and/or JSON strings.
 * Returns how many differ.
 */
static int header_diffs(const flock_table_t *a, const flock_table_t *b, json_t *j, int text)
{
    flock_policy_meta_t ma, mb;
    char x[48], y[48];
    size_t k;
    int n = 0;
    flock_pf_meta_from_table(&ma, a);
    flock_pf_meta_from_table(&mb, b);
    for (k = 0; k < flock_pf_field_count; k++) {
        const flock_pf_field_t *f = &flock_pf_fields[k];
        if (!f->in_table || flock_pf_field_equal(f, &ma, &mb)) {
            continue;
        }
        if (text) {
            flock_pf_field_format(f, &ma, x, sizeof x);
            flock_pf_field_format(f, &mb, y, sizeof y);
            printf("  header  %-18s %s vs %s\n", f->name, x, y);
        }
        if (j != NULL) json_string(j, NULL, f->name);
        n++;
    }
    return n;
}

static int compute(const flock_table_t *ta, const flock_table_t *tb, diff_result_t *r)
{
    const uint32_t ns = ta->slice_count, n = ta->slice_states;
    size_t cap = 16, i;
    pair_entry_t *cache;
    int8_t *a = malloc(n), *b = malloc(n);
    uint32_t s, k, idx[FLOCK_DIMS];
    int ax;

    memset(r, 0, sizeof *r);
    while (cap < 2u * (size_t)ns) cap <<= 1;
    cache = calloc(cap, sizeof *cache);
    r->slice_differ = calloc(ns, sizeof *r->slice_differ);
    for (ax = FLOCK_Z3; ax < FLOCK_DIMS; ax++) {
        r->by_axis[ax] = calloc(ta->grid.axis[ax].count, sizeof *r->by_axis[ax]);
    }
    if (a == NULL || b == NULL || cache == NULL || r->slice_differ == NULL || r->by_axis[FLOCK_Z3] == NULL ||
        r->by_axis[FLOCK_Z4] == NULL || r->by_axis[FLOCK_Z5] == NULL || r->by_axis[FLOCK_Z6] == NULL) {
        free(a);
        free(b);
        free(cache);
        return -1;
    }
    for (s = 0; s < ns; s++) {
        uint32_t ra = 0, rb = 0, here = 0;
        uint64_t key;
        pair_entry_t *e;
        if (flock_table_block_record(ta, s, &ra) != FLOCK_OK || flock_table_block_record(tb, s, &rb) != FLOCK_OK) {
            free(a);
            free(b);
            free(cache);
            return -1;
        }
        key = (((uint64_t)ra << 32) | rb) + 1u;
        i = (size_t)((key * 0x9E3779B97F4A7C15ull) >> 20) & (cap - 1u);
        while (cache[i].key != 0 && cache[i].key != key) {
            i = (i + 1u) & (cap - 1u);
        }
        e = &cache[i];
        if (e->key == 0) {
            e->key = key;
            if (inspect_slice_decode(ta, s, a) != FLOCK_OK || inspect_slice_decode(tb, s, b) != FLOCK_OK) {
                free(a);
                free(b);
                free(cache);
                return -1;
            }
            for (k = 0; k < n; k++) {
                e->m[3 * (a[k] + 1) + (b[k] + 1)]++;
            }
        }
        for (k = 0; k < 9; k++) {
            r->m[k] += e->m[k];
            if (k % 4 != 0) { /* off the diagonal */
                here += e->m[k];
            }
        }
        r->slice_differ[s] = here;
        r->differ += here;
        if (here > 0) {
            r->slices_differ++;
            inspect_slice_indices(&ta->grid, s, idx);
            for (ax = FLOCK_Z3; ax < FLOCK_DIMS; ax++) {
                r->by_axis[ax][idx[ax]] += here;
            }
        }
    }
    free(a);
    free(b);
    free(cache);
    return 0;
}

static void free_result(diff_result_t *r)
{
    int ax;
    free(r->slice_differ);
    for (ax = 0; ax < FLOCK_DIMS; ax++) free(r->by_axis[ax]);
}

static int cmp_u64(const void *x, const void *y)
{
    const uint64_t a = *(const uint64_t *)x, b = *(const uint64_t *)y;
    return a < b ? -1 : a > b;
}

/* Slices ordered by difference count, largest first (ties: lower slice first). */
static uint32_t top_slices(const diff_result_t *r, uint32_t ns, uint32_t ntop, uint32_t *out)
{
    uint64_t *keys = malloc((size_t)ns * sizeof *keys);
    uint32_t s, k = 0;
    if (keys == NULL) return 0;
    for (s = 0; s < ns; s++) {
        keys[s] = ((uint64_t)(UINT32_MAX - r->slice_differ[s]) << 32) | s;
    }
    qsort(keys, ns, sizeof *keys, cmp_u64);
    for (k = 0; k < ntop && k < ns && r->slice_differ[(uint32_t)keys[k]] > 0; k++) {
        out[k] = (uint32_t)keys[k];
    }
    free(keys);
    return k;
}

/* Parses the options. Returns -1 to go on, or the exit code. */
static int parse_args(int argc, char **argv, int *json, unsigned long *ntop)
{
    static const struct option opts[] = {{"json", no_argument, NULL, 'j'},
                                         {"top", required_argument, NULL, 't'},
                                         {"help", no_argument, NULL, 'h'},
                                         {NULL, 0, NULL, 0}};
    int c;
    optind = 0;
    opterr = 0;
    while ((c = getopt_long(argc, argv, ":h", opts, NULL)) != -1) {
        switch (c) {
        case 'j': *json = 1; break;
        case 't':
            if (inspect_parse_uint(optarg, 0, 100000, ntop) != 0) {
                inspect_error("diff", "--top needs a count in 0..100000, not '%s'", optarg);
                return HOST_EXIT_USAGE;
            }
            break;
        case 'h': usage(stdout); return HOST_EXIT_OK;
        default: return inspect_bad_option("diff", c, argv);
        }
    }
    if (argc - optind != 2) {
        inspect_error("diff", "expected two FILEs A B (see 'flock-inspect diff --help')");
        return HOST_EXIT_USAGE;
    }
    return -1;
}

/* The grids differ on axis: no entry-by-entry comparison. */
static void print_grid_mismatch(const inspect_file_t *fa, const inspect_file_t *fb, int axis, int json)
{
    char x[96], y[96];
    json_t j;
    if (json) {
        json_init(&j, stdout);
        json_object_begin(&j, NULL);
        json_string(&j, "a", fa->path);
        json_string(&j, "b", fb->path);
        json_bool(&j, "grids_equal", 0);
        json_string(&j, "grid_axis_differs", inspect_axis_name(axis));
        json_bool(&j, "identical", 0);
        json_object_end(&j);
        json_finish(&j);
        return;
    }
    flock_pf_axis_format(&fa->table.grid, axis, x, sizeof x);
    flock_pf_axis_format(&fb->table.grid, axis, y, sizeof y);
    printf("diff %s %s\n  grids differ on axis %s: %s vs %s; the entries cannot be compared one by one\n", fa->path,
           fb->path, inspect_axis_name(axis), x, y);
}

static void print_json(const flock_table_t *ta, const flock_table_t *tb, const char *pa, const char *pb,
                       const diff_result_t *r, const uint32_t *top, uint32_t ntop_found)
{
    const flock_grid_t *g = &ta->grid;
    uint32_t k, idx[FLOCK_DIMS];
    json_t j;
    int ax;
    json_init(&j, stdout);
    json_object_begin(&j, NULL);
    json_string(&j, "a", pa);
    json_string(&j, "b", pb);
    json_bool(&j, "grids_equal", 1);
    json_array_begin(&j, "header_differences");
    header_diffs(ta, tb, &j, 0);
    json_array_end(&j);
    json_uint(&j, "states", ta->n_states);
    json_uint(&j, "differ", r->differ);
    json_number(&j, "share", (double)r->differ / (double)ta->n_states);
    json_uint(&j, "slices", ta->slice_count);
    json_uint(&j, "slices_differ", r->slices_differ);
    json_bool(&j, "identical", r->differ == 0);
    json_array_begin(&j, "changes");
    for (k = 0; k < 9; k++) {
        if (k % 4 != 0 && r->m[k] > 0) {
            json_object_begin(&j, NULL);
            json_int(&j, "a", (int)(k / 3) - 1);
            json_int(&j, "b", (int)(k % 3) - 1);
            json_uint(&j, "count", r->m[k]);
            json_object_end(&j);
        }
    }
    json_array_end(&j);
    json_object_begin(&j, "by_axis");
    for (ax = FLOCK_Z3; ax < FLOCK_DIMS; ax++) {
        uint32_t v;
        json_array_begin(&j, inspect_axis_name(ax));
        for (v = 0; v < g->axis[ax].count; v++) {
            json_object_begin(&j, NULL);
            json_number(&j, "deg", inspect_axis_to_human(ax, inspect_axis_value(g, ax, v)));
            json_uint(&j, "differ", r->by_axis[ax][v]);
            json_object_end(&j);
        }
        json_array_end(&j);
    }
    json_object_end(&j);
    json_array_begin(&j, "top_slices");
    for (k = 0; k < ntop_found; k++) {
        inspect_slice_indices(g, top[k], idx);
        json_object_begin(&j, NULL);
        json_uint(&j, "slice", top[k]);
        json_number(&j, "z3_deg", inspect_axis_to_human(2, inspect_axis_value(g, 2, idx[2])));
        json_number(&j, "z4_deg", inspect_axis_to_human(3, inspect_axis_value(g, 3, idx[3])));
        json_number(&j, "z5_deg", inspect_axis_to_human(4, inspect_axis_value(g, 4, idx[4])));
        json_number(&j, "z6_deg", inspect_axis_to_human(5, inspect_axis_value(g, 5, idx[5])));
        json_uint(&j, "differ", r->slice_differ[top[k]]);
        json_number(&j, "share", (double)r->slice_differ[top[k]] / (double)ta->slice_states);
        json_object_end(&j);
    }
    json_array_end(&j);
    json_object_end(&j);
    json_finish(&j);
}

/* The differences per value of z3..z6 and the most different slices. */
static void print_text_where(const flock_table_t *ta, const diff_result_t *r, const uint32_t *top,
                             uint32_t ntop_found)
{
    const flock_grid_t *g = &ta->grid;
    uint32_t k, idx[FLOCK_DIMS];
    int ax;
    for (ax = FLOCK_Z3; ax < FLOCK_DIMS; ax++) {
        uint32_t v, shown = 0;
        printf("  by %s (deg) ", inspect_axis_name(ax));
        for (v = 0; v < g->axis[ax].count; v++) {
            char val[32];
            if (r->by_axis[ax][v] == 0) continue;
            if (shown > 0 && shown % 8 == 0) {
                printf("\n              ");
            }
            inspect_format_value(val, sizeof val, inspect_axis_to_human(ax, inspect_axis_value(g, ax, v)));
            printf(" %4s: %-8llu", val, (unsigned long long)r->by_axis[ax][v]);
            shown++;
        }
        printf("\n");
    }
    printf("  most different slices:\n");
    for (k = 0; k < ntop_found; k++) {
        char v[4][32];
        int i;
        inspect_slice_indices(g, top[k], idx);
        for (i = 0; i < 4; i++) {
            inspect_format_value(v[i], sizeof v[i], inspect_axis_to_human(i + 2, inspect_axis_value(g, i + 2, idx[i + 2])));
        }
        printf("    slice %-6lu z3 = %s, z4 = %s, z5 = %s, z6 = %s deg: %lu of %lu differ (%.2f%%)\n",
               (unsigned long)top[k], v[0], v[1], v[2], v[3], (unsigned long)r->slice_differ[top[k]],
               (unsigned long)ta->slice_states, 100.0 * r->slice_differ[top[k]] / (double)ta->slice_states);
    }
}

static void print_text(const flock_table_t *ta, const flock_table_t *tb, const char *pa, const char *pb,
                       const diff_result_t *r, const uint32_t *top, uint32_t ntop_found)
{
    static const char *const act[3] = {"-1", "0", "+1"};
    const double share = (double)r->differ / (double)ta->n_states;
    uint32_t k;
    printf("diff %s %s\n", pa, pb);
    if (header_diffs(ta, tb, NULL, 1) == 0) {
        printf("  header  equal (grid, parameters, seed, config hash)\n");
    }
    printf("  states  %llu of %lu differ (%.4f%%), in %lu of %lu slices\n", (unsigned long long)r->differ,
           (unsigned long)ta->n_states, 100.0 * share,
           (unsigned long)r->slices_differ, (unsigned long)ta->slice_count);
    if (r->differ > 0) {
        printf("  changes");
        for (k = 0; k < 9; k++) {
            if (k % 4 != 0 && r->m[k] > 0) {
                printf("  %s -> %s: %llu", act[k / 3], act[k % 3], (unsigned long long)r->m[k]);
            }
        }
        printf("\n");
        print_text_where(ta, r, top, ntop_found);
    }
    printf("diff: %s\n", r->differ == 0 ? "the tables decide identically" : "the tables differ");
}

int cmd_diff(int argc, char **argv)
{
    inspect_file_t fa, fb;
    unsigned long ntop = 10;
    int json = 0, rc, axis;
    diff_result_t r;
    uint32_t *top = NULL, ntop_found;

    memset(&r, 0, sizeof r);
    rc = parse_args(argc, argv, &json, &ntop);
    if (rc >= 0) return rc;
    rc = inspect_load(&fa, argv[optind]);
    if (rc != HOST_EXIT_OK) return rc;
    rc = inspect_load(&fb, argv[optind + 1]);
    if (rc != HOST_EXIT_OK) {
        inspect_unload(&fa);
        return rc;
    }
    axis = flock_pf_grid_first_difference(&fa.table.grid, &fb.table.grid);
    if (axis >= 0) {
        print_grid_mismatch(&fa, &fb, axis, json);
        inspect_unload(&fa);
        inspect_unload(&fb);
        return HOST_EXIT_FAILURE;
    }
    top = malloc((ntop > 0 ? ntop : 1) * sizeof *top);
    if (top == NULL || compute(&fa.table, &fb.table, &r) != 0) {
        inspect_error("diff", "cannot compare the tables (out of memory?)");
        free(top);
        free_result(&r);
        inspect_unload(&fa);
        inspect_unload(&fb);
        return HOST_EXIT_BAD_INPUT;
    }
    ntop_found = top_slices(&r, fa.table.slice_count, (uint32_t)ntop, top);
    if (json) {
        print_json(&fa.table, &fb.table, fa.path, fb.path, &r, top, ntop_found);
    } else {
        print_text(&fa.table, &fb.table, fa.path, fb.path, &r, top, ntop_found);
    }
    rc = r.differ == 0 ? HOST_EXIT_OK : HOST_EXIT_FAILURE;
    free(top);
    free_result(&r);
    inspect_unload(&fa);
    inspect_unload(&fb);
    return rc;
}
