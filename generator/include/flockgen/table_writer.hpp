// table_writer.hpp - writes the runtime's policy table (docs/table-format.md) from F_0.
//
// The format's constants come from flock/table_format.h, the header the C
// reader includes too. Every table written is opened with the runtime's own
// reader (flock_table_open) before it is returned, and, unless switched off,
// every state is looked up and compared with F_0: a table that leaves the
// writer is one the runtime accepts and decodes losslessly.
//
// The header's parameters are those of flock/policy_meta.h (the one list of the
// metadata fields); reading them from a policy.h5 is flockgen/policy_file.hpp's
// part (read_policy_f0()), not this one's: the table writer needs no HDF5.
//
// Example:
//   flockgen::PolicyF0 policy = flockgen::read_policy_f0("policy.h5");   // policy_file.hpp
//   flockgen::TableWriter writer;               // default codec options
//   std::vector<uint8_t> table = writer.encode(policy.meta, policy.f0);
//   flockgen::write_table_file("policy.flkt", table);
#ifndef FLOCKGEN_TABLE_WRITER_HPP
#define FLOCKGEN_TABLE_WRITER_HPP

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "flock/model.h"
#include "flock/policy_meta.h"
#include "flock/table_format.h"

namespace flockgen {

// Everything the table header carries besides the policy itself: the grid and
// the fields of FLOCK_POLICY_PARAMS (flock/policy_meta.h), all zero to start with.
struct TableMeta : flock_policy_meta_t {
    TableMeta() : flock_policy_meta_t{} {}
};

// Codec choices. The defaults are what flockgen writes; the others exist so the
// benchmark can measure what each part of the codec buys.
struct TableCodecOptions {
    bool dedup_slices = true;  // identical (z1, z2) slices share one record
    bool copy_rows = true;     // a row equal to the row above is a copy token
    uint32_t checkpoint_rows = FLOCK_TBL_DEFAULT_CHECKPOINT_ROWS;  // rows between checkpoints
    bool verify_all = true;    // look every state up in the written table
    bool wide_fields = false;  // 4-byte slice ids and checkpoints even where 2 would do (tests)
    // Codec 1 (FLOCK_TBL_CODEC_ROWRUN, byte tokens) or 2 (FLOCK_TBL_CODEC_EDGE, edge-following
    // context model + range coder: about 0.4x the size, lookups decode up to B decisions).
    // copy_rows and checkpoint_rows are codec 1's; codec 2 always uses row copies.
    uint32_t codec = FLOCK_TBL_CODEC_ROWRUN;
    // Codec 2: rows are grouped so that a lookup decodes at most this many decisions (where one
    // row alone needs more, its group is that row); the header records the largest group.
    uint32_t decision_budget = FLOCK_TBL_C2_DEFAULT_BUDGET;
};

// One context of codec 2's static model: how often its decision is 0 and 1 when the given
// slices are coded, and the probability of a 0 the model has (in 1/4096).
struct Codec2ContextCount {
    uint64_t zeros = 0, ones = 0;
    uint32_t model_p0 = 0;
};

// Every context of codec 2's model over slices (n1 * n2 values each, z1 fastest) coded with
// the decision budget: what the model's probabilities are trained from (table_size_latency
// --train-codec2). Raw bits are not counted.
std::vector<Codec2ContextCount> codec2_context_counts(const std::vector<const int8_t*>& slices, uint32_t n1,
                                                      uint32_t n2, uint32_t budget);

// Encodes F_0 (values -1/0/+1, flat index order of model.h, one per grid point).
class TableWriter {
public:
    explicit TableWriter(TableCodecOptions options = TableCodecOptions{});
    // Returns the table's bytes. Throws flockgen::Error for a bad grid,
    // parameters, size or value (the message names the first bad state) and
    // if the self-check fails.
    std::vector<uint8_t> encode(const TableMeta& meta, const std::vector<int8_t>& f0) const;
    std::vector<uint8_t> encode(const TableMeta& meta, const int8_t* f0, std::size_t count) const;

private:
    TableCodecOptions options_;
};

// The file name extension of policy tables.
#define FLOCK_TABLE_FILE_EXT ".flkt"

// The table's default path next to an HDF5 file: "dir/policy.h5" -> "dir/policy.flkt"
// (a name not ending in ".h5" gets ".flkt" appended).
std::string table_path_for(const std::string& h5_path);

// Writes bytes to path atomically (flock/atomic_file.h: a temporary file with a
// unique name in the same folder, then rename); an existing file is replaced
// only when the new one is complete, and concurrent writers of one path do not
// collide. Throws flockgen::Error naming the path on failure.
void write_table_file(const std::string& path, const std::vector<uint8_t>& bytes);

// Reads a whole file. Throws flockgen::Error naming the path on failure.
std::vector<uint8_t> read_file_bytes(const std::string& path);

}  // namespace flockgen

#endif  // FLOCKGEN_TABLE_WRITER_HPP
