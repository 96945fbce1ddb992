/* table.c - policy table reader (see flock/table.h, docs/table-format.md). */
#include "flock/table.h"

#include <string.h>

#include "flock/crc32.h"
#include "flock/policy_meta.h"
#include "flock/table_format.h"
#include "table_bytes.h"
#include "table_codec.h"

#define TABLE_OPEN_TAG 0x464C4B54u /* "FLKT" */

static const uint8_t table_magic[FLOCK_TBL_MAGIC_BYTES] = {
    FLOCK_TBL_MAGIC_0, FLOCK_TBL_MAGIC_1, FLOCK_TBL_MAGIC_2, FLOCK_TBL_MAGIC_3,
    FLOCK_TBL_MAGIC_4, FLOCK_TBL_MAGIC_5, FLOCK_TBL_MAGIC_6, FLOCK_TBL_MAGIC_7,
};

static uint64_t rd64(const uint8_t *p)
{
    return (uint64_t)tbl_rd32(p) | ((uint64_t)tbl_rd32(p + 4) << 32);
}

static float rdf32(const uint8_t *p)
{
    uint32_t u = tbl_rd32(p);
    float f;
    memcpy(&f, &u, sizeof f);
    return f;
}

static double bits_to_double(uint64_t u)
{
    double d;
    memcpy(&d, &u, sizeof d);
    return d;
}

/*
 * Checks a float64 given by its bits against (0 or >0, max] without any
 * double arithmetic (soft-float on the Cortex-M4F): for non-negative IEEE
 * doubles, the bit patterns order like the values.
 */
static int f64_bits_in_range(uint64_t bits, int allow_zero, uint64_t max_bits)
{
    if (bits >> 63) {
        return bits == 0x8000000000000000u && allow_zero; /* -0.0 counts as zero */
    }
    if (bits == 0u) {
        return allow_zero;
    }
    return bits <= max_bits; /* also rejects inf and NaN (larger than any finite max) */
}

/*
 * The header's parameter fields (flock/policy_meta.h): field_<type>_<limit>()
 * reads one and says whether it is within its limit.
 */
static int f64_field(const uint8_t *p, double *out, int allow_zero, double max)
{
    uint64_t max_bits;
    const uint64_t bits = rd64(p);
    memcpy(&max_bits, &max, sizeof max_bits); /* the limit's bits: no double arithmetic */
    *out = bits_to_double(bits);
    return f64_bits_in_range(bits, allow_zero, max_bits);
}

static int field_F32_COST(const uint8_t *p, float *out, double max)
{
    (void)max;
    *out = rdf32(p);
    return 1; /* the five together: flock_cost_params_validate() */
}

static int field_F64_POS(const uint8_t *p, double *out, double max)
{
    return f64_field(p, out, 0, max);
}

static int field_F64_NONNEG(const uint8_t *p, double *out, double max)
{
    return f64_field(p, out, 1, max);
}

static int field_U32_MIN1(const uint8_t *p, uint32_t *out, double max)
{
    (void)max;
    *out = tbl_rd32(p);
    return *out >= 1u;
}

static int field_U32_UPTO(const uint8_t *p, uint32_t *out, double max)
{
    *out = tbl_rd32(p);
    return *out <= (uint32_t)max;
}

static int field_U64_ANY(const uint8_t *p, uint64_t *out, double max)
{
    (void)max;
    *out = rd64(p);
    return 1;
}

static int field_X64_ANY(const uint8_t *p, uint64_t *out, double max)
{
    return field_U64_ANY(p, out, max);
}

