// horizons.hpp - many horizons from one solve (docs/generator.md, "Many horizons").
//
// The backward recursion from V_K = g is the same arithmetic whatever K is, so
// stage k of a K-stage solve (V_k, F_k: K - k steps of look-ahead) is stage 0 of
// a (K - k)-stage solve with the same configuration and seed (docs/model.md,
// "The DP"). HorizonFanout is a StageSink that hands stage k of one solve of the
// largest horizon to one PolicyWriter per horizon h as its stage k - (K - h), so
// each policy.h5 (V_1 for the audit, every stage with keep_stages, F_0 and V_0)
// and its table are byte for byte what a separate solve of h writes.
//
// Example:
//   HorizonFanout fan(16, {{4, c4, "p-k4.h5", "p-k4.flkt"}, {16, c16, ...}}, samples, roll, codec);
//   solver.solve(16, &fan, &progress);   // every file written by the end
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "flockgen/config.hpp"
#include "flockgen/policy_file.hpp"
#include "flockgen/roll_data.hpp"
#include "flockgen/samples.hpp"
#include "flockgen/solver.hpp"
#include "flockgen/table_writer.hpp"

namespace flockgen {

class HorizonFanout : public StageSink {
public:
    struct Target {
        uint32_t k = 0;       ///< this file's horizon (config.horizon_k)
        Config config;        ///< the configuration a separate solve of k would use
        std::string output;   ///< policy.h5 path
        std::string table;    ///< table path; empty: no table
    };
    /// What was written for one target, in the order written (largest look-ahead last).
    struct Written {
        uint32_t k = 0;
        std::string output, table;
        std::size_t table_bytes = 0;
        double seconds = 0.0;  ///< from construction until this file was complete
        uint64_t turns[3] = {0, 0, 0};  ///< F_0: decrease, hold, increase
        uint64_t config_hash = 0;
    };

    /// solve_k: the horizon solved (the largest target's k). Throws Error on a
    /// target with k = 0, k > solve_k or a repeated k.
    HorizonFanout(uint32_t solve_k, std::vector<Target> targets, const SampleSet& samples, const RollData& roll,
                  const TableCodecOptions& codec);
    ~HorizonFanout() override;

    void stage(uint32_t k, const float* v, const int8_t* f) override;
    const std::vector<Written>& written() const { return written_; }

private:
    struct Open {
        Target target;
        std::unique_ptr<PolicyWriter> writer;
    };
    uint32_t solve_k_;
    TableCodecOptions codec_;
    std::vector<Open> open_;
    std::vector<Written> written_;
    double t0_;
};

/// The path of horizon k's file: "-k<k>" before the extension ("out/policy.h5" -> "out/policy-k8.h5").
std::string horizon_path(const std::string& path, uint32_t k);

}  // namespace flockgen
