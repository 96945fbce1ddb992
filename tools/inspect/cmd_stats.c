/*
 * cmd_stats.c - `flock-inspect stats FILE`: share of each action, and how
 * the table's bytes are spread over its parts and its blocks (slices).
 */
#include <getopt.h>
#include <stdlib.h>
#include <string.h>

#include "flock/table_format.h"
#include "inspect.h"
#include "json.h"

#define TOP_RECORDS 5
#define HIST_BUCKETS 33

static void usage(FILE *out)
{
    fputs("usage: flock-inspect stats [--json] [--top N] FILE\n"
          "\n"
          "Shows the share of each action (-1, 0, +1) over the whole table and for each\n"
          "follower roll z4, and how the table's bytes are spread: header, indexes,\n"
          "payload, and per block ((z1, z2) slice): how many distinct records there are,\n"
          "their sizes (min, median, mean, 90th percentile, max, a histogram) and the\n"
          "largest ones with the slices that use them.\n"
          "\n"
          "  --json      print one JSON object instead of text\n"
          "  --top N     list the N largest records (default 5)\n"
          "  -h, --help  show this help\n"
          "\n"
          "Exit status: 0 ok, 2 usage error, 3 unreadable or corrupt file.\n",
          out);
}

typedef struct record_stat {
    uint32_t bytes;
    uint32_t uses;
    uint32_t first_block;
    uint32_t counts[3];
    int seen;
} record_stat_t;

static int cmp_u32(const void *a, const void *b)
{
    const uint32_t x = *(const uint32_t *)a, y = *(const uint32_t *)b;
    return x < y ? -1 : x > y;
}

static int cmp_u64(const void *a, const void *b)
{
    const uint64_t x = *(const uint64_t *)a, y = *(const uint64_t *)b;
    return x < y ? -1 : x > y;
}

typedef struct stats {
    uint64_t counts[3];
    uint64_t *by_z4; /* n4 * 3 */
    record_stat_t *rec;
    uint32_t *sizes_sorted;
    uint32_t *top;   /* record numbers, largest first */
    uint32_t ntop;
    uint32_t hist[HIST_BUCKETS];
    uint32_t max_uses, max_uses_record;
    double mean_bytes;
    uint32_t layout[5];
    uint32_t worst_flat, worst_symbols; /* the costliest lookup (flock_table_worst_lookup) */
} stats_t;

static int compute(const flock_table_t *t, stats_t *s, uint32_t ntop)
{
    const uint32_t n4 = t->grid.axis[FLOCK_Z4].count;
    int8_t *buf = malloc(t->slice_states);
    uint32_t b, r, k, idx[FLOCK_DIMS];
    uint64_t total = 0;
    memset(s, 0, sizeof *s);
    s->by_z4 = calloc((size_t)n4 * 3u, sizeof *s->by_z4);
    s->rec = calloc(t->record_count, sizeof *s->rec);
    s->sizes_sorted = malloc((size_t)t->record_count * sizeof *s->sizes_sorted);
    s->top = malloc((size_t)(ntop > 0 ? ntop : 1) * sizeof *s->top);
    if (buf == NULL || s->by_z4 == NULL || s->rec == NULL || s->sizes_sorted == NULL || s->top == NULL) {
        free(buf);
        return -1;
    }
    for (b = 0; b < t->slice_count; b++) {
        uint32_t off, bytes;
        record_stat_t *rs;
        if (flock_table_block_record(t, b, &r) != FLOCK_OK || r >= t->record_count ||
            flock_table_block_info(t, b, NULL, NULL, &off, &bytes) != FLOCK_OK) {
            free(buf);
            return -1;
        }
        rs = &s->rec[r];
        if (!rs->seen) {
            if (inspect_slice_decode(t, b, buf) != FLOCK_OK) {
                free(buf);
                return -1;
            }
            for (k = 0; k < t->slice_states; k++) {
                rs->counts[buf[k] + 1]++;
            }
            rs->bytes = bytes;
            rs->first_block = b;
            rs->seen = 1;
        }
        rs->uses++;
        if (rs->uses > s->max_uses) {
            s->max_uses = rs->uses;
            s->max_uses_record = r;
        }
        inspect_slice_indices(&t->grid, b, idx);
        for (k = 0; k < 3; k++) {
            s->counts[k] += rs->counts[k];
            s->by_z4[idx[FLOCK_Z4] * 3u + k] += rs->counts[k];
        }
    }
    free(buf);
    for (r = 0; r < t->record_count; r++) {
        uint32_t v = s->rec[r].bytes, bucket = 0;
        s->sizes_sorted[r] = v;
        total += v;
        while (bucket + 1 < HIST_BUCKETS && (v >> (bucket + 1)) != 0) {
            bucket++;
        }
        s->hist[v == 0 ? 0 : bucket + 1 < HIST_BUCKETS ? bucket + 1 : HIST_BUCKETS - 1]++;
    }
    qsort(s->sizes_sorted, t->record_count, sizeof *s->sizes_sorted, cmp_u32);
    s->mean_bytes = (double)total / (double)t->record_count;
    /* The ntop largest records (ties: lower record number first): sort (~bytes, record) keys. */
    {
        uint64_t *keys = malloc((size_t)t->record_count * sizeof *keys);
        if (keys == NULL) {
            return -1;
        }
        for (r = 0; r < t->record_count; r++) {
            keys[r] = ((uint64_t)(UINT32_MAX - s->rec[r].bytes) << 32) | r;
        }
        qsort(keys, t->record_count, sizeof *keys, cmp_u64);
        for (k = 0; k < ntop && k < t->record_count; k++) {
            s->top[k] = (uint32_t)keys[k];
        }
        free(keys);
    }
    s->ntop = k;
    flock_table_layout(t, &s->layout[0], &s->layout[1], &s->layout[2], &s->layout[3], &s->layout[4]);
    return flock_table_worst_lookup(t, &s->worst_flat, &s->worst_symbols) == FLOCK_OK ? 0 : -1;
}

