// distributed.hpp - flockgen on MPI: the slices of each stage split over ranks
// (docs/generator.md "On a cluster"). Built with FLOCK_WITH_MPI (FLOCKGEN_MPI = 1).
//
// Every slice of a stage is computed by exactly one rank with the single-process
// code (Solver::backup_slices, docs/model.md "The DP"), so the result is the
// same bit for bit for any number of ranks. Ranks on one node share V_{k+1},
// V_k and F_k (MPI-3 shared windows, each rank writing its slices in place);
// the nodes exchange each new stage with MPI_Allgatherv. Rank 0 writes the outputs.
//
// Errors: every collective point is an agreement (MpiJob::agree): a rank that
// fails joins the next one with its error, the lowest failing rank prints one
// line, and every rank stops with exit status 1 (no output is left: the writer
// is rank 0's atomic file).
//
// Example (main.cpp):
//   flockgen::MpiJob job(&argc, &argv);      // MPI only under mpirun / srun
//   if (!job.agree(error)) return 1;          // after set-up, on every rank
//   flockgen::MpiStages& x = job.stages(solver, true);
//   solver.solve(k, job.root() ? &writer : nullptr, progress, &x);
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "flockgen/error.hpp"
#include "flockgen/solver.hpp"

namespace flockgen {

/// An error already reported (by the lowest failing rank): exit 1, print nothing.
class ReportedError : public Error {
public:
    ReportedError() : Error("error reported by the failing rank") {}
};

class MpiStages;

/// This process's place in the MPI job (MPI_COMM_WORLD).
class MpiJob {
public:
    /// Starts MPI when an MPI launcher started this process (mpirun, srun:
    /// OMPI_COMM_WORLD_SIZE, PMI_SIZE or PMIX_RANK set); otherwise a job of one
    /// process that never calls MPI.
    MpiJob(int* argc, char*** argv);
    ~MpiJob();  ///< frees the stages' windows, then MPI_Finalize
    MpiJob(const MpiJob&) = delete;
    MpiJob& operator=(const MpiJob&) = delete;

    bool active() const { return active_; }
    int rank() const { return rank_; }
    int size() const { return size_; }
    bool root() const { return rank_ == 0; }

    /// A collective agreement: error empty = this rank is fine. True when every
    /// rank is; otherwise the lowest failing rank prints "flockgen: error: ..."
    /// ("rank r: " before the text where r is not 0) and every rank gets false.
    /// A single process prints its own error. Call on every rank at the same point.
    bool agree(const std::string& error);

    /// The stage exchange for solver (collective; allocates the arrays).
    /// shared: ranks on one node share the arrays (MPI_COMM_TYPE_SHARED);
    /// otherwise every rank holds them all (as one rank per node would).
    MpiStages& stages(const Solver& solver, bool shared);

private:
    bool active_ = false;
    int rank_ = 0, size_ = 1;
    std::unique_ptr<MpiStages> stages_;
};

/// Traffic and balance of a distributed solve, for the summary and docs/RESULTS.md.
struct MpiStats {
    int ranks = 1, nodes = 1, node_ranks = 1;
    uint64_t node_bytes = 0;             ///< V_{k+1}, V_k, F_k held by each node
    uint64_t exchange_bytes = 0;         ///< bytes each node receives per stage (Allgatherv)
    uint64_t reduce_bytes = 0;           ///< bytes of the per-slice times, per stage and rank
    double compute_s = 0, wait_s = 0;    ///< this rank: in its slices, in the collectives
    double imbalance = 1.0;              ///< last stage: slowest rank's slice time / mean
    std::vector<uint64_t> peak_rss;      ///< rank 0: every rank's peak RSS at the end of the solve
    std::vector<double> cpu_s;           ///< rank 0: every rank's CPU time (user + sys) by then
};

/// StageExchange over MPI ranks (see the file comment).
class MpiStages : public StageExchange {
public:
    MpiStages(MpiJob& job, const Solver& solver, bool shared);
    ~MpiStages() override;
    MpiStages(const MpiStages&) = delete;
    MpiStages& operator=(const MpiStages&) = delete;

    float* values(int which) override { return v_[which]; }
    int8_t* policy() override { return f_; }
    void stage(const Solver& solver, uint32_t k, const std::vector<uint32_t>& reps,
               const std::vector<uint32_t>& copies, const float* v_next, float* v_cur, int8_t* f_cur,
               Progress* progress) override;
    void staged(uint32_t k) override;
    void finish(const float* v0, const int8_t* f0, Solution& sol) override;

    const MpiStats& stats() const { return stats_; }

    /// Contiguous ranges of slices [cut[p], cut[p + 1]) for `parts` ranks with
    /// about equal sums of weight (the costs of the slices): cut.size() == parts + 1.
    static std::vector<uint32_t> partition(const std::vector<double>& weight, int parts);

private:
    struct Impl;
    void sync();
    void agree_or_throw(const std::string& error);
    MpiJob& job_;
    std::unique_ptr<Impl> impl_;
    float* v_[2] = {nullptr, nullptr};
    int8_t* f_ = nullptr;
    MpiStats stats_;
};

}  // namespace flockgen
