/* table_codec2.c - codec 2 of the policy table reader (table_codec.h, table_codec2.h, docs/table-format.md). */
#include "table_codec2.h"

#include "table_codec.h"

#include <string.h>

#define C2_ROW_DONE 3         /* a row decoded to its end without reaching the state looked up */
#define C2_NO_STOP 0xFFFFFFFFu /* decode whole rows */
#define C2_WORDS (FLOCK_TBL_C2_MAX_N1 / 16u)

/*
 * Decoder state: the range decoder over one group's bytes and the current row,
 * 2 bits per value (action + 1), 16 values per word, decoded in place over the
 * row above (a run is written only after everything it needs from the row above
 * at and right of its start has been read).
 */
typedef struct c2_dec {
    const uint8_t *code;
    uint32_t len;       /* bytes of the group; reads past them give 0 */
    uint32_t pos;       /* bytes consumed, including those past the end */
    uint32_t range;
    uint32_t val;
    uint32_t decisions; /* decisions decoded in this group */
    uint32_t n1;
    uint32_t seen;      /* values written (bit v) */
    int8_t *out;        /* NULL, or where each whole row decoded goes as actions (a slice) */
    uint32_t row[C2_WORDS];
} c2_dec_t;

static uint32_t c2_rd(const uint8_t *p, uint32_t width)
{
    return width == 1u ? p[0] : width == 2u ? ((uint32_t)p[0] | ((uint32_t)p[1] << 8))
                                             : ((uint32_t)p[0] | ((uint32_t)p[1] << 8) |
                                                ((uint32_t)p[2] << 16) | ((uint32_t)p[3] << 24));
}

static uint32_t c2_byte(c2_dec_t *d)
{
    const uint32_t b = d->pos < d->len ? d->code[d->pos] : 0u;
    d->pos++;
    return b;
}

static void c2_init(c2_dec_t *d, const uint8_t *code, uint32_t len, uint32_t n1)
{
    uint32_t k;
    d->code = code;
    d->len = len;
    d->pos = 0u;
    d->range = 0xFFFFFFFFu;
    d->val = 0u;
    d->decisions = 0u;
    d->n1 = n1;
    d->seen = 0u;
    d->out = NULL;
    for (k = 0; k < 4u; ++k) {
        d->val = (d->val << 8) | c2_byte(d);
    }
    memset(d->row, 0, sizeof d->row);
}

#if defined(__GNUC__) || defined(__clang__)
#define C2_INLINE __inline__ __attribute__((always_inline))
#else
#define C2_INLINE
#endif

/* One binary decision with probability p0 / 4096 of a 0 (inlined: the decoder's inner step). */
static C2_INLINE uint32_t c2_bit(c2_dec_t *d, uint32_t p0)
{
    const uint32_t bound = (d->range >> FLOCK_TBL_C2_PROB_BITS) * p0;
    uint32_t bit = 0u;
    d->decisions++;
    if (d->val < bound) {
        d->range = bound;
    } else {
        d->val -= bound;
        d->range -= bound;
        bit = 1u;
    }
    while (d->range < (1u << 24)) {
        d->range <<= 8;
        d->val = (d->val << 8) | c2_byte(d);
    }
    return bit;
}

#define C2_BIT(d, ctx) c2_bit((d), c2_prob[(ctx)])

/* A run length >= 1: Elias-gamma prefix with contexts ctx + k, raw suffix bits. 0: malformed. */
static uint32_t c2_len(c2_dec_t *d, uint32_t ctx)
{
    uint32_t nb = 0u;
    uint32_t x = 1u;
    while (C2_BIT(d, ctx + (nb < 7u ? nb : 7u))) {
        if (++nb > C2_LEN_PREFIX_MAX) {
            return 0u;
        }
    }
    while (nb-- > 0u) {
        x = (x << 1) | c2_bit(d, C2_RAW_PROB);
    }
    return x;
}

static uint32_t c2_get(const uint32_t *w, uint32_t p)
{
    return (w[p >> 4] >> (2u * (p & 15u))) & 3u;
}

static uint32_t c2_ctz(uint32_t m) /* m != 0 */
{
#if defined(__GNUC__) || defined(__clang__)
    return (uint32_t)__builtin_ctz(m);
#else
    uint32_t n = 0u;
    while (!(m & 1u)) {
        m >>= 1;
        ++n;
    }
    return n;
#endif
}

/*
 * Bit 2q of the result is set where value q of word k differs from value q - 1
 * (value 16k - 1 is the top of word k - 1, given as prev_top) and, for c < 3,
 * from c.
 */
