/*
 * table_codec.h - the codec interface of the policy table reader (internal: not
 * installed, not part of the API; docs/table-format.md, "Codecs").
 *
 * table.c and table_walk.c read the header and the two indexes; everything inside a
 * record goes through the table_codec_*() functions, and table_codec.c is the one
 * place that chooses a codec by the header's codec field. Each codec implements the
 * same operations: table_rowrun_*() codec 1 (FLOCK_TBL_CODEC_ROWRUN, table_rowrun.c),
 * table_edge_*() codec 2 (FLOCK_TBL_CODEC_EDGE, table_codec2.c). They are plain calls,
 * not function pointers, so that the stack analysis of scripts/arm-size.sh follows
 * every call of the runtime.
 *
 * "rec" is a record's first byte, "rec_bytes" its length; j a row (z2 index), i a
 * column (z1 index) of the record's (z1, z2) slice.
 */
#ifndef FLOCK_TABLE_CODEC_H
#define FLOCK_TABLE_CODEC_H

#include <stdint.h>

#include "flock/table.h"

/* Not exported from a shared libflock. */
#if defined(__GNUC__) || defined(__clang__)
#define TABLE_INTERNAL __attribute__((visibility("hidden")))
#else
#define TABLE_INTERNAL
#endif

/* 1 if this reader decodes codec, else 0. */
TABLE_INTERNAL int table_codec_known(uint32_t codec);

/* The most z1 values a row may have under codec (a known one). */
TABLE_INTERNAL uint32_t table_codec_max_n1(uint32_t codec);

/*
 * At open, for each record of a table whose header is valid: FLOCK_OK, or
 * FLOCK_EPAYLOAD if the record is malformed. A codec that checks its records in
 * table_codec_check_table() returns FLOCK_OK.
 */
TABLE_INTERNAL int table_codec_check_record(const flock_table_t *t, const uint8_t *rec, uint32_t rec_bytes);

/* At open, after check_record: 1 if the record holds action (-1 or +1); 0 also when check_table tells. */
TABLE_INTERNAL int table_codec_holds_action(const flock_table_t *t, const uint8_t *rec, uint32_t rec_bytes,
                                            int action);

/* At open, last, with only the table's bytes p (the header check's frame is gone). FLOCK_OK or FLOCK_EPAYLOAD. */
TABLE_INTERNAL int table_codec_check_table(uint32_t codec, const uint8_t *p);

/* The action at row j, column i of a validated record. */
TABLE_INTERNAL int8_t table_codec_get(const flock_table_t *t, const uint8_t *rec, uint32_t rec_bytes, uint32_t j,
                                      uint32_t i);

/*
 * The group of rows that row j belongs to - the rows a lookup decodes together - as
 * [*first_row, *end_row), and *symbols, the symbols a lookup of its last state decodes
 * (codec 1: token bytes, codec 2: binary decisions). FLOCK_OK.
 */
TABLE_INTERNAL int table_codec_group(const flock_table_t *t, const uint8_t *rec, uint32_t rec_bytes, uint32_t j,
                                     uint32_t *first_row, uint32_t *end_row, uint32_t *symbols);

/*
 * All n1 * n2 actions of a validated record into out (z1 fastest): returns 1, or 0
 * (out untouched) when the codec has no faster way than one table_codec_get() per state.
 */
TABLE_INTERNAL int table_codec_decode_slice(const flock_table_t *t, const uint8_t *rec, uint32_t rec_bytes,
                                            int8_t *out);

/* Codec 1, row runs with checkpoints (table_rowrun.c). */
TABLE_INTERNAL int table_rowrun_check_record(const flock_table_t *t, const uint8_t *rec, uint32_t rec_bytes);
TABLE_INTERNAL int table_rowrun_holds_action(const flock_table_t *t, const uint8_t *rec, uint32_t rec_bytes,
                                             int action);
TABLE_INTERNAL int8_t table_rowrun_get(const flock_table_t *t, const uint8_t *rec, uint32_t j, uint32_t i);
TABLE_INTERNAL int table_rowrun_group(const flock_table_t *t, const uint8_t *rec, uint32_t rec_bytes, uint32_t j,
                                      uint32_t *first_row, uint32_t *end_row, uint32_t *symbols);

/* Codec 2, edge-following context model and range coder (table_codec2.c, table_codec2.h). */
TABLE_INTERNAL int table_edge_check_table(const uint8_t *p);
TABLE_INTERNAL int8_t table_edge_get(const flock_table_t *t, const uint8_t *rec, uint32_t rec_bytes, uint32_t j,
                                     uint32_t i);
TABLE_INTERNAL int table_edge_group(const flock_table_t *t, const uint8_t *rec, uint32_t rec_bytes, uint32_t j,
                                    uint32_t *first_row, uint32_t *end_row, uint32_t *decisions);
TABLE_INTERNAL int table_edge_decode_slice(const flock_table_t *t, const uint8_t *rec, uint32_t rec_bytes,
                                           int8_t *out);

#endif /* FLOCK_TABLE_CODEC_H */
