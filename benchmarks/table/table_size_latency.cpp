// table_size_latency - size and latency of the policy table on one policy.h5 (docs/RESULTS.md,
// "Policy table"). In one run:
//   sizes:    2-bit packing, deflate -9 per (z1, z2) slice (raw bytes and 2-bit packed),
//             xz -9 of the whole F0 (raw bytes and 2-bit packed), the entropy of a static
//             context model over the distinct slices (a bound, no codec), and the flock table with
//             its codec options switched on and off and several checkpoint spacings;
//   open:     flock_table_open (CRC + full validation) time;
//   latency:  full path flock_table_decide over N random leader/follower states (median,
//             p99, p99.9, max; each call timed alone, timer overhead included and printed),
//             lookup-only flock_table_action, and the worst-case state of the table (the
//             last value of the longest checkpoint group) timed repeatedly.
// The latency passes run under SCHED_FIFO priority 1 when allowed (they take about a second),
// so that the maximum reflects the code rather than the time-sharing of a busy machine;
// --no-rt keeps normal scheduling. The scheduling used is printed.
// Codec 2 (docs/table-format.md, "Codec 2"), after the codec-1 figures: its size at several
// decision budgets, the entropy of the other context models measured for it, open time, and
// the same latency passes on the default codec-2 table (codec2_report()); --no-codec2 skips it,
// --train-codec2 prints the counts and probabilities of its model (flockgen::codec2_context_counts of the table writer).
// Usage: table_size_latency POLICY_H5 [--lookups N] [--no-xz] [--no-rt] [--write TABLE] [--write-codec2 TABLE]
//                   [--no-codec2] [--train-codec2]
#include <lzma.h>
#include <sched.h>
#include <zlib.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <random>
#include <stdexcept>
#include <string>
#include <unordered_map>
#include <vector>

#include "flock/host/parse.h"
#include "flock/table.h"
#include "flock/table_format.h"
#include "flockgen/error.hpp"
#include "flockgen/policy_file.hpp"
#include "flockgen/table_writer.hpp"

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0)
{
    return std::chrono::duration<double>(Clock::now() - t0).count();
}

std::vector<uint8_t> pack2(const int8_t* f, std::size_t n)
{
    std::vector<uint8_t> out((n + 3) / 4, 0);
    for (std::size_t i = 0; i < n; ++i) {
        out[i / 4] = static_cast<uint8_t>(out[i / 4] | ((f[i] + 1) << (2 * (i % 4))));
    }
    return out;
}

std::size_t deflate_size(const uint8_t* p, std::size_t n)
{
    uLongf len = compressBound(static_cast<uLong>(n));
    std::vector<Bytef> out(len);
    if (compress2(out.data(), &len, p, static_cast<uLong>(n), 9) != Z_OK) {
        throw flockgen::Error("deflate failed");
    }
    return len;
}

std::size_t xz_size(const uint8_t* p, std::size_t n)
{
    std::vector<uint8_t> out(lzma_stream_buffer_bound(n));
    std::size_t pos = 0;
    if (lzma_easy_buffer_encode(9, LZMA_CHECK_CRC32, nullptr, p, n, out.data(), &pos, out.size()) != LZMA_OK) {
        throw flockgen::Error("xz failed");
    }
    return pos;
}

struct Stats {
    double median, p99, p999, max, mean;
};

Stats stats_of(std::vector<double> ns)
{
    std::sort(ns.begin(), ns.end());
    double sum = 0;
    for (double v : ns) {
        sum += v;
    }
    const auto at = [&ns](double q) { return ns[static_cast<std::size_t>(q * static_cast<double>(ns.size() - 1))]; };
    return Stats{at(0.5), at(0.99), at(0.999), ns.back(), sum / static_cast<double>(ns.size())};
}

struct Pair {
    flock_aircraft_t leader, follower;
    float prev_cmd_rad;
};

// Random leader/follower pairs: follower within +-320 m of the leader (a few percent clamped),
// any headings, rolls and commands across the command set and a little beyond.
std::vector<Pair> random_pairs(std::size_t n, uint64_t seed)
{
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<float> pos(-2000.0f, 2000.0f), off(-320.0f, 320.0f), hdg(-3.14159f, 3.14159f),
        roll(-0.61f, 0.61f);
    std::vector<Pair> v(n);
    for (Pair& p : v) {
        p.leader = flock_aircraft_t{pos(rng), pos(rng), hdg(rng), roll(rng), 18.0f, roll(rng)};
        p.follower = flock_aircraft_t{p.leader.x_m + off(rng), p.leader.y_m + off(rng), hdg(rng), roll(rng), 18.0f,
                                      roll(rng)};
        // The previous command is near the follower's roll (its autopilot tracks it).
        p.prev_cmd_rad = std::max(-0.61f, std::min(0.61f, p.follower.roll_rad + 0.15f * roll(rng)));
    }
    return v;
}

