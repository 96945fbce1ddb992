/*
 * cmd_info.c - `flock-inspect info FILE`: what a table is and holds.
 */
#include <getopt.h>
#include <string.h>

#include "flock/policy_fields.h"
#include "inspect.h"
#include "json.h"

static void usage(FILE *out)
{
    fputs("usage: flock-inspect info [--json] FILE\n"
          "\n"
          "Shows a policy table's format version, grid (every axis in metres or degrees),\n"
          "cost (and its slot, in degrees, where it has one) and model parameters, horizon,\n"
          "samples, seed, config hash, leader command model and its hash, sizes (entries,\n"
          "bytes, bits per entry, ratio to 2-bit packing) and checksum state.\n"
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
    inspect_format_value(lo, sizeof lo, inspect_axis_to_human(i, a->first));
    inspect_format_value(hi, sizeof hi, inspect_axis_to_human(i, inspect_axis_value(g, i, a->count - 1u)));
    inspect_format_value(st, sizeof st, inspect_axis_to_human(i, a->step));
    snprintf(buf, size, "%s .. %s %s, step %s %s, %lu values, %s", lo, hi, inspect_axis_unit(i), st,
             inspect_axis_unit(i), (unsigned long)a->count, a->wraps ? "wraps" : "clamps at the ends");
}

/* The header's leader_model by name (docs/model.md "Leader command model"); open() checked it. */
static const char *leader_model_name(uint32_t kind)
{
    switch (kind) {
    case FLOCK_TBL_LEADER_UNIFORM: return "uniform (or a table from before the leader model was recorded)";
    case FLOCK_TBL_LEADER_ONE_ROW: return "one row for every command";
    default: return "per-command rows";
    }
}

static void print_text(const inspect_file_t *f)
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
        printf("  %s %-33s %s\n", inspect_axis_name(i), inspect_axis_meaning(i), line);
    }
    printf("cost          a = %g m, b = %g m, beta = %g 1/m\n", (double)t->cost.a_m, (double)t->cost.b_m,
           (double)t->cost.beta_per_m);
    if (t->cost.slot_width_rad != 0.0f) { /* tables without a slot print as they always did */
        inspect_slot_text(&t->cost, line, sizeof line);
        printf("slot          %s\n", line);
    }
    printf("model         airspeed %g m/s (sigma %g m/s), decision step %g s, gravity %g m/s^2\n",
           t->airspeed_mean_mps, t->airspeed_sigma_mps, t->step_s, t->gravity_mps2);
    printf("solver        horizon K = %lu, samples Np = %lu, seed %llu, config hash 0x%016llx\n",
           (unsigned long)t->horizon_k, (unsigned long)t->samples_np, (unsigned long long)t->seed,
           (unsigned long long)t->config_hash);
    printf("leader        %s, leader model hash 0x%016llx\n", leader_model_name(t->leader_model),
           (unsigned long long)t->leader_model_hash);
    printf("size          %lu entries in %lu slices of %lu (%lu distinct records), %lu bytes\n",
           (unsigned long)t->n_states, (unsigned long)t->slice_count, (unsigned long)t->slice_states,
           (unsigned long)t->record_count, (unsigned long)t->file_bytes);
    printf("              %.4f bits per entry; %.4f x the 2-bit packing (%.0f bytes)\n",
           8.0 * (double)t->file_bytes / (double)t->n_states, (double)t->file_bytes / packed2, packed2);
    printf("layout        header %lu B, slice index %lu B, record index %lu B, payload %lu B, CRC %lu B\n",
           (unsigned long)hdr, (unsigned long)sidx, (unsigned long)ridx, (unsigned long)pay,
           (unsigned long)crc);
}

/* "params": every field the table carries (flock/policy_meta.h); numbers, X64 fields as hex strings. */
static void print_json_params(json_t *j, const flock_table_t *t)
{
    flock_policy_meta_t m;
    char hex[32];
    size_t k;
    flock_pf_meta_from_table(&m, t);
    json_object_begin(j, "params");
    for (k = 0; k < flock_pf_field_count; k++) {
        const flock_pf_field_t *f = &flock_pf_fields[k];
        if (!f->in_table) {
            continue;
        }
        if (flock_pf_field_is_real(f)) {
            json_number(j, f->name, flock_pf_field_real(f, &m));
        } else if (f->type == FLOCK_PF_X64) {
            flock_pf_field_format(f, &m, hex, sizeof hex);
            json_string(j, f->name, hex);
        } else {
            json_uint(j, f->name, flock_pf_field_uint(f, &m));
        }
    }
    json_object_end(j);
}

