// policy_h5.hpp - writing and reading policy.h5 (layout: docs/policy-h5.md).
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
//   flockgen::PolicyFile p = flockgen::read_policy_h5("policy.h5");
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "flockgen/config.hpp"
#include "flockgen/roll_data.hpp"
#include "flockgen/samples.hpp"
#include "flockgen/solver.hpp"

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
    /// The temporary file being written (renamed onto the target by finish()).
    const std::string& temp_path() const;

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

/// Contents of a policy.h5 (values loaded only when asked).
struct PolicyFile {
    flock_grid_t grid{};
    flock_cost_params_t cost{};
    double airspeed_mean_mps = 0, airspeed_sigma_mps = 0, step_s = 0, gravity_mps2 = 0;
    uint32_t horizon_k = 0, samples_np = 0;
    uint64_t seed = 0, config_hash = 0;
    std::string config;       ///< canonical TOML
    std::string flock_version;
    SampleSet samples;
    std::vector<float> v0, v1;
    std::vector<int8_t> f0;
};

/// Reads policy.h5; with load_values, also /F0, /V0 and /stages/V1.
/// Throws Error with one line naming the file and the problem.
PolicyFile read_policy_h5(const std::string& path, bool load_values = true);

/// Reads one float32 stage dataset ("/V0", "/stages/V2", ...) or int8 ("/F0", ...).
std::vector<float> read_policy_values(const std::string& path, const std::string& dataset);
std::vector<int8_t> read_policy_actions(const std::string& path, const std::string& dataset);

}  // namespace flockgen