// Two back-to-back clock reads, n times: the median is the timer overhead included in every
// per-call figure; the maximum is the machine's own noise floor (interrupts, the hypervisor),
// which no code under test can beat.
Stats timer_only(std::size_t n)
{
    std::vector<double> v(n);
    for (double& x : v) {
        const auto t0 = Clock::now();
        const auto t1 = Clock::now();
        x = std::chrono::duration<double, std::nano>(t1 - t0).count();
    }
    return stats_of(v);
}

std::size_t count_over(const std::vector<double>& v, double limit)
{
    return static_cast<std::size_t>(std::count_if(v.begin(), v.end(), [limit](double x) { return x > limit; }));
}

// The state whose lookup walks the most code: last value of the longest group (the runtime's
// flock_table_worst_lookup: codec 1 checkpoint groups in token bytes).
uint32_t worst_state(const flock_table_t& t, uint32_t* group_bytes)
{
    uint32_t flat = 0;
    if (flock_table_worst_lookup(&t, &flat, group_bytes) != FLOCK_OK) throw std::runtime_error("worst_lookup failed");
    return flat;
}


// The distinct slices of F0, in order of first appearance.
std::vector<const int8_t*> distinct_slices(const flockgen::PolicyF0& p)
{
    const std::size_t ss = std::size_t{p.meta.grid.axis[0].count} * p.meta.grid.axis[1].count;
    std::unordered_map<std::string, int> seen;
    std::vector<const int8_t*> out;
    for (std::size_t s = 0; s < p.f0.size() / ss; ++s) {
        const int8_t* sl = p.f0.data() + s * ss;
        if (seen.emplace(std::string(reinterpret_cast<const char*>(sl), ss), 1).second) {
            out.push_back(sl);
        }
    }
    return out;
}

// Entropy (static model, two binary decisions per value: "equals W", then which other) of the
// per-value context models measured as alternatives for codec 2, over the distinct slices:
// N/W/NW/NE, six neighbours (+ WW, NN), and N/W with the same state in the slice of the
// previous heading z3 - 1 (whose decoding a lookup would need too).
void context_alternatives(const flockgen::PolicyF0& p)
{
    const uint32_t n1 = p.meta.grid.axis[0].count, n2 = p.meta.grid.axis[1].count;
    const uint32_t n3 = p.meta.grid.axis[2].count;
    const std::size_t ss = std::size_t{n1} * n2;
    const std::vector<const int8_t*> d = distinct_slices(p);
    const char* names[3] = {"N, W, NW, NE", "N, W, NW, NE, WW, NN", "N, W, same state at z3 - 1"};
    for (int model = 0; model < 3; ++model) {
        std::unordered_map<uint32_t, std::pair<double, double>> c;  // (ctx, decision) -> (zeros, ones)
        const auto bit = [&c](uint32_t ctx, bool b) { (b ? c[ctx].second : c[ctx].first) += 1.0; };
        for (const int8_t* sl : d) {
            const std::size_t s = static_cast<std::size_t>(sl - p.f0.data()) / ss;
            const int8_t* other = p.f0.data() + (s - s % n3 + (s % n3 + n3 - 1) % n3) * ss;
            for (uint32_t j = 0; j < n2; ++j) {
                for (uint32_t i = 0; i < n1; ++i) {
                    const auto at = [&](const int8_t* q, long jj, long ii) -> uint32_t {
                        return jj < 0 || ii < 0 || ii >= static_cast<long>(n1) ? 3u : static_cast<uint32_t>(q[jj * n1 + ii] + 1);
                    };
                    const long jl = j, il = i;
                    const uint32_t v = at(sl, jl, il), w = at(sl, jl, il - 1), nn = at(sl, jl - 1, il);
                    uint32_t ctx = nn * 4 + w;
                    if (model < 2) {
                        ctx = (ctx * 4 + at(sl, jl - 1, il - 1)) * 4 + at(sl, jl - 1, il + 1);
                    }
                    if (model == 1) {
                        ctx = (ctx * 4 + at(sl, jl, il - 2)) * 4 + at(sl, jl - 2, il);
                    }
                    if (model == 2) {
                        ctx = ctx * 4 + at(other, jl, il);
                    }
                    bit(ctx * 2, v == w);
                    if (v != w) {
                        bit(ctx * 2 + 1, v == (w + 1) % 3);
                    }
                }
            }
        }
        double bits = 0;
        for (const auto& kv : c) {
            const double z = kv.second.first, o = kv.second.second, n = z + o;
            bits -= (z > 0 ? z * std::log2(z / n) : 0) + (o > 0 ? o * std::log2(o / n) : 0);
        }
        std::printf("  %-58s %10.0f bytes (entropy, no codec)\n", names[model], bits / 8.0);
    }
}