static C2_INLINE uint32_t c2_changes(uint32_t cur, uint32_t prev_top, uint32_t cpat, uint32_t cmask)
{
    const uint32_t x = cur ^ ((cur << 2) | prev_top);
    const uint32_t y = (cur ^ cpat) | ~cmask;
    return (x | (x >> 1)) & (y | (y >> 1)) & 0x55555555u;
}

/*
 * The first p with from < p < n1 where the row changes (value[p] != value[p - 1])
 * to a value other than c (c = 3: to any value); n1 if there is none.
 */
static uint32_t c2_next_change(const uint32_t *w, uint32_t from, uint32_t n1, uint32_t c)
{
    const uint32_t cpat = c < 3u ? 0x55555555u * c : 0u;
    const uint32_t cmask = c < 3u ? 0xFFFFFFFFu : 0u;
    const uint32_t p = from + 1u;
    const uint32_t last = (n1 - 1u) >> 4; /* the last word holding a value */
    uint32_t k = p >> 4;
    uint32_t cur, m;
    if (p >= n1) {
        return n1;
    }
    cur = w[k];
    m = c2_changes(cur, k > 0u ? w[k - 1u] >> 30 : cur & 3u, cpat, cmask) & (0xFFFFFFFFu << (2u * (p & 15u)));
    while (m == 0u) {
        uint32_t prev_top;
        if (k == last) {
            return n1;
        }
        prev_top = cur >> 30;
        cur = w[++k];
        m = c2_changes(cur, prev_top, cpat, cmask);
    }
    {
        const uint32_t q = (k << 4) + (c2_ctz(m) >> 1);
        return q < n1 ? q : n1;
    }
}

/* Writes value v into positions [a, b) of the row (a < b). */
static void c2_fill(uint32_t *w, uint32_t a, uint32_t b, uint32_t v)
{
    const uint32_t pat = 0x55555555u * v;
    uint32_t k = a >> 4;
    const uint32_t kb = (b - 1u) >> 4; /* the word of the last value */
    uint32_t lo = 0xFFFFFFFFu << (2u * (a & 15u));
    const uint32_t hi = 0xFFFFFFFFu >> (2u * (15u - ((b - 1u) & 15u)));
    if (k == kb) {
        lo &= hi;
    } else {
        w[k] = (w[k] & ~lo) | (pat & lo);
        while (++k < kb) {
            w[k] = pat;
        }
        lo = hi;
    }
    w[k] = (w[k] & ~lo) | (pat & lo);
}

/* The first row of a group: runs with explicit lengths. Returns the value at column stop, C2_ROW_DONE, or -1. */
static int c2_row_first(c2_dec_t *d, uint32_t stop)
{
    const uint32_t n1 = d->n1;
    uint32_t a0 = 0u;
    uint32_t c = C2_BIT(d, C2_NR_FIRST) ? 1u : (C2_BIT(d, C2_NR_FIRST + 1) ? 2u : 0u);
    for (;;) {
        uint32_t a1 = n1;
        if (!C2_BIT(d, C2_NR_END)) {
            const uint32_t len = c2_len(d, C2_NR_LEN);
            if (len == 0u || len >= n1 - a0) {
                return -1;
            }
            a1 = a0 + len;
        }
        c2_fill(d->row, a0, a1, c);
        d->seen |= 1u << c;
        if (stop < a1) {
            return (int)c;
        }
        if (a1 == n1) {
            return C2_ROW_DONE;
        }
        c = (c + (C2_BIT(d, C2_NR_NEXT) ? 1u : 2u)) % 3u;
        a0 = a1;
    }
}

