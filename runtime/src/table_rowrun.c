/*
 * table_rowrun.c - codec 1 of the policy table reader (FLOCK_TBL_CODEC_ROWRUN,
 * docs/table-format.md): a record is its checkpoints (the code offset of every R-th
 * row) and the rows as byte tokens - runs of one action, or a copy of the row above.
 */
#include "flock/table_format.h"
#include "table_bytes.h"
#include "table_codec.h"

/*
 * Checks the structure of one record: checkpoints, tokens, row sums, copies.
 * Returns FLOCK_OK or FLOCK_EPAYLOAD.
 */
int table_rowrun_check_record(const flock_table_t *t, const uint8_t *rec, uint32_t rec_bytes)
{
    const uint32_t n1 = t->grid.axis[FLOCK_Z1].count;
    const uint32_t n2 = t->grid.axis[FLOCK_Z2].count;
    const uint32_t r = t->codec_words.rowrun.checkpoint_rows;
    const uint32_t nck = (n2 - 1u) / r;
    const uint64_t head = (uint64_t)nck * t->codec_words.rowrun.checkpoint_bytes;
    const uint8_t *code;
    uint32_t code_len;
    uint32_t pos = 0u;
    uint32_t row = 0u;
    if ((uint64_t)rec_bytes < head + 1u) {
        return FLOCK_EPAYLOAD;
    }
    code = rec + head;
    code_len = rec_bytes - (uint32_t)head;
    while (row < n2) {
        uint32_t b;
        uint32_t len;
        if (pos >= code_len) {
            return FLOCK_EPAYLOAD;
        }
        if (row > 0u && row % r == 0u && tbl_rd_width(rec, t->codec_words.rowrun.checkpoint_bytes, row / r - 1u) != pos) {
            return FLOCK_EPAYLOAD;
        }
        b = code[pos];
        len = b & FLOCK_TBL_TOKEN_LEN_MASK;
        if ((b >> FLOCK_TBL_TOKEN_KIND_SHIFT) == FLOCK_TBL_KIND_COPY) {
            const uint32_t in_group = row % r;
            if (row == 0u || len == 0u || in_group == 0u || in_group + len > r || len > n2 - row) {
                return FLOCK_EPAYLOAD;
            }
            ++pos;
            row += len;
            continue;
        }
        {
            uint32_t sum = 0u;
            while (sum < n1) {
                if (pos >= code_len) {
                    return FLOCK_EPAYLOAD;
                }
                b = code[pos++];
                if ((b >> FLOCK_TBL_TOKEN_KIND_SHIFT) == FLOCK_TBL_KIND_COPY) {
                    return FLOCK_EPAYLOAD;
                }
                len = b & FLOCK_TBL_TOKEN_LEN_MASK;
                if (len == 0u) {
                    len = n1 - sum;
                }
                if (len > n1 - sum) {
                    return FLOCK_EPAYLOAD;
                }
                sum += len;
            }
        }
        ++row;
    }
    return pos == code_len ? FLOCK_OK : FLOCK_EPAYLOAD;
}

/* 1 if the (validated) record holds a run of action (kind action + 1). */
int table_rowrun_holds_action(const flock_table_t *t, const uint8_t *rec, uint32_t rec_bytes, int action)
{
    const uint32_t kind = (uint32_t)(action + 1);
    const uint32_t nck = (t->grid.axis[FLOCK_Z2].count - 1u) / t->codec_words.rowrun.checkpoint_rows;
    uint32_t i;
    for (i = nck * t->codec_words.rowrun.checkpoint_bytes; i < rec_bytes; ++i) {
        if ((uint32_t)(rec[i] >> FLOCK_TBL_TOKEN_KIND_SHIFT) == kind) {
            return 1;
        }
    }
    return 0;
}

int8_t table_rowrun_get(const flock_table_t *t, const uint8_t *rec, uint32_t j, uint32_t i)
{
    const uint32_t n1 = t->grid.axis[FLOCK_Z1].count;
    const uint32_t r = t->codec_words.rowrun.checkpoint_rows;
    const uint32_t nck = (t->grid.axis[FLOCK_Z2].count - 1u) / r;
    const uint8_t *code = rec + nck * t->codec_words.rowrun.checkpoint_bytes;
    const uint32_t c = j / r;
    uint32_t pos = c ? tbl_rd_width(rec, t->codec_words.rowrun.checkpoint_bytes, c - 1u) : 0u;
    uint32_t row = c * r;
    uint32_t lit = pos;
    uint32_t sum;
    while (row < j) {
        uint32_t b = code[pos];
        if (b >= (FLOCK_TBL_KIND_COPY << FLOCK_TBL_TOKEN_KIND_SHIFT)) {
            const uint32_t len = b & FLOCK_TBL_TOKEN_LEN_MASK;
            if (j < row + len) {
                break; /* row j is a copy of the literal row at lit */
            }
            row += len;
            ++pos;
        } else {
            /* Skip a literal row: its runs add up to n1; a "rest of the row" run (len 0) ends it. */
            lit = pos;
            sum = 0u;
            for (;;) {
                const uint32_t len = code[pos++] & FLOCK_TBL_TOKEN_LEN_MASK;
                sum += len;
                if (len == 0u || sum >= n1) {
                    break;
                }
            }
            ++row;
        }
    }
    if (row == j && code[pos] < (FLOCK_TBL_KIND_COPY << FLOCK_TBL_TOKEN_KIND_SHIFT)) {
        lit = pos;
    }
    sum = 0u;
    for (;;) {
        const uint32_t b = code[lit++];
        const uint32_t len = b & FLOCK_TBL_TOKEN_LEN_MASK;
        sum += len ? len : n1 - sum;
        if (i < sum) {
            return (int8_t)((int)(b >> FLOCK_TBL_TOKEN_KIND_SHIFT) - 1);
        }
    }
}

int table_rowrun_group(const flock_table_t *t, const uint8_t *rec, uint32_t rec_bytes, uint32_t j,
                       uint32_t *first_row, uint32_t *end_row, uint32_t *symbols)
{
    /* the checkpoint group of row j: its tokens (bytes) are what a lookup of its last row reads */
    const uint32_t n2 = t->grid.axis[FLOCK_Z2].count;
    const uint32_t rr = t->codec_words.rowrun.checkpoint_rows;
    const uint32_t cb = t->codec_words.rowrun.checkpoint_bytes;
    const uint32_t nck = (n2 - 1u) / rr;
    const uint32_t c = j / rr;
    const uint32_t code_len = rec_bytes - nck * cb;
    const uint32_t a = c > 0u ? tbl_rd_width(rec, cb, c - 1u) : 0u;
    const uint32_t b = c < nck ? tbl_rd_width(rec, cb, c) : code_len;
    *symbols = b - a;
    *first_row = c * rr;
    *end_row = (c + 1u) * rr < n2 ? (c + 1u) * rr : n2;
    return FLOCK_OK;
}
