// Tests of the policy table: writer -> reader round trips, corruption of every
// kind failing open with the right error, lookups and the full decide() path.
#include <csetjmp>
#include <cstdarg>
#include <cstddef>
#include <cstdint>
#include <cmath>
#include <cstring>

extern "C" {
#include <cmocka.h>
}
#include <zlib.h>

#include <atomic>
#include <stdexcept>
#include <thread>
#include <vector>

#include "flock/crc32.h"
#include "flock/table.h"
#include "flock/table_format.h"
#include "flockgen/error.hpp"
#include "table_fixture.hpp"

namespace {

using Bytes = std::vector<uint8_t>;

void put32(Bytes& b, std::size_t at, uint32_t v)
{
    for (int i = 0; i < 4; ++i) {
        b[at + static_cast<std::size_t>(i)] = static_cast<uint8_t>(v >> (8 * i));
    }
}

uint32_t get32(const Bytes& b, std::size_t at)
{
    return static_cast<uint32_t>(b[at]) | (static_cast<uint32_t>(b[at + 1]) << 8) |
           (static_cast<uint32_t>(b[at + 2]) << 16) | (static_cast<uint32_t>(b[at + 3]) << 24);
}

void put_f32(Bytes& b, std::size_t at, float f)
{
    uint32_t u;
    std::memcpy(&u, &f, 4);
    put32(b, at, u);
}

void put_f64(Bytes& b, std::size_t at, double d)
{
    uint64_t u;
    std::memcpy(&u, &d, 8);
    put32(b, at, static_cast<uint32_t>(u));
    put32(b, at + 4, static_cast<uint32_t>(u >> 32));
}

// Recomputes the trailing CRC (with zlib, independent of the runtime's).
void fix_crc(Bytes& b)
{
    const uint32_t n = get32(b, FLOCK_TBL_OFF_FILE_BYTES) - FLOCK_TBL_CRC_BYTES;
    put32(b, n, static_cast<uint32_t>(crc32(0L, b.data(), n)));
}

int open_bytes(const Bytes& b, flock_table_t* t)
{
    return flock_table_open(t, b.data(), b.size());
}

struct Policy {
    flock_grid_t grid;
    std::vector<int8_t> f0;
};

Policy smooth(uint32_t n1 = 13, uint32_t n2 = 11, uint32_t n3 = 4, uint32_t nc = 3)
{
    Policy p{fixture::small_grid(n1, n2, n3, nc), {}};
    p.f0 = fixture::smooth_policy(p.grid);
    return p;
}

Bytes encode(const Policy& p, flockgen::TableCodecOptions opt = flockgen::TableCodecOptions{})
{
    return flockgen::TableWriter(opt).encode(fixture::meta_for(p.grid), p.f0);
}

// Every state of the table equals F0, through both lookup functions.
void assert_round_trip(const Policy& p, const Bytes& table)
{
    flock_table_t t;
    assert_int_equal(open_bytes(table, &t), FLOCK_OK);
    assert_int_equal(t.n_states, p.f0.size());
    uint32_t idx[FLOCK_DIMS];
    for (uint32_t f = 0; f < p.f0.size(); ++f) {
        int8_t a = 7;
        assert_int_equal(flock_table_action(&t, f, &a), FLOCK_OK);
        if (a != p.f0[f]) {
            fail_msg("state %u: table %d, F0 %d", f, a, p.f0[f]);
        }
        assert_int_equal(flock_grid_unflatten(&p.grid, f, idx), FLOCK_OK);
        a = 7;
        assert_int_equal(flock_table_lookup(&t, idx, &a), FLOCK_OK);
        assert_int_equal(a, p.f0[f]);
    }
    // Whole blocks at once (flock_table_block_decode) equal F0 too.
    std::vector<int8_t> block(t.slice_states + 1, 7);
    for (uint32_t s = 0; s < t.slice_count; ++s) {
        assert_int_equal(flock_table_block_decode(&t, s, block.data()), FLOCK_OK);
        assert_memory_equal(block.data(), p.f0.data() + std::size_t{s} * t.slice_states, t.slice_states);
        assert_int_equal(block[t.slice_states], 7);  // nothing written past the block
    }
    assert_int_equal(flock_table_block_decode(&t, t.slice_count, block.data()), FLOCK_EINVAL);
    assert_int_equal(flock_table_block_decode(&t, 0, nullptr), FLOCK_EINVAL);
}

// ------------------------------------------------------------------ CRC

void test_crc32_matches_zlib(void**)
{
    const char* check = "123456789";
    uint32_t c = 0;
    assert_int_equal(flock_crc32(&c, check, 9), FLOCK_OK);
    assert_int_equal(c, 0xCBF43926u);  // the standard CRC-32 check value
    Bytes data(10007);
    for (std::size_t i = 0; i < data.size(); ++i) {
        data[i] = static_cast<uint8_t>(i * 7919u >> 3);
    }
    c = 0;
    flock_crc32(&c, data.data(), 5000);  // in two parts
    flock_crc32(&c, data.data() + 5000, data.size() - 5000);
    assert_int_equal(c, static_cast<uint32_t>(crc32(0L, data.data(), static_cast<uInt>(data.size()))));
    assert_int_equal(flock_crc32(nullptr, check, 9), FLOCK_EINVAL);
    assert_int_equal(flock_crc32(&c, nullptr, 1), FLOCK_EINVAL);
    assert_int_equal(flock_crc32(&c, nullptr, 0), FLOCK_OK);
}

// ------------------------------------------------------------------ round trips

void test_round_trip_smooth_all_codec_options(void**)
{
    const Policy p = smooth();
    for (int dedup = 0; dedup < 2; ++dedup) {
        for (int copy = 0; copy < 2; ++copy) {
            for (uint32_t r : {1u, 2u, 3u, 16u, 1000u}) {
                flockgen::TableCodecOptions o;
                o.dedup_slices = dedup != 0;
                o.copy_rows = copy != 0;
                o.checkpoint_rows = r;
                assert_round_trip(p, encode(p, o));
            }
        }
    }
}

void test_round_trip_noise_and_shapes(void**)
{
    // Noise (nothing to compress), one-row and one-column slices, long rows (runs > 63 values).
    const uint32_t shapes[][4] = {{13, 11, 4, 3}, {1, 9, 2, 3}, {9, 1, 2, 3}, {200, 3, 2, 3},
                                  {1, 1, 1, 1}, {130, 70, 2, 1}};
    for (const auto& s : shapes) {
        Policy n{fixture::small_grid(s[0], s[1], s[2], s[3]), {}};
        n.f0 = fixture::noise_policy(n.grid, 12345);
        assert_round_trip(n, encode(n));
        Policy m = smooth(s[0], s[1], s[2], s[3]);
        assert_round_trip(m, encode(m));
        flockgen::TableCodecOptions o;
        o.checkpoint_rows = 1;
        assert_round_trip(m, encode(m, o));
    }
    // Constant policy: every slice the same, one record, each row a single token.
    Policy c{fixture::small_grid(121, 121, 2, 1), {}};
    c.f0.assign(fixture::grid_size(c.grid), 0);
    const Bytes b = encode(c);
    assert_round_trip(c, b);
    flock_table_t t;
    assert_int_equal(open_bytes(b, &t), FLOCK_OK);
    assert_int_equal(t.record_count, 1u);
}

// 4-byte slice ids and checkpoints: forced, and where the writer needs them (more than 65536
// distinct slices; a record longer than 65535 bytes).
void test_wide_fields(void**)
{
    const Policy p = smooth(13, 40, 4, 3);
    flockgen::TableCodecOptions o;
    o.wide_fields = true;
    o.checkpoint_rows = 4;
    const Bytes b = encode(p, o);
    flock_table_t t;
    assert_int_equal(open_bytes(b, &t), FLOCK_OK);
    assert_int_equal(t.id_bytes, 4u);
    assert_int_equal(t.codec_words.rowrun.checkpoint_bytes, 4u);
    assert_round_trip(p, b);

    Policy many{fixture::small_grid(4, 4, 1000, 5), {}};  // 125,000 slices of 16 noisy states
    many.f0 = fixture::noise_policy(many.grid, 99);
    const Bytes bm = encode(many);
    assert_int_equal(open_bytes(bm, &t), FLOCK_OK);
    assert_true(t.record_count > 65536u);
    assert_int_equal(t.id_bytes, 4u);
    assert_round_trip(many, bm);

    Policy big{fixture::small_grid(330, 330, 1, 3), {}};  // slices of noise: ~70,000 tokens each
    big.f0 = fixture::noise_policy(big.grid, 5);
    flockgen::TableCodecOptions ob;
    ob.checkpoint_rows = 2;
    const Bytes bb = encode(big, ob);
    assert_int_equal(open_bytes(bb, &t), FLOCK_OK);
    assert_int_equal(t.codec_words.rowrun.checkpoint_bytes, 4u);
    assert_round_trip(big, bb);
}

void test_dedup_and_block_info(void**)
{
    const Policy p = smooth(13, 11, 4, 3);  // slices depend on (z3, z4) only: 4 * 3 distinct at most
    const Bytes b = encode(p);
    flock_table_t t;
    assert_int_equal(open_bytes(b, &t), FLOCK_OK);
    uint32_t count = 0;
    assert_int_equal(flock_table_block_count(&t, &count), FLOCK_OK);
    assert_int_equal(count, 4u * 27u);
    assert_true(t.record_count <= 12u);
    uint32_t hb, sb, rb, pb, cb;
    assert_int_equal(flock_table_layout(&t, &hb, &sb, &rb, &pb, &cb), FLOCK_OK);
    assert_int_equal(hb + sb + rb + pb + cb, b.size());
    assert_int_equal(rb, 4u * (t.record_count + 1u));
    // Blocks with equal contents share a record; distinct records do not overlap.
    std::vector<uint32_t> rec_bytes(t.record_count, 0);
    uint64_t sum = 0;
    for (uint32_t i = 0; i < count; ++i) {
        uint32_t first, n, off, bytes, rec;
        assert_int_equal(flock_table_block_info(&t, i, &first, &n, &off, &bytes), FLOCK_OK);
        assert_int_equal(flock_table_block_record(&t, i, &rec), FLOCK_OK);
        assert_int_equal(first, i * 13u * 11u);
        assert_int_equal(n, 13u * 11u);
        assert_true(off >= t.payload_offset && off + bytes <= t.payload_offset + t.payload_bytes);
        assert_true(rec < t.record_count);
        if (rec_bytes[rec] == 0) {
            rec_bytes[rec] = bytes;
            sum += bytes;
        }
        // Same z3, z4 => same contents => same record as the block with z5 = z6 = 0.
        const uint32_t base = i % 12u;
        uint32_t rec0;
        flock_table_block_record(&t, base, &rec0);
        assert_int_equal(rec, rec0);
    }
    assert_int_equal(sum, pb);
    uint32_t x;
    assert_int_equal(flock_table_block_info(&t, count, &x, &x, &x, &x), FLOCK_EINVAL);
    assert_int_equal(flock_table_block_info(nullptr, 0, &x, &x, &x, &x), FLOCK_EINVAL);
    assert_int_equal(flock_table_block_record(&t, count, &x), FLOCK_EINVAL);
    assert_int_equal(flock_table_layout(nullptr, &x, &x, &x, &x, &x), FLOCK_EINVAL);
    // Without dedup every slice has its own record.
    flockgen::TableCodecOptions o;
    o.dedup_slices = false;
    flock_table_t u;
    const Bytes nb = encode(p, o);
    assert_int_equal(open_bytes(nb, &u), FLOCK_OK);
    assert_int_equal(u.record_count, count);
    assert_true(nb.size() > b.size());
}

void test_header_carries_metadata(void**)
{
    const Policy p = smooth();
    const Bytes b = encode(p);
    flock_table_t t;
    assert_int_equal(open_bytes(b, &t), FLOCK_OK);
    const flockgen::TableMeta m = fixture::meta_for(p.grid);
    assert_memory_equal(&t.grid, &m.grid, sizeof m.grid);
    assert_true(t.cost.a_m == 40.0f && t.cost.b_m == 65.0f && t.cost.beta_per_m == 0.05f);
    assert_true(t.airspeed_mean_mps == 18.0 && t.airspeed_sigma_mps == 0.8);
    assert_true(t.step_s == 2.0 && t.gravity_mps2 == 9.81);
    assert_int_equal(t.horizon_k, 4u);
    assert_int_equal(t.samples_np, 100u);
    assert_true(t.seed == 0x0123456789ABCDEFull);
    assert_true(t.config_hash == 0xFEDCBA9876543210ull);
    assert_int_equal(t.format_version, FLOCK_TBL_FORMAT_VERSION);
    assert_int_equal(t.file_bytes, b.size());
    assert_int_equal(t.crc32, get32(b, b.size() - 4));
    // A larger buffer (flash partition) is fine: the table ends at file_bytes.
    Bytes bigger = b;
    bigger.resize(b.size() + 100, 0xFF);
    assert_int_equal(open_bytes(bigger, &t), FLOCK_OK);
    // No slot: the slot's bytes are zero, as in tables written before slots, and read as no slot.
    for (uint32_t i = FLOCK_TBL_OFF_SLOT_BEARING_RAD; i < FLOCK_TBL_OFF_RESERVED1; ++i) assert_int_equal(b[i], 0);
    assert_true(t.cost.slot_bearing_rad == 0.0f && t.cost.slot_width_rad == 0.0f);
    assert_false(flock_cost_has_slot(&t.cost));
}

// A slot travels in the header (docs/table-format.md) and changes nothing else.
void test_header_carries_a_slot(void**)
{
    const Policy p = smooth();
    flockgen::TableMeta m = fixture::meta_for(p.grid);
    m.cost.slot_bearing_rad = -FLOCK_PI_F;
    m.cost.slot_width_rad = 1.25f;
    const Bytes b = flockgen::TableWriter().encode(m, p.f0);
    const Bytes plain = encode(p);
    flock_table_t t;
    assert_int_equal(open_bytes(b, &t), FLOCK_OK);
    assert_true(t.cost.slot_bearing_rad == -FLOCK_PI_F && t.cost.slot_width_rad == 1.25f);
    assert_true(flock_cost_has_slot(&t.cost));
    assert_round_trip(p, b);
    float bearing = 0.0f, width = 0.0f;
    std::memcpy(&bearing, b.data() + FLOCK_TBL_OFF_SLOT_BEARING_RAD, 4);
    std::memcpy(&width, b.data() + FLOCK_TBL_OFF_SLOT_WIDTH_RAD, 4);
    assert_true(bearing == -FLOCK_PI_F && width == 1.25f);
    assert_int_equal(b.size(), plain.size());
    for (std::size_t i = 0; i < b.size() - FLOCK_TBL_CRC_BYTES; ++i) {
        if (i < FLOCK_TBL_OFF_SLOT_BEARING_RAD || i >= FLOCK_TBL_OFF_RESERVED1) assert_int_equal(b[i], plain[i]);
    }
    // The writer refuses a slot the reader would refuse.
    m.cost.slot_width_rad = 7.0f;
    bool threw = false;
    try {
        flockgen::TableWriter().encode(m, p.f0);
    } catch (const std::exception&) {
        threw = true;
    }
    assert_true(threw);
}

// The leader command model travels in the header (docs/table-format.md, offsets 212 and 240) and
// changes nothing else; a kind the format does not know is refused like any bad parameter.
void test_header_carries_the_leader_model(void**)
{
    const Policy p = smooth();
    flockgen::TableMeta m = fixture::meta_for(p.grid);
    m.leader_model = FLOCK_TBL_LEADER_ROWS;
    m.leader_model_hash = 0x8877665544332211ull;
    const Bytes b = flockgen::TableWriter().encode(m, p.f0);
    const Bytes plain = encode(p);
    flock_table_t t;
    assert_int_equal(open_bytes(b, &t), FLOCK_OK);
    assert_int_equal(t.leader_model, FLOCK_TBL_LEADER_ROWS);
    assert_true(t.leader_model_hash == 0x8877665544332211ull);
    assert_round_trip(p, b);
    assert_int_equal(get32(b, FLOCK_TBL_OFF_LEADER_MODEL), 2u);
    assert_int_equal(get32(b, FLOCK_TBL_OFF_LEADER_MODEL_HASH), 0x44332211u);
    assert_int_equal(get32(b, FLOCK_TBL_OFF_LEADER_MODEL_HASH + 4), 0x88776655u);
    assert_int_equal(b.size(), plain.size());
    for (std::size_t i = 0; i < b.size() - FLOCK_TBL_CRC_BYTES; ++i) {
        const bool kind = i >= FLOCK_TBL_OFF_LEADER_MODEL && i < FLOCK_TBL_OFF_LEADER_MODEL + 4;
        const bool hash = i >= FLOCK_TBL_OFF_LEADER_MODEL_HASH && i < FLOCK_TBL_OFF_RESERVED1;
        if (!kind && !hash) assert_int_equal(b[i], plain[i]);
    }
    // The uniform leader (the default) leaves both zero, as in tables written before them.
    assert_int_equal(open_bytes(plain, &t), FLOCK_OK);
    assert_int_equal(t.leader_model, 0u);
    assert_true(t.leader_model_hash == 0u);
    for (uint32_t kind : {3u, 0xFFFFFFFFu}) {
        Bytes bad = b;
        put32(bad, FLOCK_TBL_OFF_LEADER_MODEL, kind);
        fix_crc(bad);
        assert_int_equal(open_bytes(bad, &t), FLOCK_EPARAM);
    }
    // The writer refuses a kind the reader would refuse.
    m.leader_model = 3u;
    bool threw = false;
    try {
        flockgen::TableWriter().encode(m, p.f0);
    } catch (const std::exception&) {
        threw = true;
    }
    assert_true(threw);
}

void test_writer_rejects_bad_input(void**)
{
    Policy p = smooth();
    const flockgen::TableMeta m = fixture::meta_for(p.grid);
    std::vector<int8_t> f = p.f0;
    f[17] = 2;
    bool threw = false;
    try {
        flockgen::TableWriter().encode(m, f);
    } catch (const flockgen::Error&) {
        threw = true;
    }
    assert_true(threw);
    // -1 where the follower's roll is already at the lowest command.
    f = p.f0;
    f[0] = -1;  // flat 0 has i4 = 0
    threw = false;
    try {
        flockgen::TableWriter().encode(m, f);
    } catch (const flockgen::Error&) {
        threw = true;
    }
    assert_true(threw);
    f.pop_back();
    threw = false;
    try {
        flockgen::TableWriter().encode(m, f);
    } catch (const flockgen::Error&) {
        threw = true;
    }
    assert_true(threw);
    // A parameter outside its limit (flock/policy_meta.h) is named before anything is encoded.
    flockgen::TableMeta bad = m;
    bad.airspeed_mean_mps = 250.0;
    std::string what;
    try {
        flockgen::TableWriter().encode(bad, p.f0);
    } catch (const flockgen::Error& e) {
        what = e.what();
    }
    assert_non_null(std::strstr(what.c_str(), "airspeed_mean_mps = 250 must be in (0, 200] m/s"));
    bad = m;
    bad.horizon_k = 0;
    what.clear();
    try {
        flockgen::TableWriter().encode(bad, p.f0);
    } catch (const flockgen::Error& e) {
        what = e.what();
    }
    assert_non_null(std::strstr(what.c_str(), "horizon_k = 0 must be >= 1"));
}

// ------------------------------------------------------------------ codec 2

flockgen::TableCodecOptions codec2(uint32_t budget = FLOCK_TBL_C2_DEFAULT_BUDGET)
{
    flockgen::TableCodecOptions o;
    o.codec = FLOCK_TBL_CODEC_EDGE;
    o.decision_budget = budget;
    return o;
}

// Decisions of the costliest group (flock_table_worst_lookup), checked against the header's B.
uint32_t worst_decisions(const flock_table_t& t)
{
    uint32_t flat = 0, symbols = 0;
    assert_int_equal(flock_table_worst_lookup(&t, &flat, &symbols), FLOCK_OK);
    assert_true(flat < t.n_states);
    assert_true(symbols >= 1 && symbols <= t.codec_words.edge.decision_budget);
    return symbols;
}

void test_codec2_round_trip_shapes_and_budgets(void**)
{
    const uint32_t shapes[][4] = {{13, 11, 4, 3}, {1, 9, 2, 3}, {9, 1, 2, 3}, {200, 3, 2, 3},
                                  {1, 1, 1, 1},   {130, 70, 2, 1}, {256, 6, 1, 3}, {16, 300, 1, 3}};
    for (const auto& sh : shapes) {
        Policy n{fixture::small_grid(sh[0], sh[1], sh[2], sh[3]), {}};
        n.f0 = fixture::noise_policy(n.grid, 777);
        Policy m = smooth(sh[0], sh[1], sh[2], sh[3]);
        for (uint32_t budget : {1u, 8u, 64u, 256u, 65535u}) {
            for (const Policy* p : {&n, &m}) {
                const Bytes b = encode(*p, codec2(budget));
                flock_table_t t;
                assert_int_equal(open_bytes(b, &t), FLOCK_OK);
                assert_int_equal(t.codec, FLOCK_TBL_CODEC_EDGE);
                assert_round_trip(*p, b);
                // B is the costliest group; a group exceeds the budget only when it is one row.
                assert_int_equal(worst_decisions(t), t.codec_words.edge.decision_budget);
                if (sh[0] <= 16 && budget >= 64) {
                    assert_true(t.codec_words.edge.decision_budget <= budget);
                }
            }
        }
    }
    // Constant policy: one record, one group, one decision per row.
    Policy c{fixture::small_grid(121, 121, 2, 1), {}};
    c.f0.assign(fixture::grid_size(c.grid), 0);
    const Bytes b = encode(c, codec2());
    assert_round_trip(c, b);
    flock_table_t t;
    assert_int_equal(open_bytes(b, &t), FLOCK_OK);
    assert_int_equal(t.record_count, 1u);
    assert_true(b.size() < 300);
}

void test_codec2_smaller_than_codec1_and_same_policy(void**)
{
    const Policy p = smooth(121, 121, 6, 3);
    const Bytes b1 = encode(p);
    const Bytes b2 = encode(p, codec2());
    assert_true(b2.size() < b1.size());
    flock_table_t t1, t2;
    assert_int_equal(open_bytes(b1, &t1), FLOCK_OK);
    assert_int_equal(open_bytes(b2, &t2), FLOCK_OK);
    assert_int_equal(t1.record_count, t2.record_count);  // same slice deduplication
    assert_true(t2.codec_words.edge.decision_budget <= FLOCK_TBL_C2_DEFAULT_BUDGET);
    for (uint32_t f = 0; f < t1.n_states; ++f) {
        int8_t a1 = 5, a2 = 6;
        flock_table_action(&t1, f, &a1);
        flock_table_action(&t2, f, &a2);
        assert_int_equal(a1, a2);
    }
}

void test_codec2_wide_fields_and_limits(void**)
{
    const Policy p = smooth(13, 40, 4, 3);
    flockgen::TableCodecOptions o = codec2(16);
    o.wide_fields = true;
    const Bytes b = encode(p, o);
    flock_table_t t;
    assert_int_equal(open_bytes(b, &t), FLOCK_OK);
    assert_int_equal(t.id_bytes, 4u);
    assert_int_equal(t.codec_words.edge.offset_bytes, 4u);
    assert_round_trip(p, b);
    // More than 30 groups in a record (group count escape), rows wider than a byte (n2 > 256),
    // a record longer than 65535 bytes (4-byte group offsets).
    Policy big{fixture::small_grid(256, 700, 1, 3), {}};
    big.f0 = fixture::noise_policy(big.grid, 3);
    const Bytes bb = encode(big, codec2(64));
    assert_int_equal(open_bytes(bb, &t), FLOCK_OK);
    assert_int_equal(t.codec_words.edge.offset_bytes, 4u);
    assert_round_trip(big, bb);
    // n1 above FLOCK_TBL_C2_MAX_N1: the writer refuses, the reader rejects the header.
    Policy wide = smooth(257, 3, 2, 3);
    bool threw = false;
    try {
        encode(wide, codec2());
    } catch (const flockgen::Error&) {
        threw = true;
    }
    assert_true(threw);
    Bytes w = encode(wide);  // codec 1, relabelled as codec 2
    put32(w, FLOCK_TBL_OFF_CODEC, FLOCK_TBL_CODEC_EDGE);
    fix_crc(w);
    assert_int_equal(open_bytes(w, &t), FLOCK_EHEADER);
    // Writer options out of range.
    threw = false;
    try {
        flockgen::TableCodecOptions bad = codec2(0);
        flockgen::TableWriter{bad};
    } catch (const flockgen::Error&) {
        threw = true;
    }
    assert_true(threw);
}

// B, the bound of the header, is checked against every group: one decision less fails open.
void test_codec2_bound_is_checked(void**)
{
    const Policy p = smooth(30, 20, 4, 3);
    Bytes b = encode(p, codec2(40));
    flock_table_t t;
    assert_int_equal(open_bytes(b, &t), FLOCK_OK);
    const uint32_t bound = t.codec_words.edge.decision_budget;
    assert_true(bound >= 2 && bound <= 40);
    put32(b, FLOCK_TBL_OFF_CHECKPOINT_ROWS, bound - 1);
    fix_crc(b);
    assert_int_equal(open_bytes(b, &t), FLOCK_EPAYLOAD);
    put32(b, FLOCK_TBL_OFF_CHECKPOINT_ROWS, bound + 1000);  // a looser bound is still true
    fix_crc(b);
    assert_int_equal(open_bytes(b, &t), FLOCK_OK);
    put32(b, FLOCK_TBL_OFF_CHECKPOINT_ROWS, 0);
    fix_crc(b);
    assert_int_equal(open_bytes(b, &t), FLOCK_EHEADER);
}

// Every index or payload byte of a codec-2 table changed (valid CRC): open rejects it with an
// index or payload error, or accepts a well-formed policy whose every lookup returns -1/0/+1
// (reads stay inside the buffer: checked by ASan).
void test_codec2_mutations_with_valid_crc(void**)
{
    const Policy p = smooth(13, 11, 4, 3);
    const Bytes b = encode(p, codec2(32));
    flock_table_t t;
    assert_int_equal(open_bytes(b, &t), FLOCK_OK);
    int rejected = 0, accepted = 0;
    for (std::size_t i = t.slice_index_offset; i + 4 < b.size(); ++i) {
        for (uint8_t v : {uint8_t{0x00}, uint8_t{0x01}, uint8_t{0x3F}, uint8_t{0x80}, uint8_t{0xFF}}) {
            Bytes c = b;
            if (c[i] == v) {
                continue;
            }
            c[i] = v;
            fix_crc(c);
            flock_table_t u;
            const int st = open_bytes(c, &u);
            if (st == FLOCK_OK) {
                ++accepted;
                for (uint32_t f = 0; f < u.n_states; ++f) {
                    int8_t a = 9;
                    assert_int_equal(flock_table_action(&u, f, &a), FLOCK_OK);
                    assert_true(a >= -1 && a <= 1);
                }
            } else {
                ++rejected;
                if (st != FLOCK_EOFFSET && st != FLOCK_EPAYLOAD) {
                    fail_msg("byte %zu = 0x%02x: got %d (%s)", i, v, st, flock_strerror(st));
                }
            }
        }
    }
    assert_true(rejected > accepted);
    // Cut or extended records: a group's bytes are all used and trimmed.
    Bytes c = b;
    const uint32_t last = get32(c, t.record_index_offset + 4 * t.record_count);
    put32(c, t.record_index_offset + 4 * (t.record_count - 1), last);  // empty last record
    fix_crc(c);
    assert_int_equal(open_bytes(c, &t), FLOCK_EPAYLOAD);
}

// A slice at the lowest command that holds -1 (here: pointed at another slice's record).
void test_codec2_action_leaving_the_command_axis_is_rejected(void**)
{
    Policy p = smooth(13, 11, 4, 3);
    const std::size_t ss = std::size_t{13} * 11;
    const std::size_t s1 = 4;  // i3 = 0, i4 = 1: may hold -1
    for (std::size_t f = 0; f < ss; ++f) {
        p.f0[s1 * ss + f] = -1;
    }
    flockgen::TableCodecOptions o = codec2();
    o.wide_fields = true;  // 4-byte ids: easy to rewrite
    Bytes b = encode(p, o);
    flock_table_t t;
    assert_int_equal(open_bytes(b, &t), FLOCK_OK);
    uint32_t rec = 0;
    assert_int_equal(flock_table_block_record(&t, s1, &rec), FLOCK_OK);
    put32(b, t.slice_index_offset, rec);  // slice 0 (i4 = 0) now decodes to all -1
    fix_crc(b);
    assert_int_equal(open_bytes(b, &t), FLOCK_EPAYLOAD);
}

void test_codec2_decide_matches_codec1(void**)
{
    const Policy p = smooth(21, 21, 8, 5);
    const Bytes b1 = encode(p), b2 = encode(p, codec2(24));
    flock_table_t t1, t2;
    assert_int_equal(open_bytes(b1, &t1), FLOCK_OK);
    assert_int_equal(open_bytes(b2, &t2), FLOCK_OK);
    uint32_t seed = 12345;
    const auto rnd = [&seed](float lo, float hi) {
        seed = seed * 1664525u + 1013904223u;
        return lo + (hi - lo) * static_cast<float>(seed >> 8) / 16777216.0f;
    };
    for (int k = 0; k < 20000; ++k) {
        const flock_aircraft_t leader{rnd(-500, 500), rnd(-500, 500), rnd(-3, 3), rnd(-0.6f, 0.6f), 18.0f, 0.0f};
        const flock_aircraft_t follower{leader.x_m + rnd(-120, 120), leader.y_m + rnd(-120, 120), rnd(-3, 3),
                                        rnd(-0.6f, 0.6f), 18.0f, 0.0f};
        const float prev = rnd(-0.6f, 0.6f);
        flock_decision_t d1, d2;
        const int s1 = flock_table_decide(&t1, &leader, &follower, prev, &d1);
        const int s2 = flock_table_decide(&t2, &leader, &follower, prev, &d2);
        assert_int_equal(s1, s2);
        if (s1 >= 0) {
            assert_int_equal(d1.flat, d2.flat);
            assert_int_equal(d1.action, d2.action);
            assert_true(d1.roll_cmd_rad == d2.roll_cmd_rad);
        }
    }
    // The costliest lookup of codec 1 too: the longest checkpoint group, in tokens.
    uint32_t flat = 0, symbols = 0;
    assert_int_equal(flock_table_worst_lookup(&t1, &flat, &symbols), FLOCK_OK);
    assert_true(symbols >= 1 && flat < t1.n_states);
    assert_int_equal(flock_table_worst_lookup(nullptr, &flat, &symbols), FLOCK_EINVAL);
}

// ------------------------------------------------------------------ corruption

void test_open_bad_arguments(void**)
{
    const Bytes b = encode(smooth());
    flock_table_t t;
    assert_int_equal(flock_table_open(nullptr, b.data(), b.size()), FLOCK_EINVAL);
    assert_int_equal(flock_table_open(&t, nullptr, b.size()), FLOCK_EINVAL);
    // An unopened (zeroed) table object is refused by every call.
    flock_table_t z;
    std::memset(&z, 0, sizeof z);
    int8_t a;
    uint32_t idx[FLOCK_DIMS] = {0, 0, 0, 0, 0, 0};
    assert_int_equal(flock_table_action(&z, 0, &a), FLOCK_EINVAL);
    assert_int_equal(flock_table_lookup(&z, idx, &a), FLOCK_EINVAL);
    uint32_t c;
    assert_int_equal(flock_table_block_count(&z, &c), FLOCK_EINVAL);
    assert_int_equal(open_bytes(b, &t), FLOCK_OK);
    assert_int_equal(flock_table_action(&t, t.n_states, &a), FLOCK_EINVAL);
    assert_int_equal(flock_table_action(&t, 0, nullptr), FLOCK_EINVAL);
    idx[2] = t.grid.axis[2].count;
    assert_int_equal(flock_table_lookup(&t, idx, &a), FLOCK_EINVAL);
}

void test_truncation_at_every_length(void**)
{
    const Bytes b = encode(smooth());
    for (std::size_t n = 0; n < b.size(); ++n) {
        Bytes cut(b.begin(), b.begin() + static_cast<std::ptrdiff_t>(n));  // exact-size heap copy for ASan
        flock_table_t t;
        std::memset(&t, 0xA5, sizeof t);
        const flock_table_t before = t;
        const int st = flock_table_open(&t, n ? cut.data() : b.data(), n);  // size 0: any non-NULL pointer
        if (st != FLOCK_ETRUNC) {
            fail_msg("length %zu: %d (%s)", n, st, flock_strerror(st));
        }
        assert_memory_equal(&t, &before, sizeof t);  // untouched on error
    }
}

void test_wrong_magic_and_version(void**)
{
    const Bytes b = encode(smooth());
    flock_table_t t;
    for (std::size_t i = 0; i < FLOCK_TBL_MAGIC_BYTES; ++i) {
        Bytes c = b;
        c[i] ^= 0x20;
        fix_crc(c);
        assert_int_equal(open_bytes(c, &t), FLOCK_EMAGIC);
    }
    const char text[] = "hello, this is not a table";
    assert_int_equal(flock_table_open(&t, text, sizeof text), FLOCK_EMAGIC);
    Bytes c = b;
    put32(c, FLOCK_TBL_OFF_FORMAT_VERSION, 2);
    fix_crc(c);
    assert_int_equal(open_bytes(c, &t), FLOCK_EVERSION);
    put32(c, FLOCK_TBL_OFF_FORMAT_VERSION, 0);
    assert_int_equal(open_bytes(c, &t), FLOCK_EVERSION);
}

// One header field set to a bad value (CRC fixed, so the field check itself is tested).
struct FieldCase {
    const char* name;
    std::size_t offset;
    int kind;  // 0 uint32, 1 float32, 2 float64
    double value;
    int expect;
};

void test_every_header_field_out_of_range(void**)
{
    const Policy p = smooth();
    const Bytes b = encode(p);
    flock_table_t t;
    assert_int_equal(open_bytes(b, &t), FLOCK_OK);
    const double nan = std::nan("");
    const double inf = HUGE_VAL;
    const std::size_t g = FLOCK_TBL_OFF_GRID;
    const std::size_t ax = FLOCK_TBL_GRID_AXIS_BYTES;
    const FieldCase cases[] = {
        {"header_bytes", FLOCK_TBL_OFF_HEADER_BYTES, 0, 255, FLOCK_EHEADER},
        {"header_bytes", FLOCK_TBL_OFF_HEADER_BYTES, 0, 512, FLOCK_EHEADER},
        {"codec", FLOCK_TBL_OFF_CODEC, 0, 0, FLOCK_EHEADER},
        {"codec", FLOCK_TBL_OFF_CODEC, 0, 3, FLOCK_EHEADER},
        {"codec", FLOCK_TBL_OFF_CODEC, 0, 2, FLOCK_EPAYLOAD},  // codec-1 records do not decode as codec 2
        {"flags", FLOCK_TBL_OFF_FLAGS, 0, 1, FLOCK_EHEADER},
        {"checkpoint_rows", FLOCK_TBL_OFF_CHECKPOINT_ROWS, 0, 0, FLOCK_EHEADER},
        {"checkpoint_rows", FLOCK_TBL_OFF_CHECKPOINT_ROWS, 0, 65536, FLOCK_EHEADER},
        {"checkpoint_rows", FLOCK_TBL_OFF_CHECKPOINT_ROWS, 0, 5, FLOCK_EPAYLOAD},
        {"ckpt_bytes", FLOCK_TBL_OFF_CKPT_BYTES, 0, 3, FLOCK_EHEADER},
        {"ckpt_bytes", FLOCK_TBL_OFF_CKPT_BYTES, 0, 0, FLOCK_EHEADER},
        {"id_bytes", FLOCK_TBL_OFF_ID_BYTES, 0, 1, FLOCK_EHEADER},
        {"id_bytes", FLOCK_TBL_OFF_ID_BYTES, 0, 4, FLOCK_EOFFSET},
        {"slice_count", FLOCK_TBL_OFF_SLICE_COUNT, 0, 4 * 27 + 1, FLOCK_EHEADER},
        {"slice_count", FLOCK_TBL_OFF_SLICE_COUNT, 0, 0, FLOCK_EHEADER},
        {"record_count", FLOCK_TBL_OFF_RECORD_COUNT, 0, 0, FLOCK_EHEADER},
        {"record_count", FLOCK_TBL_OFF_RECORD_COUNT, 0, 4 * 27 + 1, FLOCK_EHEADER},
        {"record_count", FLOCK_TBL_OFF_RECORD_COUNT, 0, static_cast<double>(t.record_count + 1), FLOCK_EOFFSET},
        {"slice_index_offset", FLOCK_TBL_OFF_SLICE_INDEX_OFFSET, 0, 260, FLOCK_EOFFSET},
        {"record_index_offset", FLOCK_TBL_OFF_RECORD_INDEX_OFFSET, 0, static_cast<double>(t.record_index_offset + 4),
         FLOCK_EOFFSET},
        {"payload_offset", FLOCK_TBL_OFF_PAYLOAD_OFFSET, 0, 0xFFFFFFF0u, FLOCK_EOFFSET},
        {"payload_bytes", FLOCK_TBL_OFF_PAYLOAD_BYTES, 0, static_cast<double>(t.payload_bytes - 1), FLOCK_EOFFSET},
        {"payload_bytes", FLOCK_TBL_OFF_PAYLOAD_BYTES, 0, 0xFFFFFFFFu, FLOCK_EOFFSET},
        {"grid z1 step", g + 4, 1, 0.0, FLOCK_EGRID},
        {"grid z1 step", g + 4, 1, nan, FLOCK_EGRID},
        {"grid z1 first", g, 1, inf, FLOCK_EGRID},
        {"grid z1 count", g + 8, 0, 0, FLOCK_EGRID},
        {"grid z1 count", g + 8, 0, 65537, FLOCK_EGRID},
        {"grid z2 count", g + ax + 8, 0, 12, FLOCK_EPAYLOAD},  // valid grid, records one row short
        {"grid z1 wraps", g + 12, 0, 1, FLOCK_EGRID},
        {"grid z3 wraps", g + 2 * ax + 12, 0, 0, FLOCK_EGRID},
        {"grid z3 step", g + 2 * ax + 4, 1, 1.0, FLOCK_EGRID},
        {"grid z4 count", g + 3 * ax + 8, 0, 5, FLOCK_EGRID},
        {"grid z6 first", g + 5 * ax, 1, 0.1, FLOCK_EGRID},
        {"grid z2 count", g + ax + 8, 0, 70000, FLOCK_EGRID},
        {"a_m", FLOCK_TBL_OFF_A_M, 1, -1.0, FLOCK_EPARAM},
        {"a_m", FLOCK_TBL_OFF_A_M, 1, 70.0, FLOCK_EPARAM},
        {"b_m", FLOCK_TBL_OFF_B_M, 1, nan, FLOCK_EPARAM},
        {"beta_per_m", FLOCK_TBL_OFF_BETA_PER_M, 1, -0.5, FLOCK_EPARAM},
        {"slot_width_rad", FLOCK_TBL_OFF_SLOT_WIDTH_RAD, 1, -0.5, FLOCK_EPARAM},
        {"slot_width_rad", FLOCK_TBL_OFF_SLOT_WIDTH_RAD, 1, 6.3, FLOCK_EPARAM},
        {"slot_width_rad", FLOCK_TBL_OFF_SLOT_WIDTH_RAD, 1, nan, FLOCK_EPARAM},
        {"slot_bearing_rad", FLOCK_TBL_OFF_SLOT_BEARING_RAD, 1, 3.5, FLOCK_EPARAM},
        {"slot_bearing_rad", FLOCK_TBL_OFF_SLOT_BEARING_RAD, 1, inf, FLOCK_EPARAM},
        {"horizon_k", FLOCK_TBL_OFF_HORIZON_K, 0, 0, FLOCK_EPARAM},
        {"samples_np", FLOCK_TBL_OFF_SAMPLES_NP, 0, 0, FLOCK_EPARAM},
        {"airspeed_mean_mps", FLOCK_TBL_OFF_AIRSPEED_MEAN_MPS, 2, 0.0, FLOCK_EPARAM},
        {"airspeed_mean_mps", FLOCK_TBL_OFF_AIRSPEED_MEAN_MPS, 2, -18.0, FLOCK_EPARAM},
        {"airspeed_mean_mps", FLOCK_TBL_OFF_AIRSPEED_MEAN_MPS, 2, 201.0, FLOCK_EPARAM},
        {"airspeed_mean_mps", FLOCK_TBL_OFF_AIRSPEED_MEAN_MPS, 2, nan, FLOCK_EPARAM},
        {"airspeed_sigma_mps", FLOCK_TBL_OFF_AIRSPEED_SIGMA_MPS, 2, -0.1, FLOCK_EPARAM},
        {"airspeed_sigma_mps", FLOCK_TBL_OFF_AIRSPEED_SIGMA_MPS, 2, inf, FLOCK_EPARAM},
        {"step_s", FLOCK_TBL_OFF_STEP_S, 2, 0.0, FLOCK_EPARAM},
        {"step_s", FLOCK_TBL_OFF_STEP_S, 2, 4000.0, FLOCK_EPARAM},
        {"gravity_mps2", FLOCK_TBL_OFF_GRAVITY_MPS2, 2, -9.81, FLOCK_EPARAM},
        {"gravity_mps2", FLOCK_TBL_OFF_GRAVITY_MPS2, 2, 1000.0, FLOCK_EPARAM},
        {"leader_model", FLOCK_TBL_OFF_LEADER_MODEL, 0, 3, FLOCK_EPARAM},
        {"reserved1", FLOCK_TBL_OFF_RESERVED1, 0, 1, FLOCK_EHEADER},
        {"reserved1 end", FLOCK_TBL_OFF_RESERVED1 + FLOCK_TBL_RESERVED1_BYTES - 4, 0, 0x01000000u,
         FLOCK_EHEADER},
    };
    for (const FieldCase& c : cases) {
        Bytes m = b;
        if (c.kind == 0) {
            put32(m, c.offset, static_cast<uint32_t>(c.value));
        } else if (c.kind == 1) {
            put_f32(m, c.offset, static_cast<float>(c.value));
        } else {
            put_f64(m, c.offset, c.value);
        }
        fix_crc(m);
        flock_table_t out;
        const int st = open_bytes(m, &out);
        if (st != c.expect) {
            fail_msg("%s = %g: got %d (%s), want %d (%s)", c.name, c.value, st, flock_strerror(st), c.expect,
                     flock_strerror(c.expect));
        }
    }
    // file_bytes: smaller than a header + CRC, larger than the buffer, or moved (then the CRC is elsewhere).
    Bytes m = b;
    put32(m, FLOCK_TBL_OFF_FILE_BYTES, 100);
    assert_int_equal(open_bytes(m, &t), FLOCK_EHEADER);
    put32(m, FLOCK_TBL_OFF_FILE_BYTES, static_cast<uint32_t>(b.size() + 1));
    assert_int_equal(open_bytes(m, &t), FLOCK_ETRUNC);
    m.push_back(0);
    fix_crc(m);
    assert_int_equal(open_bytes(m, &t), FLOCK_EOFFSET);
}

void test_flipped_bytes_fail_with_the_right_error(void**)
{
    const Bytes b = encode(smooth());
    for (std::size_t i = 0; i < b.size(); ++i) {
        for (uint8_t mask : {uint8_t{0x01}, uint8_t{0x80}, uint8_t{0xFF}}) {
            Bytes c = b;
            c[i] ^= mask;
            flock_table_t t;
            const int st = open_bytes(c, &t);
            int want = FLOCK_ECRC;
            if (i < FLOCK_TBL_OFF_FORMAT_VERSION) {
                want = FLOCK_EMAGIC;
            } else if (i < FLOCK_TBL_OFF_HEADER_BYTES) {
                want = FLOCK_EVERSION;
            } else if (i < FLOCK_TBL_OFF_FILE_BYTES) {
                want = FLOCK_EHEADER;
            } else if (i < FLOCK_TBL_OFF_FILE_BYTES + 4) {
                // a larger size is truncation, a smaller one moves the CRC (or undercuts the header)
                want = get32(c, FLOCK_TBL_OFF_FILE_BYTES) > c.size()
                           ? FLOCK_ETRUNC
                           : (get32(c, FLOCK_TBL_OFF_FILE_BYTES) < 260 ? FLOCK_EHEADER : FLOCK_ECRC);
            }
            if (st != want) {
                fail_msg("byte %zu ^ 0x%02x: got %d (%s), want %d", i, mask, st, flock_strerror(st), want);
            }
        }
    }
}

// Index and payload bytes changed with a valid CRC: open either accepts (and every
// lookup returns -1/0/+1 within bounds, checked by ASan) or fails with an index/payload error.
void test_index_and_payload_mutations_with_valid_crc(void**)
{
    const Policy p = smooth();
    const Bytes b = encode(p);
    flock_table_t t;
    assert_int_equal(open_bytes(b, &t), FLOCK_OK);
    int rejected = 0;
    for (std::size_t i = t.slice_index_offset; i + 4 < b.size(); ++i) {
        for (uint8_t v : {uint8_t{0x00}, uint8_t{0x3F}, uint8_t{0x41}, uint8_t{0xC1}, uint8_t{0xFF}}) {
            Bytes c = b;
            if (c[i] == v) {
                continue;
            }
            c[i] = v;
            fix_crc(c);
            flock_table_t u;
            const int st = open_bytes(c, &u);
            if (st == FLOCK_OK) {
                for (uint32_t f = 0; f < u.n_states; ++f) {
                    int8_t a = 9;
                    assert_int_equal(flock_table_action(&u, f, &a), FLOCK_OK);
                    assert_true(a >= -1 && a <= 1);
                }
            } else {
                ++rejected;
                if (st != FLOCK_EOFFSET && st != FLOCK_EPAYLOAD) {
                    fail_msg("byte %zu = 0x%02x: got %d (%s)", i, v, st, flock_strerror(st));
                }
            }
        }
    }
    assert_true(rejected > 0);
}

void test_action_leaving_the_command_axis_is_rejected(void**)
{
    Policy p = smooth();
    // Slice 0 has i4 = 0: make it all +1 so its record is literal runs of kind 2.
    const std::size_t ss = std::size_t{p.grid.axis[0].count} * p.grid.axis[1].count;
    for (std::size_t f = 0; f < ss; ++f) {
        p.f0[f] = 1;
    }
    Bytes b = encode(p);
    flock_table_t t;
    assert_int_equal(open_bytes(b, &t), FLOCK_OK);
    uint32_t off = 0, bytes = 0;
    assert_int_equal(flock_table_block_info(&t, 0, nullptr, nullptr, &off, &bytes), FLOCK_OK);
    const uint32_t nck = (p.grid.axis[1].count - 1) / t.codec_words.rowrun.checkpoint_rows;
    const std::size_t code = off + nck * t.codec_words.rowrun.checkpoint_bytes;
    assert_int_equal(b[code] >> 6, 2);  // a "+1" token
    b[code] = static_cast<uint8_t>(b[code] & 0x3F);  // now "-1" at the lowest roll
    fix_crc(b);
    assert_int_equal(open_bytes(b, &t), FLOCK_EPAYLOAD);
}

// ------------------------------------------------------------------ decide

flock_aircraft_t aircraft(float x, float y, float heading, float roll, float cmd)
{
    return flock_aircraft_t{x, y, heading, roll, 18.0f, cmd};
}

const float kDeg = FLOCK_DEG_TO_RAD_F;

struct DecideFixture {
    Policy p;
    Bytes bytes;
    flock_table_t t;
};

// Paper-like command axis (7 values, -30..30 deg), policy: +1 ahead of the leader
// (z1 > 0), -1 behind, 0 at z1 = 0 (kept on the axis).
DecideFixture decide_fixture()
{
    DecideFixture d;
    d.p.grid = fixture::small_grid(21, 21, 24, 7);
    d.p.f0.resize(fixture::grid_size(d.p.grid));
    uint32_t idx[FLOCK_DIMS];
    for (uint32_t f = 0; f < d.p.f0.size(); ++f) {
        flock_grid_unflatten(&d.p.grid, f, idx);
        const int8_t a = idx[0] > 10 ? int8_t{1} : (idx[0] < 10 ? int8_t{-1} : int8_t{0});
        d.p.f0[f] = fixture::legal(a, idx[3], 7);
    }
    d.bytes = encode(d.p);
    assert_int_equal(open_bytes(d.bytes, &d.t), FLOCK_OK);
    return d;
}

void test_decide_full_path(void**)
{
    DecideFixture d = decide_fixture();
    // Leader at the origin heading east (z1 = east), follower 50 m ahead, 20 m to the left.
    const flock_aircraft_t leader = aircraft(0, 0, 0, 0, 0);
    flock_aircraft_t follower = aircraft(50, 20, 0.1f, 0, 0);
    flock_decision_t out;
    assert_int_equal(flock_table_decide(&d.t, &leader, &follower, 0.0f, &out), FLOCK_OK);
    assert_int_equal(out.action, 1);
    assert_float_equal(out.roll_cmd_rad, 10.0f * kDeg, 1e-6f);
    assert_int_equal(out.rate_limited, 0u);
    assert_int_equal(out.clamped_mask, 0u);
    assert_float_equal(out.z[0], 50.0f, 1e-3f);
    assert_float_equal(out.z[1], 20.0f, 1e-3f);
    assert_int_equal(out.idx[0], 15u);  // -100 + 15 * 10 = 50
    assert_int_equal(out.idx[1], 12u);
    assert_int_equal(out.idx[3], 3u);   // roll 0 = index 3 of -30..30
    uint32_t flat;
    assert_int_equal(flock_grid_flat_index(&d.t.grid, out.idx, &flat), FLOCK_OK);
    assert_int_equal(out.flat, flat);
    float g;
    assert_int_equal(flock_cost(&d.t.cost, out.z, &g, nullptr, nullptr), FLOCK_OK);
    assert_true(out.cost_g == g);

    // Behind the leader, banked right at 20 deg: action -1 gives 10 deg.
    follower = aircraft(-50, 20, 0, 20.0f * kDeg, 20.0f * kDeg);
    assert_int_equal(flock_table_decide(&d.t, &leader, &follower, 20.0f * kDeg, &out), FLOCK_OK);
    assert_int_equal(out.action, -1);
    assert_float_equal(out.roll_cmd_rad, 10.0f * kDeg, 1e-6f);
    // Exactly abreast: action 0 keeps the quantized roll (23 deg rounds to 20).
    follower = aircraft(0, 20, 0, 23.0f * kDeg, 20.0f * kDeg);
    assert_int_equal(flock_table_decide(&d.t, &leader, &follower, 20.0f * kDeg, &out), FLOCK_OK);
    assert_int_equal(out.action, 0);
    assert_float_equal(out.roll_cmd_rad, 20.0f * kDeg, 1e-6f);
}

void test_decide_agrees_with_lookup_everywhere(void**)
{
    DecideFixture d = decide_fixture();
    uint64_t s = 99;
    for (int n = 0; n < 20000; ++n) {
        auto u = [&s](float lo, float hi) {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            return lo + (hi - lo) * static_cast<float>(static_cast<double>(s >> 40) / 16777216.0);
        };
        const flock_aircraft_t l = aircraft(u(-500, 500), u(-500, 500), u(-7, 7), u(-0.6f, 0.6f), u(-0.6f, 0.6f));
        const flock_aircraft_t f = aircraft(u(-500, 500), u(-500, 500), u(-7, 7), u(-0.6f, 0.6f), u(-0.6f, 0.6f));
        const float prev = u(-0.6f, 0.6f);
        flock_decision_t out;
        const int st = flock_table_decide(&d.t, &l, &f, prev, &out);
        assert_true(st == FLOCK_OK || st == FLOCK_CLAMPED);
        float z[FLOCK_DIMS];
        uint32_t idx[FLOCK_DIMS], mask;
        assert_int_equal(flock_relative_state(&l, &f, z), FLOCK_OK);
        assert_int_equal(flock_quantize(&d.t.grid, z, idx, &mask), st);
        assert_memory_equal(idx, out.idx, sizeof idx);
        assert_int_equal(mask, out.clamped_mask);
        int8_t a;
        assert_int_equal(flock_table_lookup(&d.t, idx, &a), FLOCK_OK);
        assert_int_equal(a, out.action);
        // The command never moves more than one step (10 deg) from the previous one.
        assert_true(std::fabs(out.roll_cmd_rad - prev) <= 10.0f * kDeg * (1.0f + 2e-4f));
        const float unlimited = d.t.grid.axis[3].first + static_cast<float>(static_cast<int>(idx[3]) + a) * d.t.grid.axis[3].step;
        if (out.rate_limited) {
            assert_true(std::fabs(unlimited - prev) > 10.0f * kDeg);
        } else {
            assert_true(out.roll_cmd_rad == unlimited);
        }
    }
}

void test_decide_rate_limit(void**)
{
    DecideFixture d = decide_fixture();
    const flock_aircraft_t leader = aircraft(0, 0, 0, 0, 0);
    const flock_aircraft_t follower = aircraft(50, 0, 0, 0, 0);  // ahead: +1, target command 10 deg
    flock_decision_t out;
    // Previous command -10 deg: 10 deg would be a 20 deg step; limited to 0 deg.
    assert_int_equal(flock_table_decide(&d.t, &leader, &follower, -10.0f * kDeg, &out), FLOCK_OK);
    assert_int_equal(out.rate_limited, 1u);
    assert_float_equal(out.roll_cmd_rad, 0.0f, 1e-6f);
    // Previous 30 deg: limited to 20 deg from above.
    assert_int_equal(flock_table_decide(&d.t, &leader, &follower, 30.0f * kDeg, &out), FLOCK_OK);
    assert_int_equal(out.rate_limited, 1u);
    assert_float_equal(out.roll_cmd_rad, 20.0f * kDeg, 1e-6f);
    // Previous 0 or 20 deg: exactly one step, not limited (float noise tolerated).
    assert_int_equal(flock_table_decide(&d.t, &leader, &follower, 0.0f, &out), FLOCK_OK);
    assert_int_equal(out.rate_limited, 0u);
    assert_int_equal(flock_table_decide(&d.t, &leader, &follower, 20.0f * kDeg, &out), FLOCK_OK);
    assert_int_equal(out.rate_limited, 0u);
    assert_float_equal(out.roll_cmd_rad, 10.0f * kDeg, 1e-6f);
    // Previous 3 deg (off the command set): limited to 13 deg? No: 10 - 3 = 7 deg is fine.
    assert_int_equal(flock_table_decide(&d.t, &leader, &follower, 3.0f * kDeg, &out), FLOCK_OK);
    assert_int_equal(out.rate_limited, 0u);
    assert_int_equal(flock_table_decide(&d.t, &leader, &follower, -3.0f * kDeg, &out), FLOCK_OK);
    assert_int_equal(out.rate_limited, 1u);
    assert_float_equal(out.roll_cmd_rad, 7.0f * kDeg, 1e-6f);
}

void test_decide_clamping_and_bad_input(void**)
{
    DecideFixture d = decide_fixture();
    const flock_aircraft_t leader = aircraft(0, 0, 0, 0, 0);
    flock_decision_t out;
    // 1 km ahead: beyond the +100 m edge of z1.
    flock_aircraft_t f = aircraft(1000, 0, 0, 0, 0);
    assert_int_equal(flock_table_decide(&d.t, &leader, &f, 0.0f, &out), FLOCK_CLAMPED);
    assert_int_equal(out.clamped_mask, 1u << FLOCK_Z1);
    assert_int_equal(out.idx[0], 20u);
    assert_int_equal(out.action, 1);
    // Far to the right and rolled 45 deg: z2 and z4 clamped.
    f = aircraft(0, -1000, 0, 45.0f * kDeg, 0);
    assert_int_equal(flock_table_decide(&d.t, &leader, &f, 30.0f * kDeg, &out), FLOCK_CLAMPED);
    assert_int_equal(out.clamped_mask, (1u << FLOCK_Z2) | (1u << FLOCK_Z4));
    assert_int_equal(out.idx[3], 6u);
    assert_true(out.roll_cmd_rad <= 30.0f * kDeg + 1e-6f);

    // Errors leave *out untouched.
    flock_decision_t keep;
    std::memset(&keep, 0x5A, sizeof keep);
    const float nan = std::nanf("");
    const float inf = HUGE_VALF;
    const flock_aircraft_t ok = aircraft(10, 10, 0, 0, 0);
    struct {
        flock_aircraft_t l, f;
        float prev;
        int want;
    } cases[] = {
        {leader, aircraft(nan, 0, 0, 0, 0), 0.0f, FLOCK_ENONFINITE},
        {aircraft(0, 0, inf, 0, 0), ok, 0.0f, FLOCK_ENONFINITE},
        {leader, aircraft(0, 0, 0, nan, 0), 0.0f, FLOCK_ENONFINITE},
        {leader, ok, nan, FLOCK_ENONFINITE},
        {leader, ok, inf, FLOCK_ENONFINITE},
        {leader, ok, 2.0f, FLOCK_ERANGE},
        {leader, aircraft(2e6f, 0, 0, 0, 0), 0.0f, FLOCK_ERANGE},
        {leader, aircraft(0, 0, 0, 1.6f, 0), 0.0f, FLOCK_ERANGE},
        {aircraft(0, 0, 100.0f, 0, 0), ok, 0.0f, FLOCK_ERANGE},
        {aircraft(-9e5f, 0, 0, 0, 0), aircraft(9e5f, 0, 0, 0, 0), 0.0f, FLOCK_ERANGE},
    };
    for (const auto& c : cases) {
        out = keep;
        assert_int_equal(flock_table_decide(&d.t, &c.l, &c.f, c.prev, &out), c.want);
        assert_memory_equal(&out, &keep, sizeof out);
    }
    assert_int_equal(flock_table_decide(nullptr, &leader, &ok, 0.0f, &out), FLOCK_EINVAL);
    assert_int_equal(flock_table_decide(&d.t, nullptr, &ok, 0.0f, &out), FLOCK_EINVAL);
    assert_int_equal(flock_table_decide(&d.t, &leader, nullptr, 0.0f, &out), FLOCK_EINVAL);
    assert_int_equal(flock_table_decide(&d.t, &leader, &ok, 0.0f, nullptr), FLOCK_EINVAL);
}

// Read-only after open: several threads look up in one table object at once and all agree with F0.
void test_concurrent_lookups(void**)
{
    const Policy p = smooth(31, 31, 12, 5);
    const Bytes b = encode(p);
    flock_table_t t;
    assert_int_equal(open_bytes(b, &t), FLOCK_OK);
    std::atomic<uint32_t> mismatches{0};
    std::vector<std::thread> threads;
    for (uint32_t k = 0; k < 4; ++k) {
        threads.emplace_back([&, k] {
            for (uint32_t f = k; f < t.n_states; f += 3) {
                int8_t a = 9;
                if (flock_table_action(&t, f, &a) != FLOCK_OK || a != p.f0[f]) {
                    ++mismatches;
                }
            }
        });
    }
    for (auto& th : threads) {
        th.join();
    }
    assert_int_equal(mismatches.load(), 0u);
}

}  // namespace

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_crc32_matches_zlib),
        cmocka_unit_test(test_round_trip_smooth_all_codec_options),
        cmocka_unit_test(test_round_trip_noise_and_shapes),
        cmocka_unit_test(test_wide_fields),
        cmocka_unit_test(test_dedup_and_block_info),
        cmocka_unit_test(test_header_carries_metadata),
        cmocka_unit_test(test_header_carries_a_slot),
        cmocka_unit_test(test_header_carries_the_leader_model),
        cmocka_unit_test(test_writer_rejects_bad_input),
        cmocka_unit_test(test_open_bad_arguments),
        cmocka_unit_test(test_truncation_at_every_length),
        cmocka_unit_test(test_wrong_magic_and_version),
        cmocka_unit_test(test_every_header_field_out_of_range),
        cmocka_unit_test(test_flipped_bytes_fail_with_the_right_error),
        cmocka_unit_test(test_index_and_payload_mutations_with_valid_crc),
        cmocka_unit_test(test_action_leaving_the_command_axis_is_rejected),
        cmocka_unit_test(test_decide_full_path),
        cmocka_unit_test(test_decide_agrees_with_lookup_everywhere),
        cmocka_unit_test(test_decide_rate_limit),
        cmocka_unit_test(test_decide_clamping_and_bad_input),
        cmocka_unit_test(test_concurrent_lookups),
        cmocka_unit_test(test_codec2_round_trip_shapes_and_budgets),
        cmocka_unit_test(test_codec2_smaller_than_codec1_and_same_policy),
        cmocka_unit_test(test_codec2_wide_fields_and_limits),
        cmocka_unit_test(test_codec2_bound_is_checked),
        cmocka_unit_test(test_codec2_mutations_with_valid_crc),
        cmocka_unit_test(test_codec2_action_leaving_the_command_axis_is_rejected),
        cmocka_unit_test(test_codec2_decide_matches_codec1),
    };
    return cmocka_run_group_tests(tests, nullptr, nullptr);
}