/* A row coded against the row above (in d->row). Returns like c2_row_first. */
static int c2_row_ref(c2_dec_t *d, uint32_t stop)
{
    const uint32_t n1 = d->n1;
    uint32_t *w = d->row;
    uint32_t a0 = 0u;
    uint32_t scan = 0u;
    uint32_t mode = C2_MODE_START;
    uint32_t c = c2_get(w, 0u);
    if (!C2_BIT(d, C2_R_FIRST)) {
        c = (c + (C2_BIT(d, C2_R_FIRST + 1) ? 1u : 2u)) % 3u;
    }
    for (;;) {
        const uint32_t b1 = c2_next_change(w, scan, n1, c);
        const uint32_t e = b1 == n1;
        uint32_t a1;
        uint32_t next = 0u;
        if (C2_BIT(d, C2_V0 + 2u * mode + e)) {
            a1 = b1;
            mode = C2_MODE_V0;
        } else if (C2_BIT(d, C2_V1 + e)) {
            a1 = (!e && C2_BIT(d, C2_V1_SIGN)) ? b1 + 1u : b1 - 1u;
            mode = C2_MODE_V;
        } else if (C2_BIT(d, C2_V2)) {
            a1 = (!e && C2_BIT(d, C2_V2_SIGN)) ? b1 + 2u : b1 - 2u;
            mode = C2_MODE_V;
        } else {
            const uint32_t b2 = e ? n1 : c2_next_change(w, b1, n1, 3u);
            uint32_t len;
            if (b2 < n1 && C2_BIT(d, C2_PASS)) {
                scan = b2; /* the run goes on past b2: look for the next change from there */
                mode = C2_MODE_PASS;
                continue;
            }
            len = c2_len(d, C2_H_LEN);
            if (len == 0u || len > n1 - a0) {
                return -1;
            }
            a1 = a0 + len;
            mode = C2_MODE_H;
        }
        if (a1 <= a0 || a1 > n1) { /* also b1 - 2 below 0 (wraps to a huge value) */
            return -1;
        }
        if (a1 < n1) {
            const uint32_t r = c2_get(w, a1);
            const uint32_t pred = r != c ? r : (c + 1u) % 3u;
            next = C2_BIT(d, C2_NEW + (mode != C2_MODE_V0)) ? pred : 3u - c - pred;
        }
        c2_fill(w, a0, a1, c);
        d->seen |= 1u << c;
        if (stop < a1) {
            return (int)c;
        }
        if (a1 == n1) {
            return C2_ROW_DONE;
        }
        a0 = a1;
        scan = a1;
        c = next;
    }
}

/*
 * Decodes rows [first, end) of the group in d, or stops at column col of row
 * stop_row if that row is in the group. Returns the value (action + 1) there,
 * C2_ROW_DONE after the whole group, or -1 if malformed.
 */
static int c2_group(c2_dec_t *d, uint32_t first, uint32_t end, uint32_t stop_row, uint32_t col)
{
    uint32_t row;
    uint32_t prev_copy = 0u;
    for (row = first; row < end; ++row) {
        const uint32_t stop = row == stop_row ? col : C2_NO_STOP;
        int r;
        if (row == first) {
            r = c2_row_first(d, stop);
        } else if (C2_BIT(d, C2_COPY + prev_copy)) {
            prev_copy = 1u;
            r = stop != C2_NO_STOP ? (int)c2_get(d->row, stop) : C2_ROW_DONE;
        } else {
            prev_copy = 0u;
            r = c2_row_ref(d, stop);
        }
        if (r != C2_ROW_DONE) {
            return r;
        }
        if (d->out != NULL) {
            uint32_t p;
            for (p = 0u; p < d->n1; ++p) {
                d->out[row * d->n1 + p] = (int8_t)((int)c2_get(d->row, p) - 1);
            }
        }
    }
    return C2_ROW_DONE;
}

/* A record's group table. */
typedef struct c2_groups {
    uint32_t count;     /* G >= 1 */
    uint32_t row_bytes; /* width of a group's first row: 1 or 2 */
    uint32_t ckpt_bytes;
    const uint8_t *rows;
    const uint8_t *offs;
    const uint8_t *code;
    uint32_t code_len;
} c2_groups_t;

/* Parses the record's head (every field set, also on error). FLOCK_OK, or FLOCK_EPAYLOAD if it does not fit. */
static int c2_parse(uint32_t n2, uint32_t ckpt_bytes, const uint8_t *rec, uint32_t rec_bytes, c2_groups_t *g)
{
    uint32_t head = 1u;
    uint32_t extra = rec_bytes > 0u ? (uint32_t)rec[0] >> FLOCK_TBL_C2_MASK_BITS : 0u;
    int ok = rec_bytes > 0u;
    uint64_t need;
    if (extra == FLOCK_TBL_C2_GROUPS_ESCAPE) {
        ok = rec_bytes >= 3u;
        extra = ok ? c2_rd(rec + 1, 2u) : 0u;
        head = 3u;
    }
    g->count = extra + 1u;
    g->row_bytes = n2 <= 256u ? 1u : 2u;
    g->ckpt_bytes = ckpt_bytes;
    need = head + (uint64_t)extra * (g->row_bytes + g->ckpt_bytes);
    ok = ok && need <= rec_bytes;
    g->rows = ok ? rec + head : rec;
    g->offs = ok ? g->rows + extra * g->row_bytes : rec;
    g->code = ok ? g->offs + extra * g->ckpt_bytes : rec;
    g->code_len = ok ? rec_bytes - (uint32_t)need : 0u;
    return ok ? FLOCK_OK : FLOCK_EPAYLOAD;
}

