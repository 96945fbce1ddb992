// make_table_corpus: writes small policy tables (real writer, synthetic policies) as seed
// inputs for tests/fuzz/fuzz_table (and fuzz_inspect), in both codecs (c2-*: codec 2). Some carry 52 trailing bytes = 13 floats (two aircraft
// states and a previous command) that the fuzz target feeds to flock_table_decide().
// Usage: make_table_corpus OUT_DIR
#include <cstdio>
#include <cstring>
#include <exception>
#include <string>
#include <vector>

#include "table_fixture.hpp"

namespace {

void append_tail(std::vector<uint8_t>& b)
{
    const float v[13] = {0.0f, 0.0f, 0.3f, 0.1f, 18.0f, 0.17f, 40.0f, -25.0f, 0.5f, -0.2f, 18.0f, 0.0f, 0.0f};
    const std::size_t at = b.size();
    b.resize(at + sizeof v);
    std::memcpy(b.data() + at, v, sizeof v);
}

}  // namespace

int main(int argc, char** argv)
{
    if (argc != 2) {
        std::fprintf(stderr, "usage: make_table_corpus OUT_DIR\n");
        return 2;
    }
    try {
        struct Seed {
            const char* name;
            uint32_t n1, n2, n3, nc;
            bool noise;
            uint32_t ckpt;
            bool dedup;
            bool tail;
            bool wide;
            uint32_t codec = FLOCK_TBL_CODEC_ROWRUN;
            uint32_t budget = FLOCK_TBL_C2_DEFAULT_BUDGET;  // codec 2
        };
        const Seed seeds[] = {
            {"smooth-13x11x4x3", 13, 11, 4, 3, false, 16, true, true, false},
            {"smooth-13x11x4x3-ckpt2", 13, 11, 4, 3, false, 2, true, false, false},
            {"smooth-21x21x6x3-nodedup", 21, 21, 6, 3, false, 4, false, true, false},
            {"noise-9x7x2x3", 9, 7, 2, 3, true, 3, true, false, false},
            {"long-rows-200x3x2x1", 200, 3, 2, 1, false, 1, true, true, false},
            {"single-1x1x1x1", 1, 1, 1, 1, false, 16, true, false, false},
            {"wide-13x20x4x3", 13, 20, 4, 3, false, 4, true, true, true},
            {"c2-smooth-13x11x4x3", 13, 11, 4, 3, false, 8, true, true, false, FLOCK_TBL_CODEC_EDGE, 32},
            {"c2-smooth-21x21x6x3-nodedup", 21, 21, 6, 3, false, 8, false, false, false, FLOCK_TBL_CODEC_EDGE, 16},
            {"c2-noise-9x7x2x3", 9, 7, 2, 3, true, 8, true, true, false, FLOCK_TBL_CODEC_EDGE, 8},
            {"c2-long-rows-200x3x2x1", 200, 3, 2, 1, false, 8, true, false, false, FLOCK_TBL_CODEC_EDGE, 128},
            {"c2-single-1x1x1x1", 1, 1, 1, 1, false, 8, true, true, false, FLOCK_TBL_CODEC_EDGE, 1},
            {"c2-wide-13x20x4x3", 13, 20, 4, 3, false, 8, true, false, true, FLOCK_TBL_CODEC_EDGE, 4},
        };
        for (const Seed& s : seeds) {
            const flock_grid_t g = fixture::small_grid(s.n1, s.n2, s.n3, s.nc);
            const std::vector<int8_t> f0 = s.noise ? fixture::noise_policy(g, 7) : fixture::smooth_policy(g);
            flockgen::TableCodecOptions o;
            o.checkpoint_rows = s.ckpt;
            o.dedup_slices = s.dedup;
            o.wide_fields = s.wide;
            o.codec = s.codec;
            o.decision_budget = s.budget;
            std::vector<uint8_t> b = flockgen::TableWriter(o).encode(fixture::meta_for(g), f0);
            if (s.tail) {
                append_tail(b);
            }
            flockgen::write_table_file(std::string(argv[1]) + "/" + s.name + ".flkt", b);
            std::printf("%s: %zu bytes\n", s.name, b.size());
        }
    } catch (const std::exception& e) {
        std::fprintf(stderr, "make_table_corpus: %s\n", e.what());
        return 1;
    }
    return 0;
}
