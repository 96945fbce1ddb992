/*
 * cmd_info.c - `flock-inspect info FILE`: what a table is and holds.
 */
#include <getopt.h>
#include <string.h>

#include "inspect.h"
#include "json.h"

static void usage(FILE *out)
{
    fputs("usage: flock-inspect info [--json] FILE\n"
          "\n"
          "Shows a policy table's format version, grid (every axis in metres or degrees),\n"
          "cost and model parameters, horizon, samples, seed and config hash, sizes\n"
          "(entries, bytes, bits per entry, ratio to 2-bit packing) and checksum state.\n"
          "\n"
          "  --json      print one JSON object instead of text\n"
          "  -h, --help  show this help\n"
          "\n"
          "Exit status: 0 ok, 2 usage error, 3 unreadable or corrupt file.\n",
          out);
}

static void axis_line(const flock_grid_t *g, int i, char *buf, size_t size)
{
    const flock_axis_t *a = &g->axis[i];
    char lo[32], hi[32], st[32];
    flock_format_value(lo, sizeof lo, flock_axis_to_human(i, a->first));
    flock_format_value(hi, sizeof hi, flock_axis_to_human(i, flock_axis_value(g, i, a->count - 1u)));
    flock_format_value(st, sizeof st, flock_axis_to_human(i, a->step));
    snprintf(buf, size, "%s .. %s %s, step %s %s, %lu values, %s", lo, hi, flock_axis_unit(i), st,
             flock_axis_unit(i), (unsigned long)a->count, a->wraps ? "wraps" : "clamps at the ends");
}

static void print_text(const flock_inspect_file_t *f)
{
    const flock_table_t *t = &f->table;
    uint32_t hdr = 0, sidx = 0, ridx = 0, pay = 0, crc = 0;
    const double packed2 = (double)t->n_states / 4.0;
    char line[256];
    int i;

    flock_table_layout(t, &hdr, &sidx, &ridx, &pay, &crc);
    printf("file          %s (%zu bytes)\n", f->path, f->size);
    flock_codec_describe(t, line, sizeof line);
    printf("format        flock policy table, format version %lu, %s\n", (unsigned long)t->format_version, line);
    printf("checksum      CRC-32 0x%08lx, ok (table fully validated on open)\n", (unsigned long)t->crc32);
    if (f->size > t->file_bytes) {
        printf("warning       %zu bytes after the end of the table (ignored)\n", f->size - t->file_bytes);
    }
    printf("grid          %lu states = %lu x %lu x %lu x %lu x %lu x %lu\n", (unsigned long)t->n_states,
           (unsigned long)t->grid.axis[0].count, (unsigned long)t->grid.axis[1].count,
           (unsigned long)t->grid.axis[2].count, (unsigned long)t->grid.axis[3].count,
           (unsigned long)t->grid.axis[4].count, (unsigned long)t->grid.axis[5].count);
    for (i = 0; i < FLOCK_DIMS; i++) {
        axis_line(&t->grid, i, line, sizeof line);
        printf("  %s %-33s %s\n", flock_axis_name(i), flock_axis_meaning(i), line);
    }
    printf("cost          a = %g m, b = %g m, beta = %g 1/m\n", (double)t->cost.a_m, (double)t->cost.b_m,
           (double)t->cost.beta_per_m);
    printf("model         airspeed %g m/s (sigma %g m/s), decision step %g s, gravity %g m/s^2\n",
           t->airspeed_mean_mps, t->airspeed_sigma_mps, t->step_s, t->gravity_mps2);
    printf("solver        horizon K = %lu, samples Np = %lu, seed %llu, config hash 0x%016llx\n",
           (unsigned long)t->horizon_k, (unsigned long)t->samples_np, (unsigned long long)t->seed,
           (unsigned long long)t->config_hash);
    printf("size          %lu entries in %lu slices of %lu (%lu distinct records), %lu bytes\n",
           (unsigned long)t->n_states, (unsigned long)t->slice_count, (unsigned long)t->slice_states,
           (unsigned long)t->record_count, (unsigned long)t->file_bytes);
    printf("              %.4f bits per entry; %.4f x the 2-bit packing (%.0f bytes)\n",
           8.0 * (double)t->file_bytes / (double)t->n_states, (double)t->file_bytes / packed2, packed2);
    printf("layout        header %lu B, slice index %lu B, record index %lu B, payload %lu B, CRC %lu B\n",
           (unsigned long)hdr, (unsigned long)sidx, (unsigned long)ridx, (unsigned long)pay,
           (unsigned long)crc);
}

