/*
 * table.h - the flock policy table reader: open a table in place, look up the
 * optimal action of a grid state, and run the follower's full decision path.
 *
 * A policy table is the generator's F_0 (one action in {-1, 0, +1} per grid
 * state, an offset on the roll-command axis relative to the follower's
 * quantized roll) in a compact, lossless, checksummed binary form with random
 * access (docs/table-format.md; constants in flock/table_format.h). The
 * table also carries its grid, cost and model parameters, Np, K, the seed and
 * a hash of the generating config; the runtime never assumes the paper grid.
 *
 * Memory: the table's bytes stay where the caller keeps them (flash, a mapped
 * file, a buffer); flock_table_t holds the decoded header and pointers into
 * them, so the buffer must outlive the table object and not change. Nothing
 * is allocated (no heap, no static state). sizeof(flock_table_t) is 256
 * bytes on the Cortex-M4F (256 on x86-64), sizeof(flock_decision_t) 72; both
 * can live on the stack or in .bss.
 *
 * Threads: flock_table_open() fills the object; afterwards every function
 * only reads it and the buffer, so any number of threads may look up in one
 * table at once.
 *
 * Trust: the bytes are untrusted. flock_table_open() checks the magic, the
 * version, every size, the CRC-32, every header field, every index offset
 * and the structure of every record (each decodes to exactly n1 * n2 valid
 * actions, every action keeps the roll command on its axis) once, so that no
 * later lookup can read outside the table or return anything but -1, 0, +1.
 *
 * Cost (measured figures in docs/RESULTS.md, "Policy table"; "a PC" is its 2-core
 * x86-64 Xeon; stack = deepest call chain on the Cortex-M4F from
 * scripts/arm-size.sh, libm calls excluded):
 *   open     one pass over the table (CRC-32 + structure of every record),
 *            O(file bytes): about 7 ms for the 1.0 MB paper table on a PC; stack 464 B
 *            (either codec: the header check's chain; codec 2's records are checked
 *            after that frame is gone).
 *   lookup   two index reads, at most one checkpoint, then the tokens of at most
 *            checkpoint_rows rows of one record (8 by default: tens of byte
 *            reads, 50-70 ns on a PC for the paper table); stack 92 B.
 *   decide   relative state (one sinf/cosf), quantize, cost (one sqrtf), lookup;
 *            about 225 ns median on a PC for the paper table.
 * Codec 2 (edge model + range coder, docs/table-format.md "Codec 2"; about 0.43x
 * the size): a lookup decodes one group of rows, at most B = codec_words.edge.decision_budget
 * binary decisions (128 for the paper table: at most 10,174 Cortex-M4
 * instructions, 61-91 us at 168 MHz: docs/RESULTS.md); its decoder keeps one
 * 64-byte row and the coder (100 B) on the stack: lookup 372 B, decide 460 B,
 * the deepest call chain of the runtime after open's 464 B (limit 512 B).
 *
 * Example:
 *   flock_table_t table;
 *   int st = flock_table_open(&table, bytes, size);
 *   if (st != FLOCK_OK) { fprintf(stderr, "%s\n", flock_strerror(st)); return st; }
 *   flock_decision_t d;
 *   st = flock_table_decide(&table, &leader, &follower, prev_cmd_rad, &d);
 *   if (st >= 0) { send_roll_command(d.roll_cmd_rad); prev_cmd_rad = d.roll_cmd_rad; }
 */
#ifndef FLOCK_TABLE_H
#define FLOCK_TABLE_H

#include <stddef.h>
#include <stdint.h>

#include "flock/flock.h"
#include "flock/model.h"

