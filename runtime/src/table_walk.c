/*
 * table_walk.c - walks over a whole table or block, for tools (flock/table.h): the
 * costliest lookup (flock_table_worst_lookup), a whole block at once
 * (flock_table_block_decode).
 */
#include "flock/table.h"
#include "flock/table_format.h"
#include "table_bytes.h"
#include "table_codec.h"

int flock_table_worst_lookup(const flock_table_t *table, uint32_t *flat, uint32_t *symbols)
{
    const uint32_t n1 = table != NULL ? table->grid.axis[FLOCK_Z1].count : 0u;
    const uint32_t n2 = table != NULL ? table->grid.axis[FLOCK_Z2].count : 0u;
    uint32_t best = 0u, best_rec = 0u, best_row = 0u;
    uint32_t u, s, rec;
    if (flat == NULL || symbols == NULL || flock_table_block_record(table, 0u, &rec) != FLOCK_OK) {
        return FLOCK_EINVAL;
    }
    for (u = 0u; u < table->record_count; ++u) {
        const uint32_t o = tbl_rd32(table->base + table->record_index_offset + 4u * u);
        const uint32_t len = tbl_rd32(table->base + table->record_index_offset + 4u * (u + 1u)) - o;
        const uint8_t *r = table->base + table->payload_offset + o;
        uint32_t first = 0u, end = 0u, cost = 0u;
        while (end < n2) {
            (void)table_codec_group(table, r, len, end, &first, &end, &cost);
            if (cost > best) {
                best = cost;
                best_rec = u;
                best_row = end - 1u;
            }
        }
    }
    for (s = 0u; s < table->slice_count; ++s) {
        (void)flock_table_block_record(table, s, &rec);
        if (rec == best_rec) {
            break;
        }
    }
    *flat = s * table->slice_states + best_row * n1 + (n1 - 1u);
    *symbols = best;
    return FLOCK_OK;
}

int flock_table_block_decode(const flock_table_t *table, uint32_t i, int8_t *out)
{
    uint32_t first, n, off, bytes, k;
    int st;
    if (out == NULL) {
        return FLOCK_EINVAL;
    }
    st = flock_table_block_info(table, i, &first, &n, &off, &bytes);
    if (st != FLOCK_OK) {
        return st;
    }
    if (table_codec_decode_slice(table, table->base + off, bytes, out)) {
        return FLOCK_OK;
    }
    for (k = 0u; k < n; ++k) {
        (void)flock_table_action(table, first + k, &out[k]);
    }
    return FLOCK_OK;
}

int flock_table_block_group(const flock_table_t *table, uint32_t i, uint32_t row, uint32_t *first_row,
                            uint32_t *end_row, uint32_t *symbols)
{
    uint32_t off, bytes;
    if (first_row == NULL || end_row == NULL || symbols == NULL ||
        flock_table_block_info(table, i, NULL, NULL, &off, &bytes) != FLOCK_OK ||
        row >= table->grid.axis[FLOCK_Z2].count) {
        return FLOCK_EINVAL;
    }
    return table_codec_group(table, table->base + off, bytes, row, first_row, end_row, symbols);
}