static void print_json(const inspect_file_t *f)
{
    const flock_table_t *t = &f->table;
    uint32_t hdr = 0, sidx = 0, ridx = 0, pay = 0, crc = 0;
    char hex[32];
    json_t j;
    int i;

    flock_table_layout(t, &hdr, &sidx, &ridx, &pay, &crc);
    json_init(&j, stdout);
    json_object_begin(&j, NULL);
    json_string(&j, "file", f->path);
    json_uint(&j, "file_size_bytes", f->size);
    json_uint(&j, "format_version", t->format_version);
    json_uint(&j, "codec", t->codec);
    json_uint(&j, "checkpoint_rows", t->codec_words.word[0]); /* codec 2: the decision budget */
    json_object_begin(&j, "checksum");
    json_string(&j, "algorithm", "crc32");
    snprintf(hex, sizeof hex, "0x%08lx", (unsigned long)t->crc32);
    json_string(&j, "stored", hex);
    json_bool(&j, "ok", 1);
    json_object_end(&j);
    json_uint(&j, "trailing_bytes", f->size > t->file_bytes ? f->size - t->file_bytes : 0u);
    json_array_begin(&j, "axes");
    for (i = 0; i < FLOCK_DIMS; i++) {
        const flock_axis_t *a = &t->grid.axis[i];
        json_object_begin(&j, NULL);
        json_string(&j, "name", inspect_axis_name(i));
        json_string(&j, "meaning", inspect_axis_meaning(i));
        json_string(&j, "unit", inspect_axis_unit(i));
        json_number(&j, "first", inspect_axis_to_human(i, a->first));
        json_number(&j, "last", inspect_axis_to_human(i, inspect_axis_value(&t->grid, i, a->count - 1u)));
        json_number(&j, "step", inspect_axis_to_human(i, a->step));
        json_uint(&j, "count", a->count);
        json_bool(&j, "wraps", a->wraps != 0);
        json_number(&j, "first_si", (double)a->first);
        json_number(&j, "step_si", (double)a->step);
        json_object_end(&j);
    }
    json_array_end(&j);
    print_json_params(&j, t);
    json_object_begin(&j, "size");
    json_uint(&j, "entries", t->n_states);
    json_uint(&j, "slices", t->slice_count);
    json_uint(&j, "slice_states", t->slice_states);
    json_uint(&j, "records", t->record_count);
    json_uint(&j, "table_bytes", t->file_bytes);
    json_number(&j, "bits_per_entry", 8.0 * (double)t->file_bytes / (double)t->n_states);
    json_number(&j, "ratio_to_2bit", (double)t->file_bytes / ((double)t->n_states / 4.0));
    json_object_end(&j);
    json_object_begin(&j, "layout_bytes");
    json_uint(&j, "header", hdr);
    json_uint(&j, "slice_index", sidx);
    json_uint(&j, "record_index", ridx);
    json_uint(&j, "payload", pay);
    json_uint(&j, "crc", crc);
    json_object_end(&j);
    json_object_end(&j);
    json_finish(&j);
}

int cmd_info(int argc, char **argv)
{
    static const struct option opts[] = {
        {"json", no_argument, NULL, 'j'}, {"help", no_argument, NULL, 'h'}, {NULL, 0, NULL, 0}};
    inspect_file_t f;
    int json = 0, c, rc;

    optind = 0;
    opterr = 0;
    while ((c = getopt_long(argc, argv, ":h", opts, NULL)) != -1) {
        switch (c) {
        case 'j': json = 1; break;
        case 'h': usage(stdout); return HOST_EXIT_OK;
        default: return inspect_bad_option("info", c, argv);
        }
    }
    if (argc - optind != 1) {
        inspect_error("info", "expected one FILE (see 'flock-inspect info --help')");
        return HOST_EXIT_USAGE;
    }
    rc = inspect_load(&f, argv[optind]);
    if (rc != HOST_EXIT_OK) {
        return rc;
    }
    if (json) {
        print_json(&f);
    } else {
        print_text(&f);
    }
    inspect_unload(&f);
    return HOST_EXIT_OK;
}