static void free_stats(stats_t *s)
{
    free(s->by_z4);
    free(s->rec);
    free(s->sizes_sorted);
    free(s->top);
}

static uint32_t percentile(const stats_t *s, uint32_t n, double p)
{
    uint32_t i = (uint32_t)(p * (double)(n - 1u) + 0.5);
    return s->sizes_sorted[i < n ? i : n - 1u];
}

static void slice_desc(const flock_table_t *t, uint32_t b, char *buf, size_t size)
{
    uint32_t idx[FLOCK_DIMS];
    char v[4][32];
    int i;
    inspect_slice_indices(&t->grid, b, idx);
    for (i = 0; i < 4; i++) {
        inspect_format_value(v[i], sizeof v[i], inspect_axis_to_human(i + 2, inspect_axis_value(&t->grid, i + 2, idx[i + 2])));
    }
    snprintf(buf, size, "slice %lu (z3 = %s, z4 = %s, z5 = %s, z6 = %s deg)", (unsigned long)b, v[0], v[1], v[2],
             v[3]);
}

static void print_text(const inspect_file_t *f, const stats_t *s)
{
    const flock_table_t *t = &f->table;
    const uint32_t n4 = t->grid.axis[FLOCK_Z4].count, nr = t->record_count;
    static const char *const part[5] = {"header", "slice index", "record index", "payload", "CRC"};
    const double n = (double)t->n_states;
    char desc[256], v[32], v4[256];
    uint32_t i, k;

    printf("%s: %lu entries, %lu bytes\n", f->path, (unsigned long)t->n_states, (unsigned long)t->file_bytes);
    printf("actions       -1: %llu (%.2f%%)   0: %llu (%.2f%%)   +1: %llu (%.2f%%)\n",
           (unsigned long long)s->counts[0], 100.0 * (double)s->counts[0] / n, (unsigned long long)s->counts[1],
           100.0 * (double)s->counts[1] / n, (unsigned long long)s->counts[2], 100.0 * (double)s->counts[2] / n);
    printf("by follower roll z4:\n");
    for (i = 0; i < n4; i++) {
        const double m = (double)(s->by_z4[i * 3u] + s->by_z4[i * 3u + 1u] + s->by_z4[i * 3u + 2u]);
        inspect_format_value(v, sizeof v, inspect_axis_to_human(FLOCK_Z4, inspect_axis_value(&t->grid, FLOCK_Z4, i)));
        printf("  z4 = %6s deg    -1: %6.2f%%    0: %6.2f%%    +1: %6.2f%%\n", v,
               100.0 * (double)s->by_z4[i * 3u] / m, 100.0 * (double)s->by_z4[i * 3u + 1u] / m,
               100.0 * (double)s->by_z4[i * 3u + 2u] / m);
    }
    printf("bytes         %lu in all, %.4f bits per entry\n", (unsigned long)t->file_bytes,
           8.0 * (double)t->file_bytes / n);
    for (k = 0; k < 5; k++) {
        printf("  %-13s %10lu  (%5.1f%%)\n", part[k], (unsigned long)s->layout[k],
               100.0 * (double)s->layout[k] / (double)t->file_bytes);
    }
    printf("blocks        %lu slices of %lu entries; %lu distinct records (%.1f%%), so %lu slices reuse a record\n",
           (unsigned long)t->slice_count, (unsigned long)t->slice_states, (unsigned long)nr,
           100.0 * (double)nr / (double)t->slice_count, (unsigned long)(t->slice_count - nr));
    slice_desc(t, s->rec[s->max_uses_record].first_block, desc, sizeof desc);
    printf("              the most shared record (%lu) serves %lu slices, e.g. %s\n",
           (unsigned long)s->max_uses_record, (unsigned long)s->max_uses, desc);
    printf("record bytes  min %lu, median %lu, mean %.1f, 90%% %lu, max %lu (bits per entry: min %.3f, mean %.3f, "
           "max %.3f)\n",
           (unsigned long)s->sizes_sorted[0], (unsigned long)percentile(s, nr, 0.5), s->mean_bytes,
           (unsigned long)percentile(s, nr, 0.9), (unsigned long)s->sizes_sorted[nr - 1u],
           8.0 * s->sizes_sorted[0] / (double)t->slice_states, 8.0 * s->mean_bytes / (double)t->slice_states,
           8.0 * s->sizes_sorted[nr - 1u] / (double)t->slice_states);
    printf("histogram     record size in bytes: number of records\n");
    for (k = 0; k < HIST_BUCKETS; k++) {
        if (s->hist[k] > 0) {
            const unsigned long lo = k == 0 ? 0ul : 1ul << (k - 1), hi = k == 0 ? 0ul : (1ul << k) - 1ul;
            int bar = (int)(50.0 * s->hist[k] / (double)nr + 0.5), b;
            printf("  %7lu .. %-7lu %8lu  ", lo, hi, (unsigned long)s->hist[k]);
            for (b = 0; b < bar; b++) putchar('#');
            putchar('\n');
        }
    }
    flock_codec_describe(t, desc, sizeof desc);
    printf("lookup        %s\n", desc);
    slice_desc(t, s->worst_flat / t->slice_states, v4, sizeof v4);
    printf("              costliest: state %lu decodes %lu %s (row %lu, column %lu of %s)\n",
           (unsigned long)s->worst_flat, (unsigned long)s->worst_symbols,
           t->codec == FLOCK_TBL_CODEC_EDGE ? "binary decisions" : "tokens",
           (unsigned long)(s->worst_flat % t->slice_states / t->grid.axis[FLOCK_Z1].count),
           (unsigned long)(s->worst_flat % t->grid.axis[FLOCK_Z1].count), v4);
    printf("largest records:\n");
    for (k = 0; k < s->ntop; k++) {
        const record_stat_t *r = &s->rec[s->top[k]];
        slice_desc(t, r->first_block, desc, sizeof desc);
        printf("  record %-6lu %7lu bytes, used by %lu slice%s, e.g. %s\n", (unsigned long)s->top[k],
               (unsigned long)r->bytes, (unsigned long)r->uses, r->uses == 1 ? "" : "s", desc);
    }
}