// Counts of every context of codec 2's model over the distinct slices (default budget) and the
// probabilities they give (codec 2's model in the runtime was filled from this on the paper policy).
void train_codec2(const flockgen::PolicyF0& p)
{
    const uint32_t n1 = p.meta.grid.axis[0].count, n2 = p.meta.grid.axis[1].count;
    const std::vector<flockgen::Codec2ContextCount> counts =
        flockgen::codec2_context_counts(distinct_slices(p), n1, n2, FLOCK_TBL_C2_DEFAULT_BUDGET);
    std::printf("\ncodec 2 model: context, zeros, ones, P(0) in 1/4096 (clamped to 16..4080), in the table\n");
    for (uint32_t k = 0; k < counts.size(); ++k) {
        const double z = static_cast<double>(counts[k].zeros), o = static_cast<double>(counts[k].ones);
        const long q = std::max(16L, std::min(4080L, z + o > 0 ? std::lround(4096.0 * (z + 0.5) / (z + o + 1.0)) : 2048L));
        std::printf("  %2u %12.0f %12.0f %6ld %6u\n", k, z, o, q, static_cast<unsigned>(counts[k].model_p0));
    }
}

// Per-call latency of flock_table_decide over the pairs: first pass and best of 3 per state.
void decide_latency(const flock_table_t& t, const std::vector<Pair>& pairs, const char* label)
{
    const std::size_t n = pairs.size();
    std::vector<double> ns(n), best(n, 1e18);
    for (int pass = 0; pass < 3; ++pass) {
        for (std::size_t i = 0; i < n; ++i) {
            flock_decision_t d;
            const auto a = Clock::now();
            flock_table_decide(&t, &pairs[i].leader, &pairs[i].follower, pairs[i].prev_cmd_rad, &d);
            const auto b = Clock::now();
            const double x = std::chrono::duration<double, std::nano>(b - a).count();
            if (pass == 0) {
                ns[i] = x;
            }
            best[i] = std::min(best[i], x);
        }
    }
    const Stats s1 = stats_of(ns), s3 = stats_of(best);
    std::printf("%s full path flock_table_decide, %zu random states, each call timed alone:\n"
                "  first pass:             median %7.1f ns  p99 %7.1f ns  p99.9 %7.1f ns  max %9.1f ns\n"
                "  best of 3 passes/state: median %7.1f ns  p99 %7.1f ns  p99.9 %7.1f ns  max %9.1f ns\n",
                label, n, s1.median, s1.p99, s1.p999, s1.max, s3.median, s3.p99, s3.p999, s3.max);
}

// Per-call latency of flock_table_action over the flats, and of the costliest state (10^5 calls).
void action_latency(const flock_table_t& t, const std::vector<uint32_t>& flats, const char* label)
{
    std::vector<double> lk(flats.size()), best(flats.size(), 1e18);
    for (int pass = 0; pass < 3; ++pass) {
        for (std::size_t i = 0; i < flats.size(); ++i) {
            int8_t a;
            const auto t1 = Clock::now();
            flock_table_action(&t, flats[i], &a);
            const auto t2 = Clock::now();
            lk[i] = std::chrono::duration<double, std::nano>(t2 - t1).count();
            best[i] = std::min(best[i], lk[i]);
        }
    }
    const Stats sl = stats_of(best);
    uint32_t wf = 0, symbols = 0;
    flock_table_worst_lookup(&t, &wf, &symbols);
    std::vector<double> wv(100000);
    for (double& x : wv) {
        int8_t a;
        const auto t1 = Clock::now();
        flock_table_action(&t, wf, &a);
        const auto t2 = Clock::now();
        x = std::chrono::duration<double, std::nano>(t2 - t1).count();
    }
    const Stats sw = stats_of(wv);
    std::printf("%s lookup only flock_table_action, best of 3 per state: median %7.1f ns  p99 %7.1f ns  max %9.1f ns\n"
                "%s costliest state (flat %u, %u %s): median %7.1f ns  p99 %7.1f ns  max %9.1f ns (100000 calls)\n",
                label, sl.median, sl.p99, sl.max, label, wf, symbols, t.codec == FLOCK_TBL_CODEC_EDGE ? "decisions" : "tokens",
                sw.median, sw.p99, sw.max);
}