static void print_json(const flock_inspect_file_t *f)
{
    const flock_table_t *t = &f->table;
    uint32_t hdr = 0, sidx = 0, ridx = 0, pay = 0, crc = 0;
    char hex[32];
    flock_json_t j;
    int i;

    flock_table_layout(t, &hdr, &sidx, &ridx, &pay, &crc);
    flock_json_init(&j, stdout);
    flock_json_object_begin(&j, NULL);
    flock_json_string(&j, "file", f->path);
    flock_json_uint(&j, "file_size_bytes", f->size);
    flock_json_uint(&j, "format_version", t->format_version);
    flock_json_uint(&j, "codec", t->codec);
    flock_json_uint(&j, "checkpoint_rows", t->checkpoint_rows);
    flock_json_object_begin(&j, "checksum");
    flock_json_string(&j, "algorithm", "crc32");
    snprintf(hex, sizeof hex, "0x%08lx", (unsigned long)t->crc32);
    flock_json_string(&j, "stored", hex);
    flock_json_bool(&j, "ok", 1);
    flock_json_object_end(&j);
    flock_json_uint(&j, "trailing_bytes", f->size > t->file_bytes ? f->size - t->file_bytes : 0u);
    flock_json_array_begin(&j, "axes");
    for (i = 0; i < FLOCK_DIMS; i++) {
        const flock_axis_t *a = &t->grid.axis[i];
        flock_json_object_begin(&j, NULL);
        flock_json_string(&j, "name", flock_axis_name(i));
        flock_json_string(&j, "meaning", flock_axis_meaning(i));
        flock_json_string(&j, "unit", flock_axis_unit(i));
        flock_json_number(&j, "first", flock_axis_to_human(i, a->first));
        flock_json_number(&j, "last", flock_axis_to_human(i, flock_axis_value(&t->grid, i, a->count - 1u)));
        flock_json_number(&j, "step", flock_axis_to_human(i, a->step));
        flock_json_uint(&j, "count", a->count);
        flock_json_bool(&j, "wraps", a->wraps != 0);
        flock_json_number(&j, "first_si", (double)a->first);
        flock_json_number(&j, "step_si", (double)a->step);
        flock_json_object_end(&j);
    }
    flock_json_array_end(&j);
    flock_json_object_begin(&j, "params");
    flock_json_number(&j, "a_m", (double)t->cost.a_m);
    flock_json_number(&j, "b_m", (double)t->cost.b_m);
    flock_json_number(&j, "beta_per_m", (double)t->cost.beta_per_m);
    flock_json_number(&j, "airspeed_mean_mps", t->airspeed_mean_mps);
    flock_json_number(&j, "airspeed_sigma_mps", t->airspeed_sigma_mps);
    flock_json_number(&j, "step_s", t->step_s);
    flock_json_number(&j, "gravity_mps2", t->gravity_mps2);
    flock_json_uint(&j, "horizon_k", t->horizon_k);
    flock_json_uint(&j, "samples_np", t->samples_np);
    flock_json_uint(&j, "seed", t->seed);
    snprintf(hex, sizeof hex, "0x%016llx", (unsigned long long)t->config_hash);
    flock_json_string(&j, "config_hash", hex);
    flock_json_object_end(&j);
    flock_json_object_begin(&j, "size");
    flock_json_uint(&j, "entries", t->n_states);
    flock_json_uint(&j, "slices", t->slice_count);
    flock_json_uint(&j, "slice_states", t->slice_states);
    flock_json_uint(&j, "records", t->record_count);
    flock_json_uint(&j, "table_bytes", t->file_bytes);
    flock_json_number(&j, "bits_per_entry", 8.0 * (double)t->file_bytes / (double)t->n_states);
    flock_json_number(&j, "ratio_to_2bit", (double)t->file_bytes / ((double)t->n_states / 4.0));
    flock_json_object_end(&j);
    flock_json_object_begin(&j, "layout_bytes");
    flock_json_uint(&j, "header", hdr);
    flock_json_uint(&j, "slice_index", sidx);
    flock_json_uint(&j, "record_index", ridx);
    flock_json_uint(&j, "payload", pay);
    flock_json_uint(&j, "crc", crc);
    flock_json_object_end(&j);
    flock_json_object_end(&j);
    flock_json_finish(&j);
}

int flock_cmd_info(int argc, char **argv)
{
    static const struct option opts[] = {
        {"json", no_argument, NULL, 'j'}, {"help", no_argument, NULL, 'h'}, {NULL, 0, NULL, 0}};
    flock_inspect_file_t f;
    int json = 0, c, rc;

    optind = 0;
    opterr = 0;
    while ((c = getopt_long(argc, argv, ":h", opts, NULL)) != -1) {
        switch (c) {
        case 'j': json = 1; break;
        case 'h': usage(stdout); return FLOCK_EXIT_OK;
        default: return flock_inspect_bad_option("info", c, argv);
        }
    }
    if (argc - optind != 1) {
        flock_inspect_error("info", "expected one FILE (see 'flock-inspect info --help')");
        return FLOCK_EXIT_USAGE;
    }
    rc = flock_inspect_load(&f, argv[optind]);
    if (rc != FLOCK_EXIT_OK) {
        return rc;
    }
    if (json) {
        print_json(&f);
    } else {
        print_text(&f);
    }
    flock_inspect_unload(&f);
    return FLOCK_EXIT_OK;
}
