// table_writer.hpp - writes the runtime's policy table (docs/table-format.md) from F_0.
//
// The format's constants come from flock/table_format.h, the header the C
// reader includes too. Every table written is opened with the runtime's own
// reader (flock_table_open) before it is returned, and, unless switched off,
// every state is looked up and compared with F_0: a table that leaves the
// writer is one the runtime accepts and decodes losslessly.
//
// Example:
//   flockgen::PolicyF0 policy = flockgen::read_policy_f0("policy.h5");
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
#include "flock/table_format.h"

namespace flockgen {

// Everything the table header carries besides the policy itself.
struct TableMeta {
    flock_grid_t grid{};
    flock_cost_params_t cost{};
    double airspeed_mean_mps = 0.0;
    double airspeed_sigma_mps = 0.0;
    double step_s = 0.0;
    double gravity_mps2 = 0.0;
    uint32_t horizon_k = 0;
    uint32_t samples_np = 0;
    uint64_t seed = 0;
    uint64_t config_hash = 0;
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

// F_0 and its metadata as read from a policy.h5 (docs/policy-h5.md).
struct PolicyF0 {
    TableMeta meta;
    std::vector<int8_t> f0;
};

// Reads /grid, /params and /F0 of a policy.h5 (only F0 of the datasets: the
// paper policy needs 120 MB). Throws flockgen::Error with the file and the
// offending object on any problem (missing, wrong type, shape).
PolicyF0 read_policy_f0(const std::string& h5_path);

// Only the metadata (/grid, /params) of a policy.h5. Throws like read_policy_f0.
TableMeta read_policy_meta(const std::string& h5_path);

// The file name extension of policy tables.
#define FLOCK_TABLE_FILE_EXT ".flkt"

// The table's default path next to an HDF5 file: "dir/policy.h5" -> "dir/policy.flkt"
// (a name not ending in ".h5" gets ".flkt" appended).
std::string table_path_for(const std::string& h5_path);

// Writes bytes to path atomically (temporary file in the same folder, then
// rename); an existing file is replaced only when the new one is complete.
// Throws flockgen::Error naming the path on failure.
void write_table_file(const std::string& path, const std::vector<uint8_t>& bytes);

// Reads a whole file. Throws flockgen::Error naming the path on failure.
std::vector<uint8_t> read_file_bytes(const std::string& path);

// `flockgen pack`: read_policy_f0 + encode + write_table_file. Returns the size written.
std::size_t pack_policy(const std::string& h5_path, const std::string& table_path,
                        const TableCodecOptions& options = TableCodecOptions{});

}  // namespace flockgen

#endif  // FLOCKGEN_TABLE_WRITER_HPP