// Codec 2: sizes at several budgets (each table opened, 10^5 random states checked against F0),
// open time, and latency of the default table beside codec 1's (same states, same scheduling).
void codec2_report(const flockgen::PolicyF0& p, std::size_t lookups, std::size_t defl_best, std::size_t two_bytes,
                   const std::vector<uint8_t>& codec1_table, bool rt, const std::string& write_path)
{
    std::printf("\ncodec 2 (edge model + range coder): per-value context models measured as alternatives, "
                "distinct slices\n");
    context_alternatives(p);
    std::printf("\n%-44s %10s %8s %9s %6s %9s %9s\n", "codec 2, decision budget", "bytes", "x 2-bit", "x deflate", "B",
                "x codec 1", "open ms");
    std::mt19937_64 rng(43);
    std::vector<uint8_t> main_table;
    for (uint32_t budget : {64u, 96u, FLOCK_TBL_C2_DEFAULT_BUDGET, 192u, 256u, 512u}) {
        flockgen::TableCodecOptions o;
        o.codec = FLOCK_TBL_CODEC_EDGE;
        o.decision_budget = budget;
        o.verify_all = false;
        std::vector<uint8_t> b = flockgen::TableWriter(o).encode(p.meta, p.f0);
        flock_table_t t;
        double open_best = 1e9;
        for (int i = 0; i < 3; ++i) {
            const auto to = Clock::now();
            if (flock_table_open(&t, b.data(), b.size()) != FLOCK_OK) {
                throw flockgen::Error("codec-2 table does not open");
            }
            open_best = std::min(open_best, seconds_since(to));
        }
        for (int k = 0; k < 100000; ++k) {
            const uint32_t f = static_cast<uint32_t>(rng() % p.f0.size());
            int8_t a = 9;
            if (flock_table_action(&t, f, &a) != FLOCK_OK || a != p.f0[f]) {
                throw flockgen::Error("codec-2 table decodes a state wrongly");
            }
        }
        std::printf("  %-42s %10zu %8.4f %9.3f %6u %9.3f %9.2f\n",
                    budget == FLOCK_TBL_C2_DEFAULT_BUDGET ? "default" : std::to_string(budget).c_str(), b.size(),
                    static_cast<double>(b.size()) / static_cast<double>(two_bytes),
                    static_cast<double>(b.size()) / static_cast<double>(defl_best), t.codec_words.edge.decision_budget,
                    static_cast<double>(b.size()) / static_cast<double>(codec1_table.size()), 1e3 * open_best);
        if (budget == FLOCK_TBL_C2_DEFAULT_BUDGET) {
            main_table = std::move(b);
        }
    }
    if (!write_path.empty()) {
        flockgen::write_table_file(write_path, main_table);
    }
    flock_table_t t1, t2;
    flock_table_open(&t1, codec1_table.data(), codec1_table.size());
    flock_table_open(&t2, main_table.data(), main_table.size());
    const std::vector<Pair> pairs = random_pairs(lookups, 7);
    std::vector<uint32_t> flats(lookups);
    std::mt19937_64 frng(42);
    for (uint32_t& f : flats) {
        f = static_cast<uint32_t>(frng() % p.f0.size());
    }
    bool fifo = false;
    if (rt) {
        sched_param sp{};
        sp.sched_priority = 1;
        fifo = sched_setscheduler(0, SCHED_FIFO, &sp) == 0;
    }
    std::printf("\ncodec 1 and codec 2 latency, the same states (scheduling: %s):\n",
                fifo ? "SCHED_FIFO priority 1" : "normal (SCHED_OTHER)");
    decide_latency(t1, pairs, "codec 1");
    decide_latency(t2, pairs, "codec 2");
    action_latency(t1, flats, "codec 1");
    action_latency(t2, flats, "codec 2");
    if (fifo) {
        sched_param sp{};
        sp.sched_priority = 0;
        sched_setscheduler(0, SCHED_OTHER, &sp);
    }
    std::printf("codec 2 target: <= 500,000 bytes: %zu (%s)\n", main_table.size(),
                main_table.size() <= 500000 ? "met" : "MISSED");
}

struct Options {
    std::string h5;
    std::string write_path;
    std::size_t lookups = 1000000;
    bool xz = true;
    bool rt = true;
    bool codec2 = true, train2 = false;  // codec 2 report; --train-codec2: its model's counts
    std::string write2_path;
};

// Returns false (after the usage line) on a bad command line.
bool parse_args(int argc, char** argv, Options* o)
{
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--lookups" && i + 1 < argc) {
            int64_t n = 0;
            const host_parse_status_t st = host_parse_int64(argv[++i], 1000, INT32_MAX, &n);
            if (st != HOST_PARSE_OK) {
                host_option_error("table_size_latency", "--lookups", argv[i], st, 1000, INT32_MAX);
                return false;
            }
            o->lookups = static_cast<decltype(o->lookups)>(n);
        } else if (a == "--no-rt") {
            o->rt = false;
        } else if (a == "--no-xz") {
            o->xz = false;
        } else if (a == "--write" && i + 1 < argc) {
            o->write_path = argv[++i];
        } else if (a == "--write-codec2" && i + 1 < argc) {
            o->write2_path = argv[++i];
        } else if (a == "--no-codec2" || a == "--train-codec2") {
            (a == "--no-codec2" ? o->codec2 : o->train2) = a != "--no-codec2";
        } else if (o->h5.empty() && a[0] != '-') {
            o->h5 = a;
        } else {
            std::fprintf(stderr, "usage: table_size_latency POLICY_H5 [--lookups N] [--no-xz] [--write TABLE]\n");
            return false;
        }
    }
    if (o->h5.empty() || o->lookups < 1000) {
        std::fprintf(stderr, "usage: table_size_latency POLICY_H5 [--lookups N>=1000] [--no-xz] [--write TABLE]\n");
        return false;
    }
    return true;
}

// F0 and its shape: n states in slices of ss = n1 x n2 points.
struct Policy {
    flockgen::PolicyF0 p;
    std::size_t n, ss, slices;
    uint32_t n1, n2;
};