static void print_json(const inspect_file_t *f, const stats_t *s)
{
    const flock_table_t *t = &f->table;
    const uint32_t n4 = t->grid.axis[FLOCK_Z4].count, nr = t->record_count;
    static const char *const part[5] = {"header", "slice_index", "record_index", "payload", "crc"};
    json_t j;
    uint32_t i, k, idx[FLOCK_DIMS];

    json_init(&j, stdout);
    json_object_begin(&j, NULL);
    json_string(&j, "file", f->path);
    json_uint(&j, "entries", t->n_states);
    json_object_begin(&j, "actions");
    json_uint(&j, "-1", s->counts[0]);
    json_uint(&j, "0", s->counts[1]);
    json_uint(&j, "+1", s->counts[2]);
    json_object_end(&j);
    json_object_begin(&j, "action_share");
    json_number(&j, "-1", (double)s->counts[0] / (double)t->n_states);
    json_number(&j, "0", (double)s->counts[1] / (double)t->n_states);
    json_number(&j, "+1", (double)s->counts[2] / (double)t->n_states);
    json_object_end(&j);
    json_array_begin(&j, "by_z4");
    for (i = 0; i < n4; i++) {
        json_object_begin(&j, NULL);
        json_number(&j, "z4_deg", inspect_axis_to_human(FLOCK_Z4, inspect_axis_value(&t->grid, FLOCK_Z4, i)));
        json_uint(&j, "-1", s->by_z4[i * 3u]);
        json_uint(&j, "0", s->by_z4[i * 3u + 1u]);
        json_uint(&j, "+1", s->by_z4[i * 3u + 2u]);
        json_object_end(&j);
    }
    json_array_end(&j);
    json_object_begin(&j, "bytes");
    json_uint(&j, "total", t->file_bytes);
    for (k = 0; k < 5; k++) {
        json_uint(&j, part[k], s->layout[k]);
    }
    json_number(&j, "bits_per_entry", 8.0 * (double)t->file_bytes / (double)t->n_states);
    json_object_end(&j);
    json_object_begin(&j, "blocks");
    json_uint(&j, "slices", t->slice_count);
    json_uint(&j, "slice_states", t->slice_states);
    json_uint(&j, "records", nr);
    json_uint(&j, "max_uses", s->max_uses);
    json_uint(&j, "record_bytes_min", s->sizes_sorted[0]);
    json_uint(&j, "record_bytes_median", percentile(s, nr, 0.5));
    json_number(&j, "record_bytes_mean", s->mean_bytes);
    json_uint(&j, "record_bytes_p90", percentile(s, nr, 0.9));
    json_uint(&j, "record_bytes_max", s->sizes_sorted[nr - 1u]);
    json_array_begin(&j, "histogram");
    for (k = 0; k < HIST_BUCKETS; k++) {
        if (s->hist[k] > 0) {
            json_object_begin(&j, NULL);
            json_uint(&j, "min_bytes", k == 0 ? 0u : 1ull << (k - 1));
            json_uint(&j, "max_bytes", k == 0 ? 0u : (1ull << k) - 1u);
            json_uint(&j, "records", s->hist[k]);
            json_object_end(&j);
        }
    }
    json_array_end(&j);
    json_array_begin(&j, "largest");
    for (k = 0; k < s->ntop; k++) {
        const record_stat_t *r = &s->rec[s->top[k]];
        json_object_begin(&j, NULL);
        json_uint(&j, "record", s->top[k]);
        json_uint(&j, "bytes", r->bytes);
        json_uint(&j, "uses", r->uses);
        json_uint(&j, "example_slice", r->first_block);
        inspect_slice_indices(&t->grid, r->first_block, idx);
        json_number(&j, "z3_deg", inspect_axis_to_human(2, inspect_axis_value(&t->grid, 2, idx[2])));
        json_number(&j, "z4_deg", inspect_axis_to_human(3, inspect_axis_value(&t->grid, 3, idx[3])));
        json_number(&j, "z5_deg", inspect_axis_to_human(4, inspect_axis_value(&t->grid, 4, idx[4])));
        json_number(&j, "z6_deg", inspect_axis_to_human(5, inspect_axis_value(&t->grid, 5, idx[5])));
        json_object_end(&j);
    }
    json_array_end(&j);
    json_object_end(&j);
    json_object_begin(&j, "lookup");
    json_uint(&j, "codec", t->codec);
    json_uint(&j, "costliest_state", s->worst_flat);
    json_uint(&j, "costliest_symbols", s->worst_symbols);
    json_string(&j, "symbols", t->codec == FLOCK_TBL_CODEC_EDGE ? "binary decisions" : "tokens");
    if (t->codec == FLOCK_TBL_CODEC_EDGE) {
        json_uint(&j, "bound", t->codec_words.edge.decision_budget);
    }
    json_object_end(&j);
    json_object_end(&j);
    json_finish(&j);
}

