// table_codec2.hpp - codec 2 of the policy table writer (docs/table-format.md, "Codec 2"):
// one (z1, z2) slice -> one record, with the static context model of runtime/src/table_codec2.h.
// Internal to the table writer (generator/src/table_writer.cpp) and the benchmark.
#ifndef FLOCKGEN_TABLE_CODEC2_HPP
#define FLOCKGEN_TABLE_CODEC2_HPP

#include <cstdint>
#include <vector>

namespace flockgen {
namespace codec2 {

// One encoded slice: the record is head, then offsets (the writer's checkpoint width each),
// then code.
struct SliceCode {
    std::vector<uint8_t> head;      // byte 0 (action set, group count), escape, group start rows
    std::vector<uint32_t> offsets;  // code offsets of groups 1 .. G-1
    std::vector<uint8_t> code;      // the groups' range-coder streams
    uint32_t max_decisions = 0;     // decisions of the costliest group (what its last state's lookup decodes)
    uint32_t groups = 0;
};

// Encodes one n1 x n2 slice (values -1/0/+1, z1 fastest; n1 <= FLOCK_TBL_C2_MAX_N1): rows are
// grouped so that a group holds at most `budget` decisions where a row allows (a group's first
// row alone may need more).
SliceCode encode_slice(const int8_t* slice, uint32_t n1, uint32_t n2, uint32_t budget);

// Adds the decisions the slice's coding makes to counts[2 * ctx + bit] (for training the
// model's probabilities: table_size_latency --train-codec2). Raw bits are not counted.
void count_contexts(const int8_t* slice, uint32_t n1, uint32_t n2, uint32_t budget, std::vector<uint64_t>& counts);

}  // namespace codec2
}  // namespace flockgen

#endif  // FLOCKGEN_TABLE_CODEC2_HPP