Policy load_policy(const std::string& h5)
{
    const auto t0 = Clock::now();
    Policy q;
    q.p = flockgen::read_policy_f0(h5);
    q.n = q.p.f0.size();
    q.n1 = q.p.meta.grid.axis[0].count;
    q.n2 = q.p.meta.grid.axis[1].count;
    q.ss = std::size_t{q.n1} * q.n2;
    q.slices = q.n / q.ss;
    std::printf("policy %s: %zu states, grid %u x %u x %u x %u x %u x %u, %zu slices (read in %.1f s)\n",
                h5.c_str(), q.n, q.n1, q.n2, q.p.meta.grid.axis[2].count, q.p.meta.grid.axis[3].count,
                q.p.meta.grid.axis[4].count, q.p.meta.grid.axis[5].count, q.slices, seconds_since(t0));
    return q;
}

// The two sizes every other size is compared with.
struct Reference {
    std::size_t two_bit;    // 2-bit packing
    std::size_t defl_best;  // the smaller per-slice deflate
};

void size_row(const char* name, std::size_t bytes, const Reference& ref)
{
    std::printf("  %-40s %10zu   %7.4f   %7.3f\n", name, bytes, static_cast<double>(bytes) / static_cast<double>(ref.two_bit),
                static_cast<double>(bytes) / static_cast<double>(ref.defl_best));
}

// 2-bit packing, deflate -9 per slice (raw bytes and 2-bit packed), xz -9 of the whole F0.
Reference reference_sizes(const Policy& q, bool xz)
{
    std::vector<uint8_t> raw(q.n);
    for (std::size_t i = 0; i < q.n; ++i) {
        raw[i] = static_cast<uint8_t>(q.p.f0[i] + 1);
    }
    const std::vector<uint8_t> two = pack2(q.p.f0.data(), q.n);
    auto t0 = Clock::now();
    std::size_t defl_raw = 0, defl_two = 0;
    for (std::size_t s = 0; s < q.slices; ++s) {
        defl_raw += deflate_size(raw.data() + s * q.ss, q.ss);
        const std::vector<uint8_t> ps = pack2(q.p.f0.data() + s * q.ss, q.ss);
        defl_two += deflate_size(ps.data(), ps.size());
    }
    const double defl_s = seconds_since(t0);
    const std::size_t defl_index = 4 * (q.slices + 1);  // the offsets random access would need
    const Reference ref{two.size(), std::min(defl_raw, defl_two)};
    std::printf("\nsize                                         bytes      x 2-bit   x deflate/slice\n");
    size_row("2-bit packing (random access)", two.size(), ref);
    size_row("deflate -9 per slice, raw bytes", defl_raw, ref);
    size_row("deflate -9 per slice, 2-bit packed", defl_two, ref);
    std::printf("    (per-slice deflate: %.1f s; random access would add a %zu-byte offset index)\n", defl_s,
                defl_index);
    if (xz) {
        t0 = Clock::now();
        const std::size_t xz_two = xz_size(two.data(), two.size());
        size_row("xz -9 whole F0, 2-bit packed (no r.a.)", xz_two, ref);
        const std::size_t xz_raw = xz_size(raw.data(), raw.size());
        size_row("xz -9 whole F0, raw bytes (no r.a.)", xz_raw, ref);
        std::printf("    (xz: %.1f s)\n", seconds_since(t0));
    }
    return ref;
}

// Entropy bound of a context-model coder (no codec built: what arithmetic coding with a static
// model on the north, west and north-west neighbours could reach).
void context_entropy(const Policy& q, const Reference& ref)
{
    const uint32_t n1 = q.n1, n2 = q.n2;
    std::unordered_map<std::string, int> seen;
    std::vector<double> counts(64 * 3, 0.0);
    std::size_t distinct = 0;
    for (std::size_t s = 0; s < q.slices; ++s) {
        const int8_t* sl = q.p.f0.data() + s * q.ss;
        if (!seen.emplace(std::string(reinterpret_cast<const char*>(sl), q.ss), 1).second) {
            continue;
        }
        ++distinct;
        for (uint32_t j = 0; j < n2; ++j) {
            for (uint32_t i = 0; i < n1; ++i) {
                const int nn = j ? sl[(j - 1) * n1 + i] + 1 : 3;
                const int w = i ? sl[j * n1 + i - 1] + 1 : 3;
                const int nw = (i && j) ? sl[(j - 1) * n1 + i - 1] + 1 : 3;
                counts[static_cast<std::size_t>(((nn * 4 + w) * 4 + nw) * 3 + sl[j * n1 + i] + 1)] += 1.0;
            }
        }
    }
    double bits = 0;
    for (std::size_t c = 0; c < 64; ++c) {
        const double tot = counts[3 * c] + counts[3 * c + 1] + counts[3 * c + 2];
        for (int k = 0; k < 3; ++k) {
            const double x = counts[3 * c + static_cast<std::size_t>(k)];
            if (x > 0) {
                bits -= x * std::log2(x / tot);
            }
        }
    }
    size_row("context-model entropy, distinct slices", static_cast<std::size_t>(bits / 8.0), ref);
    std::printf("    (%zu distinct slices; static model on N, W, NW: a bound for an arithmetic coder,\n"
                "     which would decode bit-serially up to a whole slice per lookup)\n",
                distinct);
}

