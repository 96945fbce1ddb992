// policy_file.hpp - writing and reading policy.h5 (layout: docs/policy-h5.md), the
// generator's side of the one reader and writer in policy-files/
// (flock/policy_files.h): these wrap it in the generator's types and turn its
// errors into flockgen::Error.
//
// PolicyWriter is a StageSink: hand it to Solver::solve() and it stores the
// stages it needs as they are computed (always V_1, for the Bellman audit;
// every V_k and F_k with keep_stages), then finish(solution) stores F_0 and V_0
// and renames the temporary file onto the target. Nothing is left behind if
// the writer is destroyed before finish() (an error, Ctrl-C via exception).
// The solution stays with the caller, so a table writer can run after it.
// File bytes are reproducible: no timestamps, chunks compressed in a fixed
// order (in parallel, written sequentially).
//
// Example:
//   flockgen::PolicyWriter w("policy.h5", config, samples, roll);
//   flockgen::Solution sol = solver.solve(K, &w, &progress);
//   w.finish(sol);                     // sol.f0 still in memory
//   flockgen::PolicyFile p = flockgen::read_policy_file("policy.h5");
//   flockgen::PolicyF0 q = flockgen::read_policy_f0("policy.h5");   // for the table writer
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "flockgen/config.hpp"
#include "flockgen/roll_data.hpp"
#include "flockgen/samples.hpp"
#include "flockgen/solver.hpp"
#include "flockgen/table_writer.hpp"

namespace flockgen {

class PolicyWriter : public StageSink {
public:
    PolicyWriter(const std::string& path, const Config& config, const SampleSet& samples, const RollData& roll);
    ~PolicyWriter() override;
    PolicyWriter(const PolicyWriter&) = delete;
    PolicyWriter& operator=(const PolicyWriter&) = delete;

    void stage(uint32_t k, const float* v, const int8_t* f) override;
    /// Writes /F0 and /V0, closes and renames. Throws Error on failure.
    void finish(const Solution& solution);
    /// The same from F_0 and V_0 of grid size (HorizonFanout: stage 0 of a shorter horizon).
    void finish(const int8_t* f0, const float* v0);
    /// The temporary file being written (renamed onto the target by finish()).
    const std::string& temp_path() const;

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

/// The metadata of `config` as policy.h5 stores it (grid, /params; config_hash of canonical_toml()).
TableMeta policy_meta(const Config& config);

/// Contents of a policy.h5 (values loaded only when asked): the metadata
/// (grid, cost, airspeed, ..., seed, config_hash: TableMeta) and the rest.
struct PolicyFile : TableMeta {
    std::string config;       ///< canonical TOML
    std::string flock_version;
    SampleSet samples;
    std::vector<float> v0, v1;
    std::vector<int8_t> f0;
};

/// Reads policy.h5; with load_values, also /F0, /V0 and /stages/V1.
/// Throws Error with one line naming the file and the problem.
PolicyFile read_policy_file(const std::string& path, bool load_values = true);

/// Reads one float32 stage dataset ("/V0", "/stages/V2", ...) or int8 ("/F0", ...).
std::vector<float> read_policy_values(const std::string& path, const std::string& dataset);
std::vector<int8_t> read_policy_actions(const std::string& path, const std::string& dataset);

/// F_0 and its metadata as read from a policy.h5.
struct PolicyF0 {
    TableMeta meta;
    std::vector<int8_t> f0;
};

/// Reads /grid, /params and /F0 of a policy.h5 (only F0 of the datasets: the
/// paper policy needs 120 MB). Throws Error with the file and the offending
/// object on any problem (missing, wrong type, shape, a value out of its limit).
PolicyF0 read_policy_f0(const std::string& h5_path);

/// Only the metadata (/grid, /params) of a policy.h5. Throws like read_policy_f0.
TableMeta read_policy_meta(const std::string& h5_path);

/// `flockgen pack`: read_policy_f0 + encode + write_table_file. Returns the size written.
std::size_t pack_policy(const std::string& h5_path, const std::string& table_path,
                        const TableCodecOptions& options = TableCodecOptions{});

}  // namespace flockgen
