/*
 * table_codec2.h - codec 2 of the policy table (docs/table-format.md, "Codec 2"):
 * the static context model shared by the C reader (runtime/src/table_codec2.c)
 * and the C++ writer (generator/src/table_codec2.cpp, in the table writer library
 * flock::table_writer). Internal: not installed, not part of the API; the
 * reader's operations are declared in table_codec.h.
 *
 * A slice is coded row by row in groups of rows; each group is one stream of a
 * binary range coder (LZMA style: 32-bit range, 12-bit probabilities of a 0)
 * and decodes on its own, so a lookup decodes one group of one record. Every
 * decision has a context below with a fixed probability (the model is part of
 * the codec, not of the file). The first row of a group is coded as runs with
 * explicit lengths; every later row is a copy of the row above (one decision)
 * or follows the row above edge by edge, as the 2-D (READ) coding of fax
 * group 4: each run of the current row ends near b1, the next change of the
 * row above to a value other than the run's; "vertical" codes the distance
 * (0, +-1, +-2), "pass" skips a pair of changes of the row above that the
 * current row does not have, "horizontal" codes the run length explicitly.
 */
#ifndef FLOCK_TABLE_CODEC2_H
#define FLOCK_TABLE_CODEC2_H

#include <stdint.h>

#include "flock/table.h"
#include "flock/table_format.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Decision contexts. The meaning of a decision's 1 is given after each. */
enum {
    C2_COPY = 0,        /* +0/+1 (row above not a copy / a copy): the row equals the row above */
    C2_NR_FIRST = 2,    /* group's first row: its first value is action 0; then (+1): is +1 */
    C2_NR_END = 4,      /* group's first row: the run reaches the end of the row */
    C2_NR_NEXT = 5,     /* group's first row: the next run's value is (v + 1) mod 3 */
    C2_NR_LEN = 6,      /* +0..7: group's first row, run length - 1, Elias-gamma prefix bit k */
    C2_R_FIRST = 14,    /* row with a row above: first value equals the row above's; then (+1) */
    C2_V0 = 16,         /* +2 m + e (m: previous mode of the row, e: b1 is the row's end): a1 = b1 */
    C2_V1 = 26,         /* +e: |a1 - b1| = 1 */
    C2_V1_SIGN = 28,    /* a1 = b1 + 1 (asked only when b1 is not the row's end) */
    C2_V2 = 29,         /* |a1 - b1| = 2 */
    C2_V2_SIGN = 30,    /* a1 = b1 + 2 (asked only when b1 is not the row's end) */
    C2_PASS = 31,       /* pass: the run goes on past b2 (asked only when b2 is inside the row) */
    C2_H_LEN = 32,      /* +0..7: horizontal mode, run length - 1, Elias-gamma prefix bit k */
    C2_NEW = 40,        /* +0/+1 (vertical 0 / other mode): the next run's value is the predicted one */
    C2_CONTEXTS = 42
};

/* Modes of the previous run of a row (context of C2_V0). */
enum { C2_MODE_START = 0, C2_MODE_V0 = 1, C2_MODE_V = 2, C2_MODE_PASS = 3, C2_MODE_H = 4 };

#define C2_LEN_PREFIX_MAX 8u /* run length - 1 < 256: at most 8 prefix bits */
#define C2_RAW_PROB 2048u    /* suffix bits of a length: probability 1/2 */
#define C2_PROB_ONE 4096u    /* 1 << FLOCK_TBL_C2_PROB_BITS */

/*
 * Probability (in 1/4096) that the decision of each context is 0, measured on the
 * paper policy's distinct slices (table_size_latency --train-codec2) and clamped to
 * [16, 4080]. Changing a value changes the codec: the tables would not decode.
 */
static const uint16_t c2_prob[C2_CONTEXTS] = {
    2996, 1080, 3321, 2045, 3018, 2060, 532, 569, 910, 1127, 1181, 1788, 4080, 2048,
    57, 1383, 3395, 3376, 2668, 285, 2528, 107, 2833, 210, 3114, 1316, 1441, 3902,
    2044, 2412, 2057, 2163, 937, 758, 828, 1060, 1200, 1845, 4080, 2048, 98, 960,
};

#ifdef __cplusplus
}
#endif

#endif /* FLOCK_TABLE_CODEC2_H */
