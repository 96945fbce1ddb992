// table_codec2.cpp - codec 2 of the policy table writer (table_codec2.hpp). Every decision
// here mirrors one of runtime/src/table_codec2.c in the same order; the writer's self-check
// (flock_table_open + every state looked up) holds the two together.
#include "table_codec2.hpp"

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <string>

#include "flockgen/error.hpp"
#include "table_codec2.h"

namespace flockgen {
namespace codec2 {
namespace {

// LZMA-style range encoder; the first byte it would write is always 0 and is dropped (the
// decoder starts with 4 bytes), and the final value is chosen with the most trailing zero
// bytes, which are dropped too (the decoder reads zeros past a group's end).
class RangeEncoder {
public:
    void bit(uint32_t p0, uint32_t b)
    {
        const uint32_t bound = (range_ >> FLOCK_TBL_C2_PROB_BITS) * p0;
        if (b == 0) {
            range_ = bound;
        } else {
            low_ += bound;
            range_ -= bound;
        }
        while (range_ < (1u << 24)) {
            range_ <<= 8;
            shift_low();
        }
    }

    std::vector<uint8_t> finish()
    {
        const uint64_t hi = low_ + range_ - 1;  // the interval is [low, hi]
        for (int k = 40; k >= 0; --k) {
            const uint64_t v = (hi >> k) << k;
            if (v >= low_) {
                low_ = v;
                break;
            }
        }
        for (int i = 0; i < 6; ++i) {
            shift_low();
        }
        if (out_.empty() || out_[0] != 0) {
            throw Error("table writer (codec 2): range coder lost its leading zero byte");
        }
        out_.erase(out_.begin());
        while (!out_.empty() && out_.back() == 0) {
            out_.pop_back();
        }
        return out_;
    }

private:
    void shift_low()
    {
        if (static_cast<uint32_t>(low_) < 0xFF000000u || (low_ >> 32) != 0) {
            const uint8_t carry = static_cast<uint8_t>(low_ >> 32);
            uint8_t temp = cache_;
            do {
                out_.push_back(static_cast<uint8_t>(temp + carry));
                temp = 0xFF;
            } while (--cache_size_ != 0);
            cache_ = static_cast<uint8_t>(low_ >> 24);
        }
        ++cache_size_;
        low_ = (low_ & 0x00FFFFFFu) << 8;
    }

    uint64_t low_ = 0;
    uint32_t range_ = 0xFFFFFFFFu;
    uint8_t cache_ = 0;
    uint64_t cache_size_ = 1;
    std::vector<uint8_t> out_;
};

// Where the decisions go: a range encoder, counters, or nowhere; every sink counts them.
struct Sink {
    RangeEncoder* enc = nullptr;
    std::vector<uint64_t>* counts = nullptr;
    uint32_t decisions = 0;

