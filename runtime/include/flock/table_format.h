/*
 * table_format.h - constants of the flock policy table format, version 1.
 *
 * Shared, unchanged, by the C reader (runtime/src/table.c) and the C++
 * writer (generator/src/table_writer.cpp). docs/table-format.md is the
 * written specification; this header is its machine-readable half.
 *
 * File layout (all integers and floats little-endian, IEEE 754):
 *
 *   [0, 256)                      header (fields below, FLOCK_TBL_OFF_*)
 *   [slice_index_offset, ...)     slice index: slice_count ids, id_bytes each,
 *                                 zero-padded to a multiple of 4 bytes
 *   [record_index_offset, ...)    record index: record_count + 1 uint32
 *                                 offsets into the payload, non-decreasing,
 *                                 first 0, last payload_bytes
 *   [payload_offset, ...)         payload: record_count slice records
 *   [file_bytes - 4, file_bytes)  CRC-32 (IEEE 802.3, as zlib's crc32())
 *                                 of bytes [0, file_bytes - 4)
 *
 * A "slice" is one (z1, z2) plane of the grid: n1 * n2 consecutive flat
 * indices. Slice s (s = i3 + n3 * (i4 + n4 * (i5 + n5 * i6))) is decoded from
 * record slice_index[s]; identical slices share one record.
 *
 * A record (codec FLOCK_TBL_CODEC_ROWRUN) holds the slice's n2 rows (one row
 * = n1 values along z1):
 *   checkpoints: ceil(n2 / R) - 1 offsets (ckpt_bytes each) of rows R, 2R, ...
 *                relative to the start of the code; those rows start with a
 *                literal run (never inside a copy);
 *   code:        a byte stream, one byte per token, b = (kind << 6) | len:
 *     kind 0, 1, 2  run of action kind - 1 (-1, 0, +1); len 1..63 values, or
 *                   len 0 = the rest of the current row (at least one value);
 *     kind 3        copy: the next len (1..63) rows equal the row before
 *                   them; only at a row start, never for row 0, never
 *                   covering a checkpoint row.
 *   A row ends when its runs add up to n1 exactly.
 */
#ifndef FLOCK_TABLE_FORMAT_H
#define FLOCK_TABLE_FORMAT_H

/* Magic number: PNG-style, catches text-mode transfers and truncation to 7 bits. */
#define FLOCK_TBL_MAGIC_0 0x89u
#define FLOCK_TBL_MAGIC_1 0x46u /* 'F' */
#define FLOCK_TBL_MAGIC_2 0x4Cu /* 'L' */
#define FLOCK_TBL_MAGIC_3 0x4Bu /* 'K' */
#define FLOCK_TBL_MAGIC_4 0x0Du /* '\r' */
#define FLOCK_TBL_MAGIC_5 0x0Au /* '\n' */
#define FLOCK_TBL_MAGIC_6 0x1Au /* ^Z */
#define FLOCK_TBL_MAGIC_7 0x0Au /* '\n' */
#define FLOCK_TBL_MAGIC_BYTES 8u

#define FLOCK_TBL_FORMAT_VERSION 1u
#define FLOCK_TBL_HEADER_BYTES 256u
#define FLOCK_TBL_CRC_BYTES 4u

/* Codecs (header field codec). */
#define FLOCK_TBL_CODEC_ROWRUN 1u
#define FLOCK_TBL_CODEC_EDGE 2u /* codec 2: edge-following context model + range coder */

/*
 * Header field offsets (bytes from the start of the file) and types. The
 * parameter fields (a_m .. config_hash), their limits and their order are
 * listed once in flock/policy_meta.h.
 */