#ifdef __cplusplus
extern "C" {
#endif

/*
 * An opened table. Filled by flock_table_open(), read-only afterwards. The
 * fields are public for inspection (they are the decoded header); do not
 * change them.
 */
typedef struct flock_table {
    uint32_t open_tag;              /* set by a successful open, checked by every call */
    uint32_t format_version;        /* FLOCK_TBL_FORMAT_VERSION */
    uint32_t codec;                 /* FLOCK_TBL_CODEC_ROWRUN (1) or FLOCK_TBL_CODEC_EDGE (2) */
    uint32_t file_bytes;            /* size of the table, including the CRC */
    uint32_t crc32;                 /* the table's CRC-32 (its last four bytes) */
    flock_grid_t grid;              /* the state grid (validated) */
    flock_cost_params_t cost;       /* cost parameters a, b, beta (validated) */
    uint32_t horizon_k;             /* DP horizon K, >= 1 */
    uint32_t samples_np;            /* samples per transition Np, >= 1 */
    uint64_t seed;                  /* generator seed */
    uint64_t config_hash;           /* FNV-1a 64 of the generating config */
    uint64_t leader_model_hash;     /* FNV-1a 64 of the leader's probabilities, 0: uniform */
    double airspeed_mean_mps;       /* model: mean airspeed, m/s */
    double airspeed_sigma_mps;      /* model: airspeed standard deviation, m/s */
    double step_s;                  /* model: decision period, s */
    double gravity_mps2;            /* model: gravity, m/s^2 */
    uint32_t leader_model;          /* FLOCK_TBL_LEADER_*: 0 uniform, 1 one row, 2 per-command rows */
    uint32_t n_states;              /* number of grid points = flat index bound */
    uint32_t slice_states;          /* n1 * n2, states per (z1, z2) slice */
    uint32_t slice_count;           /* n3 * n4 * n5 * n6 */
    uint32_t record_count;          /* distinct slice records */
    /* The two header words whose meaning is the codec's (docs/table-format.md): */
    union flock_table_codec_words {
        uint32_t word[2];           /* as stored at FLOCK_TBL_OFF_CODEC_WORD0 and _WORD1 */
        struct {
            uint32_t checkpoint_rows;  /* R: rows between checkpoints in a record, 1..65535 */
            uint32_t checkpoint_bytes; /* bytes per checkpoint offset, 2 or 4 */
        } rowrun;                   /* codec 1, FLOCK_TBL_CODEC_ROWRUN */
        struct {
            uint32_t decision_budget;  /* B: the most binary decisions any lookup decodes */
            uint32_t offset_bytes;     /* bytes per group offset in a record, 2 or 4 */
        } edge;                     /* codec 2, FLOCK_TBL_CODEC_EDGE */
    } codec_words;
    uint32_t id_bytes;              /* 2 or 4 */
    uint32_t slice_index_offset;    /* byte offsets from the start of the table */
    uint32_t record_index_offset;
    uint32_t payload_offset;
    uint32_t payload_bytes;
    const uint8_t *base;            /* the table's first byte (the caller's buffer) */
} flock_table_t;

/* The result of flock_table_decide(), with everything needed to audit it. */
typedef struct flock_decision {
    float roll_cmd_rad;     /* the roll command to send, rad, rate-limited */
    float z[FLOCK_DIMS];    /* relative state (model.h), SI */
    uint32_t idx[FLOCK_DIMS]; /* q(z): grid indices */
    uint32_t flat;          /* flat index of q(z) */
    int8_t action;          /* table entry: offset -1/0/+1 on the command axis from idx[3] */
    uint32_t clamped_mask;  /* bit i set: axis i was clamped at the grid edge */
    float cost_g;           /* g(z) of the unquantized z with the table's cost params */
    uint32_t rate_limited;  /* 1 if the command was limited to prev_cmd_rad +- one command step */
} flock_decision_t;

/*
 * Opens a table held in data[0, size) in place: validates it fully (see
 * Trust above) and fills *table. size may exceed the table (e.g. a flash
 * partition); bytes past the table's file_bytes are ignored.
 * Returns:
 *   FLOCK_OK        the table is valid; *table is filled.
 *   FLOCK_EINVAL    table or data NULL.
 *   FLOCK_ETRUNC    size is smaller than the header or than file_bytes.
 *   FLOCK_EMAGIC    the first 8 bytes are not the flock table magic.
 *   FLOCK_EVERSION  format version other than FLOCK_TBL_FORMAT_VERSION.
 *   FLOCK_ECRC      CRC-32 mismatch (checked before any field below).
 *   FLOCK_EHEADER   header size, codec, flags, reserved bytes, counts, widths
 *                   or checkpoint spacing out of range or inconsistent.
 *   FLOCK_EGRID     the grid in the header is invalid (flock_grid_validate()).
 *   FLOCK_EPARAM    cost or model parameters invalid (non-finite, a > b,
 *                   leader_model > 2, ...).
 *   FLOCK_EOFFSET   an index offset or id points outside its area.
 *   FLOCK_EPAYLOAD  a record does not decode to exactly n1 * n2 valid actions,
 *                   a checkpoint is wrong, or an action leaves the command axis.
 * On error *table is untouched.
 */
int flock_table_open(flock_table_t *table, const void *data, size_t size);

/*
 * The action at flat index flat (order as in model.h) into *offset (-1, 0
 * or +1). Returns FLOCK_OK, or FLOCK_EINVAL (NULL, table not opened, or
 * flat >= n_states; *offset untouched).
 */
int flock_table_action(const flock_table_t *table, uint32_t flat, int8_t *offset);

/*
 * The action at grid point idx (idx[i] < count of axis i) into *offset.
 * Returns FLOCK_OK or FLOCK_EINVAL (NULL, not opened, idx out of range).
 */
int flock_table_lookup(const flock_table_t *table, const uint32_t idx[FLOCK_DIMS], int8_t *offset);

/*
 * The follower's full decision: z = relative state(leader, follower),
 * q(z), action a = table entry at q(z), command = value of command-axis index
 * idx[3] + a, then rate limited to prev_cmd_rad +- one command step (the
 * grid's axis-4 step, 10 deg on the paper grid; differences within 1e-4 of a
 * step count as equal). prev_cmd_rad is the command sent last time (on the
 * first decision, the follower's current roll_cmd_rad); |prev_cmd_rad| < pi/2.
 * Returns:
 *   FLOCK_OK          *out filled; the state was inside the grid.
 *   FLOCK_CLAMPED     *out filled; some axis was clamped (out->clamped_mask).
 *   FLOCK_EINVAL      NULL argument or table not opened.
 *   FLOCK_ENONFINITE  NaN/inf in an aircraft state or prev_cmd_rad.
 *   FLOCK_ERANGE      a value beyond the limits of model.h, or |prev_cmd_rad| >= pi/2.
 * On error *out is untouched (so the caller keeps its previous command).
 */
int flock_table_decide(const flock_table_t *table, const flock_aircraft_t *leader,
                       const flock_aircraft_t *follower, float prev_cmd_rad, flock_decision_t *out);

/*
 * Introspection (for flock-inspect stats). A "block" is one (z1, z2) slice:
 * block i covers flat indices [i * slice_states, (i + 1) * slice_states).
 * flock_table_block_count(): *count = slice_count.
 * flock_table_block_info(): for block i, *first_flat, *n_states, and the
 * record it decodes from: *offset (bytes from the start of the table) and
 * *bytes (its size, checkpoints included). Blocks with identical contents
 * share one record (same offset); flock_table_block_record() gives its number
 * (0 .. record_count - 1). Any output pointer may be NULL.
 * Return FLOCK_OK or FLOCK_EINVAL (NULL table, not opened, i out of range).
 */
int flock_table_block_count(const flock_table_t *table, uint32_t *count);
int flock_table_block_info(const flock_table_t *table, uint32_t i, uint32_t *first_flat,
                           uint32_t *n_states, uint32_t *offset, uint32_t *bytes);
int flock_table_block_record(const flock_table_t *table, uint32_t i, uint32_t *record);

/*
 * The state whose lookup decodes the most: *symbols gets the count and *flat the
 * state (the last one of the costliest group, in the first slice that uses it).
 * Codec 1: tokens, the longest checkpoint group of rows; codec 2: binary
 * decisions, the group with the most (at most codec_words.edge.decision_budget,
 * the bound B that open checked). Decodes every group once: O(table), for tools, not for flight.
 * Returns FLOCK_OK or FLOCK_EINVAL (NULL argument, table not opened).
 */
int flock_table_worst_lookup(const flock_table_t *table, uint32_t *flat, uint32_t *symbols);

/*
 * The group of rows of block i that row (a z2 index) belongs to: the rows one lookup
 * decodes together, [*first_row, *end_row), and *symbols, what a lookup of the group's
 * last state decodes (codec 1: token bytes, codec 2: binary decisions), the measure of
 * flock_table_worst_lookup(). For tools (benchmarks/cortex-m walks every group with it).
 * Returns FLOCK_OK or FLOCK_EINVAL (NULL, not opened, i or row out of range).
 */
int flock_table_block_group(const flock_table_t *table, uint32_t i, uint32_t row, uint32_t *first_row,
                            uint32_t *end_row, uint32_t *symbols);

/*
 * All slice_states actions of block i into out[0 .. slice_states) (z1 fastest),
 * as flock_table_action() gives them, but codec 2 decodes each group of rows
 * once instead of once per state. Returns FLOCK_OK or FLOCK_EINVAL (NULL, not
 * opened, i out of range).
 */
int flock_table_block_decode(const flock_table_t *table, uint32_t i, int8_t *out);

/*
 * Where the table's bytes go: header, slice index (with padding), record
 * index, payload (records), CRC. They add up to file_bytes. Any pointer may
 * be NULL. Returns FLOCK_OK or FLOCK_EINVAL.
 */
int flock_table_layout(const flock_table_t *table, uint32_t *header_bytes, uint32_t *slice_index_bytes,
                       uint32_t *record_index_bytes, uint32_t *payload_bytes, uint32_t *crc_bytes);

#ifdef __cplusplus
}
#endif

#endif /* FLOCK_TABLE_H */