/* Group k's rows [*first, *end) and bytes [*off, *off_end) of the code. */
static void c2_bounds(const c2_groups_t *g, uint32_t n2, uint32_t k, uint32_t *first, uint32_t *end,
                      uint32_t *off, uint32_t *off_end)
{
    *first = k > 0u ? c2_rd(g->rows + (k - 1u) * g->row_bytes, g->row_bytes) : 0u;
    *end = k + 1u < g->count ? c2_rd(g->rows + k * g->row_bytes, g->row_bytes) : n2;
    *off = k > 0u ? c2_rd(g->offs + (k - 1u) * g->ckpt_bytes, g->ckpt_bytes) : 0u;
    *off_end = k + 1u < g->count ? c2_rd(g->offs + k * g->ckpt_bytes, g->ckpt_bytes) : g->code_len;
}

/* The group that row j belongs to (the last one starting at or before j). */
static uint32_t c2_find(const c2_groups_t *g, uint32_t j)
{
    uint32_t k = 0u;
    while (k + 1u < g->count && c2_rd(g->rows + k * g->row_bytes, g->row_bytes) <= j) {
        ++k;
    }
    return k;
}

/* One record (see table_edge_check_table()); *actions gets its action set. */
/* What the record checks need of the (valid) header. */
typedef struct c2_shape {
    uint32_t n1, n2, ckpt_bytes, bound;
} c2_shape_t;

static int c2_record_validate(const c2_shape_t *sh, const uint8_t *rec, uint32_t rec_bytes, uint32_t *actions)
{
    const uint32_t n2 = sh->n2;
    c2_groups_t g;
    c2_dec_t d;
    uint32_t k;
    uint32_t prev_row = 0u;
    uint32_t prev_off = 0u;
    uint32_t seen = 0u;
    if (c2_parse(n2, sh->ckpt_bytes, rec, rec_bytes, &g) != FLOCK_OK || g.count > n2 ||
        (g.count - 1u >= FLOCK_TBL_C2_GROUPS_ESCAPE) != ((rec[0] >> FLOCK_TBL_C2_MASK_BITS) == FLOCK_TBL_C2_GROUPS_ESCAPE)) {
        return FLOCK_EPAYLOAD;
    }
    for (k = 1u; k < g.count; ++k) { /* group starts strictly increasing inside the slice, offsets in order */
        const uint32_t row = c2_rd(g.rows + (k - 1u) * g.row_bytes, g.row_bytes);
        const uint32_t off = c2_rd(g.offs + (k - 1u) * g.ckpt_bytes, g.ckpt_bytes);
        if (row <= prev_row || row >= n2 || off < prev_off || off > g.code_len) {
            return FLOCK_EPAYLOAD;
        }
        prev_row = row;
        prev_off = off;
    }
    for (k = 0u; k < g.count; ++k) {
        uint32_t first, end, off, off_end;
        c2_bounds(&g, n2, k, &first, &end, &off, &off_end);
        c2_init(&d, g.code + off, off_end - off, sh->n1);
        if (c2_group(&d, first, end, C2_NO_STOP, 0u) != C2_ROW_DONE || d.decisions > sh->bound ||
            d.pos < d.len || (d.len > 0u && d.code[d.len - 1u] == 0u)) {
            return FLOCK_EPAYLOAD; /* malformed, over the bound, unused bytes, or not trimmed */
        }
        seen |= d.seen;
    }
    if (seen != (rec[0] & ((1u << FLOCK_TBL_C2_MASK_BITS) - 1u))) {
        return FLOCK_EPAYLOAD;
    }
    *actions = seen;
    return FLOCK_OK;
}

static uint32_t c2_rd_le(const uint8_t *p, uint32_t width, uint32_t i)
{
    return c2_rd(p + width * i, width);
}