#define FLOCK_TBL_OFF_MAGIC 0u                 /* uint8[8] */
#define FLOCK_TBL_OFF_FORMAT_VERSION 8u        /* uint32 = FLOCK_TBL_FORMAT_VERSION */
#define FLOCK_TBL_OFF_HEADER_BYTES 12u         /* uint32 = FLOCK_TBL_HEADER_BYTES */
#define FLOCK_TBL_OFF_FILE_BYTES 16u           /* uint32, whole table including the CRC */
#define FLOCK_TBL_OFF_CODEC 20u                /* uint32, FLOCK_TBL_CODEC_ROWRUN or _EDGE */
#define FLOCK_TBL_OFF_FLAGS 24u                /* uint32, must be 0 */
/* Two words whose meaning is the codec's; both codecs allow 1..65535 and 2 or 4. */
#define FLOCK_TBL_OFF_CODEC_WORD0 28u          /* uint32, 1..FLOCK_TBL_MAX_CHECKPOINT_ROWS */
#define FLOCK_TBL_OFF_CODEC_WORD1 32u          /* uint32, 2 or 4 */
#define FLOCK_TBL_OFF_CHECKPOINT_ROWS 28u      /* codec 1: R, rows between checkpoints */
#define FLOCK_TBL_OFF_CKPT_BYTES 32u           /* codec 1: bytes per checkpoint offset */
#define FLOCK_TBL_OFF_C2_DECISION_BUDGET 28u   /* codec 2: B, the most decisions a lookup decodes */
#define FLOCK_TBL_OFF_C2_OFFSET_BYTES 32u      /* codec 2: bytes per group offset */
#define FLOCK_TBL_OFF_ID_BYTES 36u             /* uint32, 2 or 4 */
#define FLOCK_TBL_OFF_SLICE_COUNT 40u          /* uint32 = n3 * n4 * n5 * n6 */
#define FLOCK_TBL_OFF_RECORD_COUNT 44u         /* uint32, 1..slice_count */
#define FLOCK_TBL_OFF_SLICE_INDEX_OFFSET 48u   /* uint32 = 256 */
#define FLOCK_TBL_OFF_RECORD_INDEX_OFFSET 52u  /* uint32 */
#define FLOCK_TBL_OFF_PAYLOAD_OFFSET 56u       /* uint32 */
#define FLOCK_TBL_OFF_PAYLOAD_BYTES 60u        /* uint32 */
#define FLOCK_TBL_OFF_GRID 64u                 /* 6 x {float32 first, float32 step, uint32 count, uint32 wraps} */
#define FLOCK_TBL_GRID_AXIS_BYTES 16u
#define FLOCK_TBL_OFF_A_M 160u                 /* float32 */
#define FLOCK_TBL_OFF_B_M 164u                 /* float32 */
#define FLOCK_TBL_OFF_BETA_PER_M 168u          /* float32 */
#define FLOCK_TBL_OFF_HORIZON_K 172u           /* uint32 */
#define FLOCK_TBL_OFF_AIRSPEED_MEAN_MPS 176u   /* float64 */
#define FLOCK_TBL_OFF_AIRSPEED_SIGMA_MPS 184u  /* float64 */
#define FLOCK_TBL_OFF_STEP_S 192u              /* float64 */
#define FLOCK_TBL_OFF_GRAVITY_MPS2 200u        /* float64 */
#define FLOCK_TBL_OFF_SAMPLES_NP 208u          /* uint32 */
#define FLOCK_TBL_OFF_LEADER_MODEL 212u        /* uint32, 0..FLOCK_TBL_MAX_LEADER_MODEL (docs/model.md) */
#define FLOCK_TBL_OFF_SEED 216u                /* uint64 */
#define FLOCK_TBL_OFF_CONFIG_HASH 224u         /* uint64, FNV-1a 64 of the canonical config */
#define FLOCK_TBL_OFF_SLOT_BEARING_RAD 232u    /* float32, 0 in tables without a slot */
#define FLOCK_TBL_OFF_SLOT_WIDTH_RAD 236u      /* float32, 0: no slot */
#define FLOCK_TBL_OFF_LEADER_MODEL_HASH 240u   /* uint64, FNV-1a 64 of the leader probabilities, 0: uniform */
#define FLOCK_TBL_OFF_RESERVED1 248u           /* uint8[8], must be 0 */
#define FLOCK_TBL_RESERVED1_BYTES 8u

/* Limits of the codec. */
#define FLOCK_TBL_MAX_CHECKPOINT_ROWS 65535u
#define FLOCK_TBL_DEFAULT_CHECKPOINT_ROWS 8u
#define FLOCK_TBL_TOKEN_KIND_SHIFT 6u
#define FLOCK_TBL_TOKEN_LEN_MASK 0x3Fu
#define FLOCK_TBL_TOKEN_MAX_LEN 63u
#define FLOCK_TBL_KIND_COPY 3u

/*
 * Codec 2 (FLOCK_TBL_CODEC_EDGE, docs/table-format.md "Codec 2"). Header word 0
 * (FLOCK_TBL_OFF_C2_DECISION_BUDGET) holds B, the most binary decisions any lookup
 * decodes (every group of rows is checked against it at open); word 1
 * (FLOCK_TBL_OFF_C2_OFFSET_BYTES) the width of a group offset. A record:
 *   byte 0        bits 0-2: the set of actions the slice holds (bit a + 1 for action a),
 *                 bits 3-7: G - 1 for G groups of rows, or 31: G - 1 in the next 2 bytes;
 *   G - 1 rows    where groups 1 .. G-1 start (1 byte each if n2 <= 256, else 2),
 *                 strictly increasing in 1 .. n2 - 1;
 *   G - 1 offsets (offset_bytes each) of groups 1 .. G-1 from the start of the code;
 *   code          G range-coder streams back to back (group 0 at offset 0).
 * Each group decodes its rows with the static model below, from its own first row on.
 */
#define FLOCK_TBL_C2_MAX_N1 256u          /* codec 2 needs n1 <= 256 (one packed row in RAM) */
#define FLOCK_TBL_C2_GROUPS_ESCAPE 31u    /* record byte 0 bits 3-7: count in 2 more bytes */
#define FLOCK_TBL_C2_MASK_BITS 3u
#define FLOCK_TBL_C2_PROB_BITS 12u        /* probabilities of a 0 decision, in 1/4096 */
#define FLOCK_TBL_C2_DEFAULT_BUDGET 128u  /* writer's default target for B */
#define FLOCK_TBL_C2_MAX_BUDGET 65535u

/* Upper limits of model parameters (the limit column of flock/policy_meta.h). */
#define FLOCK_TBL_MAX_AIRSPEED_MPS 200.0
#define FLOCK_TBL_MAX_STEP_S 3600.0
#define FLOCK_TBL_MAX_GRAVITY_MPS2 100.0

/* leader_model: 0 uniform, 1 one row of command_weights for every command, 2 per-command rows. */
#define FLOCK_TBL_LEADER_UNIFORM 0u
#define FLOCK_TBL_LEADER_ONE_ROW 1u
#define FLOCK_TBL_LEADER_ROWS 2u
#define FLOCK_TBL_MAX_LEADER_MODEL 2u

#endif /* FLOCK_TABLE_FORMAT_H */
