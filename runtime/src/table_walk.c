/*
 * table_walk.c - walks over a whole table or block, for tools (flock/table.h): the
 * costliest lookup (flock_table_worst_lookup), a whole block at once
 * (flock_table_block_decode).
 */
#include "flock/table.h"
#include "flock/table_format.h"
#include "table_codec2.h"

static uint32_t rd_le(const uint8_t *p, uint32_t width)
{
    uint32_t v = 0u;
    uint32_t k;
    for (k = width; k-- > 0u;) {
        v = (v << 8) | p[k];
    }
    return v;
}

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
        const uint32_t o = rd_le(table->base + table->record_index_offset + 4u * u, 4u);
        const uint32_t len = rd_le(table->base + table->record_index_offset + 4u * (u + 1u), 4u) - o;
        const uint8_t *r = table->base + table->payload_offset + o;
        uint32_t first = 0u, end = 0u, cost = 0u;
        while (end < n2) {
            if (table->codec == FLOCK_TBL_CODEC_EDGE) {
                (void)flock_c2_group_cost(table, r, len, end, &first, &end, &cost);
            } else { /* codec 1: the tokens (bytes) of checkpoint group end / R */
                const uint32_t rr = table->checkpoint_rows;
                const uint32_t nck = (n2 - 1u) / rr;
                const uint32_t c = end / rr;
                const uint32_t code_len = len - nck * table->ckpt_bytes;
                const uint32_t a = c > 0u ? rd_le(r + (c - 1u) * table->ckpt_bytes, table->ckpt_bytes) : 0u;
                const uint32_t b = c < nck ? rd_le(r + c * table->ckpt_bytes, table->ckpt_bytes) : code_len;
                cost = b - a;
                end = (c + 1u) * rr < n2 ? (c + 1u) * rr : n2;
            }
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
    if (table->codec == FLOCK_TBL_CODEC_EDGE) {
        return flock_c2_decode_slice(table, table->base + off, bytes, out);
    }
    for (k = 0u; k < n; ++k) {
        (void)flock_table_action(table, first + k, &out[k]);
    }
    return FLOCK_OK;
}