int table_edge_check_table(const uint8_t *p)
{
    const uint32_t n3 = c2_rd(p + FLOCK_TBL_OFF_GRID + 2u * FLOCK_TBL_GRID_AXIS_BYTES + 8u, 4u);
    const uint32_t n4 = c2_rd(p + FLOCK_TBL_OFF_GRID + 3u * FLOCK_TBL_GRID_AXIS_BYTES + 8u, 4u);
    const uint32_t id_bytes = c2_rd(p + FLOCK_TBL_OFF_ID_BYTES, 4u);
    const uint32_t slices = c2_rd(p + FLOCK_TBL_OFF_SLICE_COUNT, 4u);
    const uint32_t records = c2_rd(p + FLOCK_TBL_OFF_RECORD_COUNT, 4u);
    const uint8_t *sidx = p + c2_rd(p + FLOCK_TBL_OFF_SLICE_INDEX_OFFSET, 4u);
    const uint8_t *ridx = p + c2_rd(p + FLOCK_TBL_OFF_RECORD_INDEX_OFFSET, 4u);
    const uint8_t *payload = p + c2_rd(p + FLOCK_TBL_OFF_PAYLOAD_OFFSET, 4u);
    c2_shape_t sh;
    uint32_t i;
    sh.n1 = c2_rd(p + FLOCK_TBL_OFF_GRID + 8u, 4u);
    sh.n2 = c2_rd(p + FLOCK_TBL_OFF_GRID + FLOCK_TBL_GRID_AXIS_BYTES + 8u, 4u);
    sh.ckpt_bytes = c2_rd(p + FLOCK_TBL_OFF_C2_OFFSET_BYTES, 4u);
    sh.bound = c2_rd(p + FLOCK_TBL_OFF_C2_DECISION_BUDGET, 4u);
    for (i = 0u; i < records; ++i) {
        const uint32_t o = c2_rd_le(ridx, 4u, i);
        uint32_t actions;
        if (c2_record_validate(&sh, payload + o, c2_rd_le(ridx, 4u, i + 1u) - o, &actions) != FLOCK_OK) {
            return FLOCK_EPAYLOAD;
        }
    }
    for (i = 0u; i < slices; ++i) {
        /* An action may not leave the command axis: no -1 at its first value, no +1 at its last. */
        const uint32_t i4 = (i / n3) % n4;
        if (i4 == 0u || i4 == n4 - 1u) {
            const uint32_t a = payload[c2_rd_le(ridx, 4u, c2_rd_le(sidx, id_bytes, i))];
            if ((i4 == 0u && (a & 1u)) || (i4 == n4 - 1u && (a & 4u))) {
                return FLOCK_EPAYLOAD;
            }
        }
    }
    return FLOCK_OK;
}

int8_t table_edge_get(const flock_table_t *t, const uint8_t *rec, uint32_t rec_bytes, uint32_t j, uint32_t i)
{
    c2_groups_t g;
    c2_dec_t d;
    uint32_t first, end, off, off_end;
    (void)c2_parse(t->grid.axis[FLOCK_Z2].count, t->codec_words.edge.offset_bytes, rec, rec_bytes, &g);
    c2_bounds(&g, t->grid.axis[FLOCK_Z2].count, c2_find(&g, j), &first, &end, &off, &off_end);
    c2_init(&d, g.code + off, off_end - off, t->grid.axis[FLOCK_Z1].count);
    return (int8_t)(c2_group(&d, first, end, j, i) - 1);
}

int table_edge_group(const flock_table_t *t, const uint8_t *rec, uint32_t rec_bytes, uint32_t j,
                     uint32_t *first_row, uint32_t *end_row, uint32_t *decisions)
{
    c2_groups_t g;
    c2_dec_t d;
    uint32_t off, off_end;
    (void)c2_parse(t->grid.axis[FLOCK_Z2].count, t->codec_words.edge.offset_bytes, rec, rec_bytes, &g);
    c2_bounds(&g, t->grid.axis[FLOCK_Z2].count, c2_find(&g, j), first_row, end_row, &off, &off_end);
    c2_init(&d, g.code + off, off_end - off, t->grid.axis[FLOCK_Z1].count);
    (void)c2_group(&d, *first_row, *end_row, C2_NO_STOP, 0u);
    *decisions = d.decisions;
    return FLOCK_OK;
}

int table_edge_decode_slice(const flock_table_t *t, const uint8_t *rec, uint32_t rec_bytes, int8_t *out)
{
    const uint32_t n2 = t->grid.axis[FLOCK_Z2].count;
    c2_groups_t g;
    c2_dec_t d;
    uint32_t k;
    (void)c2_parse(n2, t->codec_words.edge.offset_bytes, rec, rec_bytes, &g);
    for (k = 0u; k < g.count; ++k) {
        uint32_t first, end, off, off_end;
        c2_bounds(&g, n2, k, &first, &end, &off, &off_end);
        c2_init(&d, g.code + off, off_end - off, t->grid.axis[FLOCK_Z1].count);
        d.out = out;
        (void)c2_group(&d, first, end, C2_NO_STOP, 0u);
    }
    return FLOCK_OK;
}