// The flock table with its codec options switched on and off and several checkpoint spacings:
// size and the mean of a random-state lookup (flats). Returns the default table.
std::vector<uint8_t> codec_variants(const Policy& q, const Reference& ref, const std::vector<uint32_t>& flats)
{
    struct Variant {
        const char* name;
        bool dedup, copy;
        uint32_t ckpt;
    };
    const Variant variants[] = {
        {"flock table (default: dedup+copy, R=8)", true, true, FLOCK_TBL_DEFAULT_CHECKPOINT_ROWS},
        {"  without slice dedup", false, true, 8},
        {"  without row copy", true, false, 8},
        {"  runs only (no dedup, no copy)", false, false, 8},
        {"  checkpoint every 4 rows", true, true, 4},
        {"  checkpoint every 16 rows", true, true, 16},
        {"  checkpoint every 32 rows", true, true, 32},
        {"  no checkpoints (R = n2)", true, true, q.n2},
    };
    const std::size_t nv = sizeof variants / sizeof variants[0];
    std::vector<std::vector<uint8_t>> tables(nv);
    std::vector<flock_table_t> opened(nv);
    for (std::size_t k = 0; k < nv; ++k) {
        flockgen::TableCodecOptions o;
        o.dedup_slices = variants[k].dedup;
        o.copy_rows = variants[k].copy;
        o.checkpoint_rows = variants[k].ckpt;
        o.verify_all = k == 0;  // the default table: every state checked against F0
        tables[k] = flockgen::TableWriter(o).encode(q.p.meta, q.p.f0);
        if (flock_table_open(&opened[k], tables[k].data(), tables[k].size()) != FLOCK_OK) {
            throw flockgen::Error("variant does not open");
        }
    }
    // Lookup-only mean over the random flats (batch timing, no per-call timer): 5 rounds over
    // all variants in turn, best round per variant, so that load changes hit all alike.
    std::vector<double> lookup_ns(nv, 1e18);
    int sink = 0;
    for (int pass = 0; pass < 5; ++pass) {
        for (std::size_t k = 0; k < nv; ++k) {
            const auto tl = Clock::now();
            for (uint32_t f : flats) {
                int8_t a;
                flock_table_action(&opened[k], f, &a);
                sink += a;
            }
            lookup_ns[k] = std::min(lookup_ns[k], 1e9 * seconds_since(tl) / static_cast<double>(flats.size()));
        }
    }
    std::printf("\n%-44s %10s %8s %9s %8s %10s\n", "codec variant", "bytes", "x 2-bit", "x deflate", "records",
                "lookup ns");  // mean of a random-state lookup
    for (std::size_t k = 0; k < nv; ++k) {
        const std::size_t bytes = tables[k].size();
        std::printf("%-44s %10zu %8.4f %9.3f %8u %10.1f%s\n", variants[k].name, bytes,
                    static_cast<double>(bytes) / static_cast<double>(ref.two_bit),
                    static_cast<double>(bytes) / static_cast<double>(ref.defl_best), opened[k].record_count,
                    lookup_ns[k], sink == 0x7FFFFFFF ? "!" : "");
    }
    return std::move(tables[0]);
}

// flock_table_open (CRC + full validation), best of 5, and the table's layout.
flock_table_t open_table(const std::vector<uint8_t>& table)
{
    flock_table_t t;
    double open_best = 1e9;
    for (int i = 0; i < 5; ++i) {
        const auto to = Clock::now();
        if (flock_table_open(&t, table.data(), table.size()) != FLOCK_OK) {
            throw flockgen::Error("table does not open");
        }
        open_best = std::min(open_best, seconds_since(to));
    }
    uint32_t hb, sb, rb, pb, cb;
    flock_table_layout(&t, &hb, &sb, &rb, &pb, &cb);
    std::printf("\ntable layout: header %u, slice index %u, record index %u, payload %u, crc %u bytes;"
                " %u of %u slices distinct (%.1f%%)\n",
                hb, sb, rb, pb, cb, t.record_count, t.slice_count,
                100.0 * t.record_count / static_cast<double>(t.slice_count));
    std::printf("open (CRC-32 + full validation): %.2f ms (best of 5); sizeof(flock_table_t) = %zu bytes\n",
                1e3 * open_best, sizeof(flock_table_t));
    return t;
}

// SCHED_FIFO priority 1 for the latency passes when asked and allowed; returns whether it is on.
bool enter_fifo(bool rt)
{
    bool fifo = false;
    if (rt) {
        sched_param sp{};
        sp.sched_priority = 1;
        fifo = sched_setscheduler(0, SCHED_FIFO, &sp) == 0;
    }
    std::printf("\nlatency scheduling: %s\n", fifo ? "SCHED_FIFO priority 1" : "normal (SCHED_OTHER)");
    return fifo;
}