/* Reads every parameter field the table header carries. FLOCK_OK or FLOCK_EPARAM. */
static int params_decode(flock_table_t *t, const uint8_t *p)
{
    int ok = 1;
#define DECODE_FIELD_(scope, group, name, type, unit, offset, limit, max, meaning) \
    FLOCK_PM_IF_TABLE(scope, ok &= field_##type##_##limit(p + (offset), &t->FLOCK_PM_MEMBER(group, name), max);)
    FLOCK_POLICY_PARAMS(DECODE_FIELD_)
#undef DECODE_FIELD_
    return ok && flock_cost_params_validate(&t->cost) == FLOCK_OK ? FLOCK_OK : FLOCK_EPARAM;
}

static int header_decode(flock_table_t *t, const uint8_t *p)
{
    uint32_t i;
    int status;
    t->codec = tbl_rd32(p + FLOCK_TBL_OFF_CODEC);
    if (!table_codec_known(t->codec) || tbl_rd32(p + FLOCK_TBL_OFF_FLAGS) != 0u) {
        return FLOCK_EHEADER;
    }
    for (i = 0; i < FLOCK_TBL_RESERVED1_BYTES; ++i) {
        if (p[FLOCK_TBL_OFF_RESERVED1 + i] != 0u) {
            return FLOCK_EHEADER;
        }
    }
    for (i = 0; i < FLOCK_DIMS; ++i) {
        const uint8_t *a = p + FLOCK_TBL_OFF_GRID + i * FLOCK_TBL_GRID_AXIS_BYTES;
        t->grid.axis[i].first = rdf32(a);
        t->grid.axis[i].step = rdf32(a + 4);
        t->grid.axis[i].count = tbl_rd32(a + 8);
        t->grid.axis[i].wraps = tbl_rd32(a + 12);
    }
    status = flock_grid_size(&t->grid, &t->n_states);
    if (status != FLOCK_OK) {
        return FLOCK_EGRID;
    }
    status = params_decode(t, p);
    if (status != FLOCK_OK) {
        return status;
    }

    t->slice_states = t->grid.axis[FLOCK_Z1].count * t->grid.axis[FLOCK_Z2].count;
    t->slice_count = tbl_rd32(p + FLOCK_TBL_OFF_SLICE_COUNT);
    t->record_count = tbl_rd32(p + FLOCK_TBL_OFF_RECORD_COUNT);
    /* the two codec words share their limits: codec 1 R 1..65535 and 2 or 4 bytes per
       checkpoint, codec 2 B 1..65535 and 2 or 4 bytes per group offset */
    t->codec_words.word[0] = tbl_rd32(p + FLOCK_TBL_OFF_CODEC_WORD0);
    t->codec_words.word[1] = tbl_rd32(p + FLOCK_TBL_OFF_CODEC_WORD1);
    t->id_bytes = tbl_rd32(p + FLOCK_TBL_OFF_ID_BYTES);
    if (t->slice_count != t->n_states / t->slice_states || t->record_count < 1u ||
        t->record_count > t->slice_count || t->codec_words.word[0] < 1u ||
        t->codec_words.word[0] > FLOCK_TBL_MAX_CHECKPOINT_ROWS ||
        (t->codec_words.word[1] != 2u && t->codec_words.word[1] != 4u) ||
        (t->id_bytes != 2u && t->id_bytes != 4u) || (t->id_bytes == 2u && t->record_count > 65536u) ||
        t->grid.axis[FLOCK_Z1].count > table_codec_max_n1(t->codec)) {
        return FLOCK_EHEADER;
    }
    t->slice_index_offset = tbl_rd32(p + FLOCK_TBL_OFF_SLICE_INDEX_OFFSET);
    t->record_index_offset = tbl_rd32(p + FLOCK_TBL_OFF_RECORD_INDEX_OFFSET);
    t->payload_offset = tbl_rd32(p + FLOCK_TBL_OFF_PAYLOAD_OFFSET);
    t->payload_bytes = tbl_rd32(p + FLOCK_TBL_OFF_PAYLOAD_BYTES);
    {
        const uint64_t sidx_bytes = ((uint64_t)t->slice_count * t->id_bytes + 3u) & ~(uint64_t)3u;
        const uint64_t rio = FLOCK_TBL_HEADER_BYTES + sidx_bytes;
        const uint64_t po = rio + 4u * ((uint64_t)t->record_count + 1u);
        if (t->slice_index_offset != FLOCK_TBL_HEADER_BYTES || t->record_index_offset != rio ||
            t->payload_offset != po ||
            po + t->payload_bytes + FLOCK_TBL_CRC_BYTES != (uint64_t)t->file_bytes) {
            return FLOCK_EOFFSET;
        }
    }
    return FLOCK_OK;
}

static int index_validate(const flock_table_t *t, const uint8_t *p)
{
    const uint8_t *sidx = p + t->slice_index_offset;
    const uint8_t *ridx = p + t->record_index_offset;
    const uint8_t *payload = p + t->payload_offset;
    const uint32_t n4 = t->grid.axis[FLOCK_Z4].count;
    const uint32_t n3 = t->grid.axis[FLOCK_Z3].count;
    uint32_t i;
    uint32_t prev = 0u;
    int status;
    for (i = t->slice_count * t->id_bytes; i < t->record_index_offset - t->slice_index_offset; ++i) {
        if (sidx[i] != 0u) { /* padding */
            return FLOCK_EOFFSET;
        }
    }
    if (tbl_rd32(ridx) != 0u || tbl_rd32(ridx + 4u * t->record_count) != t->payload_bytes) {
        return FLOCK_EOFFSET;
    }
    for (i = 1; i <= t->record_count; ++i) {
        const uint32_t o = tbl_rd32(ridx + 4u * i);
        if (o < prev || o > t->payload_bytes) {
            return FLOCK_EOFFSET;
        }
        prev = o;
    }
    for (i = 0; i < t->record_count; ++i) {
        const uint32_t o = tbl_rd32(ridx + 4u * i);
        status = table_codec_check_record(t, payload + o, tbl_rd32(ridx + 4u * (i + 1u)) - o);
        if (status != FLOCK_OK) {
            return status;
        }
    }
    for (i = 0; i < t->slice_count; ++i) {
        const uint32_t id = tbl_rd_width(sidx, t->id_bytes, i);
        uint32_t i4;
        if (id >= t->record_count) {
            return FLOCK_EOFFSET;
        }
        /* An action may not leave the command axis: no -1 at its first value, no +1 at its last. */
        i4 = (i / n3) % n4;
        if (i4 == 0u || i4 == n4 - 1u) {
            const uint32_t o = tbl_rd32(ridx + 4u * id);
            const uint32_t len = tbl_rd32(ridx + 4u * (id + 1u)) - o;
            if ((i4 == 0u && table_codec_holds_action(t, payload + o, len, -1)) ||
                (i4 == n4 - 1u && table_codec_holds_action(t, payload + o, len, 1))) {
                return FLOCK_EPAYLOAD;
            }
        }
    }
    return FLOCK_OK;
}

#if defined(__GNUC__) || defined(__clang__)
#define TABLE_NOINLINE __attribute__((noinline))
#else
#define TABLE_NOINLINE
#endif

/*
 * Everything flock_table_open() checks but the codec's whole-table check
 * (table_codec_check_table(): codec 2's records), which runs after this frame,
 * holding a whole flock_table_t, is gone (the deepest stack stays within the
 * Cortex-M4F budget). *codec: the codec.
 */
static TABLE_NOINLINE int table_check(const uint8_t *p, size_t size, uint32_t *codec)
{
    flock_table_t t;
    uint32_t crc = 0u;
    size_t i;
    int status;
    for (i = 0; i < FLOCK_TBL_MAGIC_BYTES && i < size; ++i) {
        if (p[i] != table_magic[i]) {
            return FLOCK_EMAGIC;
        }
    }
    if (size < FLOCK_TBL_OFF_FORMAT_VERSION + 4u) {
        return FLOCK_ETRUNC;
    }
    memset(&t, 0, sizeof t);
    t.format_version = tbl_rd32(p + FLOCK_TBL_OFF_FORMAT_VERSION);
    if (t.format_version != FLOCK_TBL_FORMAT_VERSION) {
        return FLOCK_EVERSION;
    }
    if (size < FLOCK_TBL_HEADER_BYTES) {
        return FLOCK_ETRUNC;
    }
    if (tbl_rd32(p + FLOCK_TBL_OFF_HEADER_BYTES) != FLOCK_TBL_HEADER_BYTES) {
        return FLOCK_EHEADER;
    }
    t.file_bytes = tbl_rd32(p + FLOCK_TBL_OFF_FILE_BYTES);
    if (t.file_bytes < FLOCK_TBL_HEADER_BYTES + FLOCK_TBL_CRC_BYTES) {
        return FLOCK_EHEADER;
    }
    if (t.file_bytes > size) {
        return FLOCK_ETRUNC;
    }
    (void)flock_crc32(&crc, p, t.file_bytes - FLOCK_TBL_CRC_BYTES);
    t.crc32 = tbl_rd32(p + t.file_bytes - FLOCK_TBL_CRC_BYTES);
    if (crc != t.crc32) {
        return FLOCK_ECRC;
    }
    status = header_decode(&t, p);
    if (status != FLOCK_OK) {
        return status;
    }
    status = index_validate(&t, p);
    if (status != FLOCK_OK) {
        return status;
    }
    *codec = t.codec;
    return FLOCK_OK;
}

int flock_table_open(flock_table_t *table, const void *data, size_t size)
{
    const uint8_t *p = (const uint8_t *)data;
    uint32_t codec = 0u;
    int status;
    if (table == NULL || data == NULL) {
        return FLOCK_EINVAL;
    }
    status = table_check(p, size, &codec);
    if (status == FLOCK_OK) {
        status = table_codec_check_table(codec, p);
    }
    if (status != FLOCK_OK) {
        return status;
    }
    /* Valid: decode the header (again) into *table. */
    memset(table, 0, sizeof *table);
    table->format_version = FLOCK_TBL_FORMAT_VERSION;
    table->file_bytes = tbl_rd32(p + FLOCK_TBL_OFF_FILE_BYTES);
    table->crc32 = tbl_rd32(p + table->file_bytes - FLOCK_TBL_CRC_BYTES);
    (void)header_decode(table, p);
    table->base = p;
    table->open_tag = TABLE_OPEN_TAG;
    return FLOCK_OK;
}

/* The action at a flat index of an opened table (flat < n_states). */
static int8_t table_get(const flock_table_t *t, uint32_t flat)
{
    const uint8_t *base = t->base;
    const uint32_t n1 = t->grid.axis[FLOCK_Z1].count;
    const uint32_t s = flat / t->slice_states;
    const uint32_t w = flat - s * t->slice_states;
    const uint32_t j = w / n1;
    const uint32_t id = tbl_rd_width(base + t->slice_index_offset, t->id_bytes, s);
    const uint8_t *ridx = base + t->record_index_offset + 4u * id;
    const uint32_t o = tbl_rd32(ridx);
    return table_codec_get(t, base + t->payload_offset + o, tbl_rd32(ridx + 4u) - o, j, w - j * n1);
}

static int table_ok(const flock_table_t *table)
{
    return table != NULL && table->open_tag == TABLE_OPEN_TAG;
}

int flock_table_action(const flock_table_t *table, uint32_t flat, int8_t *offset)
{
    if (!table_ok(table) || offset == NULL || flat >= table->n_states) {
        return FLOCK_EINVAL;
    }
    *offset = table_get(table, flat);
    return FLOCK_OK;
}

static uint32_t flat_of(const flock_grid_t *grid, const uint32_t idx[FLOCK_DIMS])
{
    uint32_t f = 0u;
    int i;
    for (i = FLOCK_DIMS - 1; i >= 0; --i) {
        f = f * grid->axis[i].count + idx[i];
    }
    return f;
}

int flock_table_lookup(const flock_table_t *table, const uint32_t idx[FLOCK_DIMS], int8_t *offset)
{
    uint32_t i;
    if (!table_ok(table) || idx == NULL || offset == NULL) {
        return FLOCK_EINVAL;
    }
    for (i = 0; i < FLOCK_DIMS; ++i) {
        if (idx[i] >= table->grid.axis[i].count) {
            return FLOCK_EINVAL;
        }
    }
    *offset = table_get(table, flat_of(&table->grid, idx));
    return FLOCK_OK;
}

int flock_table_decide(const flock_table_t *table, const flock_aircraft_t *leader,
                       const flock_aircraft_t *follower, float prev_cmd_rad, flock_decision_t *out)
{
    flock_decision_t d;
    const flock_axis_t *cmd_axis;
    float limit;
    int qstatus;
    int status;
    if (!table_ok(table) || leader == NULL || follower == NULL || out == NULL) {
        return FLOCK_EINVAL;
    }
    if (!(prev_cmd_rad == prev_cmd_rad) || prev_cmd_rad - prev_cmd_rad != 0.0f) {
        return FLOCK_ENONFINITE;
    }
    if (!(fabsf(prev_cmd_rad) < 0.5f * FLOCK_PI_F)) {
        return FLOCK_ERANGE;
    }
    status = flock_relative_state(leader, follower, d.z);
    if (status != FLOCK_OK) {
        return status;
    }
    qstatus = flock_quantize(&table->grid, d.z, d.idx, &d.clamped_mask);
    if (qstatus < 0) {
        return qstatus;
    }
    status = flock_cost(&table->cost, d.z, &d.cost_g, NULL, NULL);
    if (status != FLOCK_OK) {
        return status;
    }
    d.flat = flat_of(&table->grid, d.idx);
    d.action = table_get(table, d.flat);
    cmd_axis = &table->grid.axis[FLOCK_Z4];
    /* open() guarantees idx[3] + action stays on the command axis. */
    d.roll_cmd_rad = cmd_axis->first +
                     (float)(uint32_t)((int32_t)d.idx[FLOCK_Z4] + (int32_t)d.action) * cmd_axis->step;
    d.rate_limited = 0u;
    limit = cmd_axis->step * (1.0f + 1e-4f);
    if (d.roll_cmd_rad - prev_cmd_rad > limit) {
        d.roll_cmd_rad = prev_cmd_rad + cmd_axis->step;
        d.rate_limited = 1u;
    } else if (prev_cmd_rad - d.roll_cmd_rad > limit) {
        d.roll_cmd_rad = prev_cmd_rad - cmd_axis->step;
        d.rate_limited = 1u;
    }
    *out = d;
    return qstatus;
}

int flock_table_block_count(const flock_table_t *table, uint32_t *count)
{
    if (!table_ok(table) || count == NULL) {
        return FLOCK_EINVAL;
    }
    *count = table->slice_count;
    return FLOCK_OK;
}

int flock_table_block_record(const flock_table_t *table, uint32_t i, uint32_t *record)
{
    if (!table_ok(table) || record == NULL || i >= table->slice_count) {
        return FLOCK_EINVAL;
    }
    *record = tbl_rd_width(table->base + table->slice_index_offset, table->id_bytes, i);
    return FLOCK_OK;
}

int flock_table_block_info(const flock_table_t *table, uint32_t i, uint32_t *first_flat,
                           uint32_t *n_states, uint32_t *offset, uint32_t *bytes)
{
    uint32_t id;
    const uint8_t *ridx;
    if (!table_ok(table) || i >= table->slice_count) {
        return FLOCK_EINVAL;
    }
    id = tbl_rd_width(table->base + table->slice_index_offset, table->id_bytes, i);
    ridx = table->base + table->record_index_offset + 4u * id;
    if (first_flat != NULL) {
        *first_flat = i * table->slice_states;
    }
    if (n_states != NULL) {
        *n_states = table->slice_states;
    }
    if (offset != NULL) {
        *offset = table->payload_offset + tbl_rd32(ridx);
    }
    if (bytes != NULL) {
        *bytes = tbl_rd32(ridx + 4) - tbl_rd32(ridx);
    }
    return FLOCK_OK;
}

int flock_table_layout(const flock_table_t *table, uint32_t *header_bytes, uint32_t *slice_index_bytes,
                       uint32_t *record_index_bytes, uint32_t *payload_bytes, uint32_t *crc_bytes)
{
    if (!table_ok(table)) {
        return FLOCK_EINVAL;
    }
    if (header_bytes != NULL) {
        *header_bytes = FLOCK_TBL_HEADER_BYTES;
    }
    if (slice_index_bytes != NULL) {
        *slice_index_bytes = table->record_index_offset - table->slice_index_offset;
    }
    if (record_index_bytes != NULL) {
        *record_index_bytes = table->payload_offset - table->record_index_offset;
    }
    if (payload_bytes != NULL) {
        *payload_bytes = table->payload_bytes;
    }
    if (crc_bytes != NULL) {
        *crc_bytes = FLOCK_TBL_CRC_BYTES;
    }
    return FLOCK_OK;
}
