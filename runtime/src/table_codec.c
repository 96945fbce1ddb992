/* table_codec.c - the one place that chooses a table's codec (table_codec.h). */
#include "table_codec.h"

#include "flock/table_format.h"

int table_codec_known(uint32_t codec)
{
    return codec == FLOCK_TBL_CODEC_ROWRUN || codec == FLOCK_TBL_CODEC_EDGE;
}

uint32_t table_codec_max_n1(uint32_t codec)
{
    return codec == FLOCK_TBL_CODEC_EDGE ? FLOCK_TBL_C2_MAX_N1 : UINT32_MAX;
}

int table_codec_check_record(const flock_table_t *t, const uint8_t *rec, uint32_t rec_bytes)
{
    switch (t->codec) {
    case FLOCK_TBL_CODEC_ROWRUN: return table_rowrun_check_record(t, rec, rec_bytes);
    default: return FLOCK_OK; /* codec 2: table_edge_check_table() */
    }
}

int table_codec_holds_action(const flock_table_t *t, const uint8_t *rec, uint32_t rec_bytes, int action)
{
    switch (t->codec) {
    case FLOCK_TBL_CODEC_ROWRUN: return table_rowrun_holds_action(t, rec, rec_bytes, action);
    default: return 0; /* codec 2: table_edge_check_table() */
    }
}

int table_codec_check_table(uint32_t codec, const uint8_t *p)
{
    switch (codec) {
    case FLOCK_TBL_CODEC_EDGE: return table_edge_check_table(p);
    default: return FLOCK_OK; /* codec 1: every record in table_codec_check_record() */
    }
}

int8_t table_codec_get(const flock_table_t *t, const uint8_t *rec, uint32_t rec_bytes, uint32_t j, uint32_t i)
{
    switch (t->codec) {
    case FLOCK_TBL_CODEC_EDGE: return table_edge_get(t, rec, rec_bytes, j, i);
    default: return table_rowrun_get(t, rec, j, i);
    }
}

int table_codec_group(const flock_table_t *t, const uint8_t *rec, uint32_t rec_bytes, uint32_t j,
                      uint32_t *first_row, uint32_t *end_row, uint32_t *symbols)
{
    switch (t->codec) {
    case FLOCK_TBL_CODEC_EDGE: return table_edge_group(t, rec, rec_bytes, j, first_row, end_row, symbols);
    default: return table_rowrun_group(t, rec, rec_bytes, j, first_row, end_row, symbols);
    }
}

int table_codec_decode_slice(const flock_table_t *t, const uint8_t *rec, uint32_t rec_bytes, int8_t *out)
{
    switch (t->codec) {
    case FLOCK_TBL_CODEC_EDGE: return table_edge_decode_slice(t, rec, rec_bytes, out) == FLOCK_OK;
    default: return 0; /* codec 1: a lookup per state is as fast */
    }
}