void leave_fifo(bool fifo)
{
    if (fifo) {
        sched_param sp{};
        sp.sched_priority = 0;
        sched_setscheduler(0, SCHED_OTHER, &sp);
    }
}

struct FullPath {
    Stats first;  // first pass
    Stats best3;  // best of 3 passes per state
};

// Full path flock_table_decide over the random pairs, each call timed alone, 3 passes.
FullPath full_path_latency(const flock_table_t& t, const std::vector<Pair>& pairs)
{
    const std::size_t lookups = pairs.size();
    const Stats timer = timer_only(lookups);
    const double overhead = timer.median;
    std::vector<double> ns(lookups), best(lookups, 1e18);
    std::size_t clamped = 0, limited = 0;
    for (int pass = 0; pass < 3; ++pass) {
        for (std::size_t i = 0; i < lookups; ++i) {
            flock_decision_t d;
            const auto a = Clock::now();
            const int st = flock_table_decide(&t, &pairs[i].leader, &pairs[i].follower, pairs[i].prev_cmd_rad, &d);
            const auto b = Clock::now();
            const double x = std::chrono::duration<double, std::nano>(b - a).count();
            if (pass == 0) {
                ns[i] = x;
                if (st < 0) {
                    throw flockgen::Error("decide failed on a random state");
                }
                clamped += st == FLOCK_CLAMPED;
                limited += d.rate_limited;
            }
            best[i] = std::min(best[i], x);
        }
    }
    const Stats s1 = stats_of(ns);
    const Stats sb3 = stats_of(best);
    std::printf("full path flock_table_decide, %zu random states (%.1f%% clamped, %.1f%% rate-limited),"
                " each call timed alone\n  (steady_clock, timer overhead %.1f ns included):\n",
                lookups, 100.0 * static_cast<double>(clamped) / static_cast<double>(lookups),
                100.0 * static_cast<double>(limited) / static_cast<double>(lookups), overhead);
    std::printf("  first pass:            median %7.1f ns  p99 %7.1f ns  p99.9 %7.1f ns  max %9.1f ns  mean %6.1f ns\n",
                s1.median, s1.p99, s1.p999, s1.max, s1.mean);
    std::printf("  best of 3 passes/state: median %7.1f ns  p99 %7.1f ns  p99.9 %7.1f ns  max %9.1f ns\n",
                sb3.median, sb3.p99, sb3.p999, sb3.max);
    std::printf("  calls over 5 us: first pass %zu of %zu, best of 3 %zu; noise floor (%zu timer-only"
                " pairs): median %.1f ns, p99.9 %.1f ns, max %.1f ns\n",
                count_over(ns, 5000.0), lookups, count_over(best, 5000.0), lookups, timer.median, timer.p999,
                timer.max);
    return FullPath{s1, sb3};
}

// Where the time of the full path goes (batch means over the same states).
void time_breakdown(const flock_table_t& t, const std::vector<Pair>& pairs)
{
    const std::size_t lookups = pairs.size();
    std::vector<float> zs(lookups * FLOCK_DIMS);
    std::vector<uint32_t> is(lookups * FLOCK_DIMS), fl(lookups);
    uint32_t mask = 0;
    auto tb = Clock::now();
    for (std::size_t i = 0; i < lookups; ++i) {
        flock_relative_state(&pairs[i].leader, &pairs[i].follower, &zs[i * FLOCK_DIMS]);
    }
    const double t_rel = 1e9 * seconds_since(tb) / static_cast<double>(lookups);
    tb = Clock::now();
    for (std::size_t i = 0; i < lookups; ++i) {
        flock_quantize(&t.grid, &zs[i * FLOCK_DIMS], &is[i * FLOCK_DIMS], &mask);
    }
    const double t_q = 1e9 * seconds_since(tb) / static_cast<double>(lookups);
    float g = 0, gsum = 0;
    tb = Clock::now();
    for (std::size_t i = 0; i < lookups; ++i) {
        flock_cost(&t.cost, &zs[i * FLOCK_DIMS], &g, nullptr, nullptr);
        gsum += g;
    }
    const double t_c = 1e9 * seconds_since(tb) / static_cast<double>(lookups);
    for (std::size_t i = 0; i < lookups; ++i) {
        flock_grid_flat_index(&t.grid, &is[i * FLOCK_DIMS], &fl[i]);
    }
    int sink = 0;
    tb = Clock::now();
    for (std::size_t i = 0; i < lookups; ++i) {
        int8_t a;
        flock_table_action(&t, fl[i], &a);
        sink += a;
    }
    const double t_l = 1e9 * seconds_since(tb) / static_cast<double>(lookups);
    tb = Clock::now();
    for (std::size_t i = 0; i < lookups; ++i) {
        flock_decision_t dd;
        flock_table_decide(&t, &pairs[i].leader, &pairs[i].follower, pairs[i].prev_cmd_rad, &dd);
        sink += dd.action;
    }
    const double t_d = 1e9 * seconds_since(tb) / static_cast<double>(lookups);
    std::printf("mean per call (batch, no timer): relative state %.1f ns, quantize %.1f ns, cost %.1f ns,"
                " table lookup %.1f ns; decide %.1f ns%s\n",
                t_rel, t_q, t_c, t_l, t_d, (sink == 0x7FFFFFFF || gsum < 0) ? "!" : "");
}