int cmd_stats(int argc, char **argv)
{
    static const struct option opts[] = {{"json", no_argument, NULL, 'j'},
                                         {"top", required_argument, NULL, 't'},
                                         {"help", no_argument, NULL, 'h'},
                                         {NULL, 0, NULL, 0}};
    inspect_file_t f;
    unsigned long ntop = TOP_RECORDS;
    int json = 0, c, rc;
    stats_t s;

    optind = 0;
    opterr = 0;
    while ((c = getopt_long(argc, argv, ":h", opts, NULL)) != -1) {
        switch (c) {
        case 'j': json = 1; break;
        case 't':
            if (inspect_parse_uint(optarg, 0, 1000, &ntop) != 0) {
                inspect_error("stats", "--top needs a count in 0..1000, not '%s'", optarg);
                return HOST_EXIT_USAGE;
            }
            break;
        case 'h': usage(stdout); return HOST_EXIT_OK;
        default: return inspect_bad_option("stats", c, argv);
        }
    }
    if (argc - optind != 1) {
        inspect_error("stats", "expected one FILE (see 'flock-inspect stats --help')");
        return HOST_EXIT_USAGE;
    }
    rc = inspect_load(&f, argv[optind]);
    if (rc != HOST_EXIT_OK) {
        return rc;
    }
    if (compute(&f.table, &s, (uint32_t)ntop) != 0) {
        inspect_error("stats", "%s: cannot walk the table's blocks (out of memory?)", f.path);
        free_stats(&s);
        inspect_unload(&f);
        return HOST_EXIT_BAD_INPUT;
    }
    if (json) {
        print_json(&f, &s);
    } else {
        print_text(&f, &s);
    }
    free_stats(&s);
    inspect_unload(&f);
    return HOST_EXIT_OK;
}