    void bit(uint32_t ctx, bool b)
    {
        ++decisions;
        if (enc != nullptr) {
            enc->bit(c2_prob[ctx], b ? 1u : 0u);
        }
        if (counts != nullptr) {
            (*counts)[2 * ctx + (b ? 1u : 0u)]++;
        }
    }
    void raw(uint32_t b)
    {
        ++decisions;
        if (enc != nullptr) {
            enc->bit(C2_RAW_PROB, b);
        }
    }
    // A run length >= 1 (< 512): Elias-gamma, prefix with contexts ctx + min(k, 7).
    void length(uint32_t ctx, uint32_t len)
    {
        uint32_t nb = 0;
        while ((len >> (nb + 1)) != 0) {
            ++nb;
        }
        for (uint32_t k = 0; k < nb; ++k) {
            bit(ctx + (k < 7 ? k : 7), true);
        }
        bit(ctx + (nb < 7 ? nb : 7), false);
        for (uint32_t k = nb; k-- > 0;) {
            raw((len >> k) & 1u);
        }
    }
};

// Values are action + 1 (0, 1, 2) from here on.
using Row = const uint8_t*;

uint32_t run_end(Row r, uint32_t n1, uint32_t a0)
{
    uint32_t a1 = a0 + 1;
    while (a1 < n1 && r[a1] == r[a0]) {
        ++a1;
    }
    return a1;
}

// First p in (from, n1) where the row changes to a value other than c (c = 3: any); else n1.
uint32_t next_change(Row ref, uint32_t from, uint32_t n1, uint32_t c)
{
    for (uint32_t p = from + 1; p < n1; ++p) {
        if (ref[p] != ref[p - 1] && (c == 3 || ref[p] != c)) {
            return p;
        }
    }
    return n1;
}

void row_first(Sink& s, Row r, uint32_t n1)
{
    uint32_t c = r[0];
    s.bit(C2_NR_FIRST, c == 1);
    if (c != 1) {
        s.bit(C2_NR_FIRST + 1, c == 2);
    }
    uint32_t a0 = 0;
    for (;;) {
        const uint32_t a1 = run_end(r, n1, a0);
        s.bit(C2_NR_END, a1 == n1);
        if (a1 == n1) {
            return;
        }
        s.length(C2_NR_LEN, a1 - a0);
        const uint32_t next = r[a1];
        s.bit(C2_NR_NEXT, next == (c + 1) % 3);
        c = next;
        a0 = a1;
    }
}

// One run's end a1 against the row above: vertical, pass (repeated), or horizontal; returns the mode.
uint32_t run_ref(Sink& s, Row ref, uint32_t n1, uint32_t a0, uint32_t a1, uint32_t c, uint32_t mode)
{
    uint32_t scan = a0;
    for (;;) {
        const uint32_t b1 = next_change(ref, scan, n1, c);
        const uint32_t e = b1 == n1 ? 1u : 0u;
        const long d = static_cast<long>(a1) - static_cast<long>(b1);
        s.bit(C2_V0 + 2 * mode + e, d == 0);
        if (d == 0) {
            return C2_MODE_V0;
        }
        s.bit(C2_V1 + e, std::labs(d) == 1);
        if (std::labs(d) == 1) {
            if (!e) {
                s.bit(C2_V1_SIGN, d > 0);
            }
            return C2_MODE_V;
        }
        s.bit(C2_V2, std::labs(d) == 2);
        if (std::labs(d) == 2) {
            if (!e) {
                s.bit(C2_V2_SIGN, d > 0);
            }
            return C2_MODE_V;
        }
        const uint32_t b2 = e ? n1 : next_change(ref, b1, n1, 3);
        if (b2 < n1) {
            s.bit(C2_PASS, b2 < a1);
            if (b2 < a1) {
                scan = b2;
                mode = C2_MODE_PASS;
                continue;
            }
        }
        s.length(C2_H_LEN, a1 - a0);
        return C2_MODE_H;
    }
}

void row_ref(Sink& s, Row r, Row ref, uint32_t n1)
{
    uint32_t c = r[0];
    s.bit(C2_R_FIRST, c == ref[0]);
    if (c != ref[0]) {
        s.bit(C2_R_FIRST + 1, c == (ref[0] + 1u) % 3);
    }
    uint32_t a0 = 0;
    uint32_t mode = C2_MODE_START;
    for (;;) {
        const uint32_t a1 = run_end(r, n1, a0);
        mode = run_ref(s, ref, n1, a0, a1, c, mode);
        if (a1 == n1) {
            return;
        }
        const uint32_t next = r[a1];
        const uint32_t above = ref[a1];
        const uint32_t pred = above != c ? above : (c + 1) % 3;
        s.bit(C2_NEW + (mode != C2_MODE_V0 ? 1u : 0u), next == pred);
        c = next;
        a0 = a1;
    }
}

// Row j (j > first) inside a group: a copy flag, then the row against the row above.
void row_in_group(Sink& s, const std::vector<uint8_t>& v, uint32_t n1, uint32_t j, bool prev_copy)
{
    Row r = v.data() + std::size_t{j} * n1;
    const bool copy = std::memcmp(r, r - n1, n1) == 0;
    s.bit(C2_COPY + (prev_copy ? 1u : 0u), copy);
    if (!copy) {
        row_ref(s, r, r - n1, n1);
    }
}

struct Plan {
    std::vector<uint32_t> starts;     // first row of each group
    std::vector<uint32_t> decisions;  // per group
};

// Splits the rows into groups of at most `budget` decisions (where one row allows).
Plan plan_groups(const std::vector<uint8_t>& v, uint32_t n1, uint32_t n2, uint32_t budget)
{
    Plan p;
    bool prev_copy = false;
    for (uint32_t j = 0; j < n2; ++j) {
        Row r = v.data() + std::size_t{j} * n1;
        if (j > 0) {
            Sink trial;
            row_in_group(trial, v, n1, j, prev_copy);
            if (p.decisions.back() + trial.decisions <= budget) {
                p.decisions.back() += trial.decisions;
                prev_copy = std::memcmp(r, r - n1, n1) == 0;
                continue;
            }
        }
        Sink first;
        row_first(first, r, n1);
        p.starts.push_back(j);
        p.decisions.push_back(first.decisions);
        prev_copy = false;
    }
    return p;
}

// Codes rows [first, end) as one group into s.
void code_group(Sink& s, const std::vector<uint8_t>& v, uint32_t n1, uint32_t first, uint32_t end)
{
    bool prev_copy = false;
    row_first(s, v.data() + std::size_t{first} * n1, n1);
    for (uint32_t j = first + 1; j < end; ++j) {
        row_in_group(s, v, n1, j, prev_copy);
        prev_copy = std::memcmp(v.data() + std::size_t{j} * n1, v.data() + std::size_t{j - 1} * n1, n1) == 0;
    }
}

std::vector<uint8_t> values_of(const int8_t* slice, std::size_t n)
{
    std::vector<uint8_t> v(n);
    for (std::size_t k = 0; k < n; ++k) {
        v[k] = static_cast<uint8_t>(slice[k] + 1);
    }
    return v;
}

}  // namespace

SliceCode encode_slice(const int8_t* slice, uint32_t n1, uint32_t n2, uint32_t budget)
{
    if (n1 > FLOCK_TBL_C2_MAX_N1) {
        throw Error("table writer: codec 2 needs at most " + std::to_string(FLOCK_TBL_C2_MAX_N1) +
                    " values along z1, the grid has " + std::to_string(n1));
    }
    const std::vector<uint8_t> v = values_of(slice, std::size_t{n1} * n2);
    const Plan plan = plan_groups(v, n1, n2, budget);
    SliceCode out;
    out.groups = static_cast<uint32_t>(plan.starts.size());
    uint32_t actions = 0;
    for (uint8_t x : v) {
        actions |= 1u << x;
    }
    const uint32_t extra = out.groups - 1;
    if (extra < FLOCK_TBL_C2_GROUPS_ESCAPE) {
        out.head.push_back(static_cast<uint8_t>(actions | (extra << FLOCK_TBL_C2_MASK_BITS)));
    } else {
        out.head.push_back(static_cast<uint8_t>(actions | (FLOCK_TBL_C2_GROUPS_ESCAPE << FLOCK_TBL_C2_MASK_BITS)));
        out.head.push_back(static_cast<uint8_t>(extra));
        out.head.push_back(static_cast<uint8_t>(extra >> 8));
    }
    for (uint32_t k = 1; k < out.groups; ++k) {
        out.head.push_back(static_cast<uint8_t>(plan.starts[k]));
        if (n2 > 256) {
            out.head.push_back(static_cast<uint8_t>(plan.starts[k] >> 8));
        }
    }
    for (uint32_t k = 0; k < out.groups; ++k) {
        const uint32_t end = k + 1 < out.groups ? plan.starts[k + 1] : n2;
        RangeEncoder enc;
        Sink s;
        s.enc = &enc;
        code_group(s, v, n1, plan.starts[k], end);
        if (s.decisions != plan.decisions[k]) {
            throw Error("table writer (codec 2): group plan and coding disagree");
        }
        if (k > 0) {
            out.offsets.push_back(static_cast<uint32_t>(out.code.size()));
        }
        const std::vector<uint8_t> bytes = enc.finish();
        out.code.insert(out.code.end(), bytes.begin(), bytes.end());
        out.max_decisions = std::max(out.max_decisions, s.decisions);
    }
    return out;
}

void count_contexts(const int8_t* slice, uint32_t n1, uint32_t n2, uint32_t budget, std::vector<uint64_t>& counts)
{
    counts.resize(2 * C2_CONTEXTS, 0);
    const std::vector<uint8_t> v = values_of(slice, std::size_t{n1} * n2);
    const Plan plan = plan_groups(v, n1, n2, budget);
    for (std::size_t k = 0; k < plan.starts.size(); ++k) {
        Sink s;
        s.counts = &counts;
        code_group(s, v, n1, plan.starts[k], k + 1 < plan.starts.size() ? plan.starts[k + 1] : n2);
    }
}

}  // namespace codec2
}  // namespace flockgen