// Lookup-only flock_table_action over the random flats, each call timed.
void lookup_latency(const flock_table_t& t, const std::vector<uint32_t>& flats)
{
    std::vector<double> lk(flats.size());
    for (std::size_t i = 0; i < flats.size(); ++i) {
        int8_t a;
        const auto t1 = Clock::now();
        flock_table_action(&t, flats[i], &a);
        const auto t2 = Clock::now();
        lk[i] = std::chrono::duration<double, std::nano>(t2 - t1).count();
    }
    const Stats sl = stats_of(lk);
    std::printf("lookup only flock_table_action: median %7.1f ns  p99 %7.1f ns  max %9.1f ns\n", sl.median, sl.p99,
                sl.max);
}

// The worst-case state of the table (worst_state()), full path, timed 100000 times.
void worst_case_latency(const flock_table_t& t)
{
    uint32_t group_bytes = 0;
    const uint32_t wf = worst_state(t, &group_bytes);
    uint32_t idx[FLOCK_DIMS];
    float z[FLOCK_DIMS];
    flock_grid_unflatten(&t.grid, wf, idx);
    flock_grid_point(&t.grid, idx, z);
    // Leader at the origin heading east: z1 = x, z2 = y; follower heading z3; rolls z4..z6.
    const flock_aircraft_t leader{0.0f, 0.0f, 0.0f, z[4], 18.0f, z[5]};
    const flock_aircraft_t follower{z[0], z[1], z[2], z[3], 18.0f, 0.0f};
    std::vector<double> wv(100000);
    flock_decision_t d{};
    for (double& x : wv) {
        const auto t1 = Clock::now();
        flock_table_decide(&t, &leader, &follower, z[3], &d);
        const auto t2 = Clock::now();
        x = std::chrono::duration<double, std::nano>(t2 - t1).count();
    }
    const Stats sw = stats_of(wv);
    std::printf("worst-case state (flat %u, longest checkpoint group: %u code bytes; decide hits flat %u):\n"
                "  full path median %7.1f ns  p99 %7.1f ns  max %9.1f ns (100000 calls)\n",
                wf, group_bytes, d.flat, sw.median, sw.p99, sw.max);
}

void print_targets(std::size_t table_bytes, const Reference& ref, const FullPath& fp)
{
    const Stats& s1 = fp.first;
    const Stats& sb3 = fp.best3;
    std::printf("\ntargets: table <= 0.6x per-slice deflate: %.3f (%s); <= 1.5 MB: %zu bytes (%s);"
                " median <= 300 ns: %.1f (%s); max <= 5 us: first pass %.1f ns, best-of-3 %.1f ns (%s)\n",
                static_cast<double>(table_bytes) / static_cast<double>(ref.defl_best),
                static_cast<double>(table_bytes) <= 0.6 * static_cast<double>(ref.defl_best) ? "met" : "MISSED", table_bytes,
                table_bytes <= 1500000 ? "met" : "MISSED", s1.median, s1.median <= 300 ? "met" : "MISSED",
                s1.max, sb3.max, sb3.max <= 5000 ? "met" : "MISSED");
}

}  // namespace

int main(int argc, char** argv)
{
    Options o;
    if (!parse_args(argc, argv, &o)) {
        return 2;
    }
    try {
        const Policy q = load_policy(o.h5);
        const Reference ref = reference_sizes(q, o.xz);
        context_entropy(q, ref);
        std::mt19937_64 rng(42);
        std::vector<uint32_t> flats(o.lookups);
        for (uint32_t& f : flats) {
            f = static_cast<uint32_t>(rng() % q.n);
        }
        const std::vector<uint8_t> main_table = codec_variants(q, ref, flats);
        if (!o.write_path.empty()) {
            flockgen::write_table_file(o.write_path, main_table);
        }
        const flock_table_t t = open_table(main_table);
        const std::vector<Pair> pairs = random_pairs(o.lookups, 7);
        const bool fifo = enter_fifo(o.rt);
        const FullPath fp = full_path_latency(t, pairs);
        time_breakdown(t, pairs);
        lookup_latency(t, flats);
        worst_case_latency(t);
        leave_fifo(fifo);
        print_targets(main_table.size(), ref, fp);
        if (o.codec2) {
            codec2_report(q.p, o.lookups, ref.defl_best, ref.two_bit, main_table, o.rt, o.write2_path);
        }
        if (o.train2) {
            train_codec2(q.p);
        }
    } catch (const std::exception& e) {
        std::fprintf(stderr, "table_size_latency: %s\n", e.what());
        return 1;
    }
    return 0;
}
