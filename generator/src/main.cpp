// flockgen - computes the follower policy (docs/model.md).
//
//   flockgen [solve] [options]         solve the DP, write policy.h5 (default preset: flock)
//   flockgen roll-model -o roll.h5     write synthetic roll-response data
//   flockgen roll-data -o roll.h5 --dt S < trajectories   write roll data from text (flock-rollid)
//   flockgen pack policy.h5 -o policy.flkt   write the runtime's policy table
//   flockgen sweep LIST -o DIR         solve every config of a list (docs/generator.md)
//   mpirun -np N flockgen ...          solve and sweep on N MPI ranks (FLOCK_WITH_MPI)
//
// Pipeline of `solve`: config -> roll-response data -> transition samples ->
// value iteration -> policy.h5. Exit codes (docs/architecture.md): 0 ok, 1 the run
// failed, 2 usage, 3 a bad input file, 4 an output cannot be written; one line on stderr.
#include <omp.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include <algorithm>
#include <fstream>
#include <iostream>
#include <sstream>
#include <CLI/CLI.hpp>

#include "flock/atomic_file.h"
#include "flock/host/exit.h"
#include "flockgen/config.hpp"
#include "flockgen/error.hpp"
#include "flockgen/horizons.hpp"
#include "flockgen/policy_file.hpp"
#include "flockgen/progress.hpp"
#include "flockgen/resources.hpp"
#include "flockgen/roll_data.hpp"
#include "flockgen/samples.hpp"
#include "flockgen/solver.hpp"
#include "flockgen/sweep.hpp"
#include "flockgen/table_writer.hpp"
#if FLOCKGEN_MPI
#include "flockgen/distributed.hpp"
#else
namespace flockgen {
// The build without MPI: always a job of one process.
class ReportedError : public Error {
public:
    ReportedError() : Error("error reported") {}
};
class MpiJob {
public:
    MpiJob(int*, char***) {}
    bool active() const { return false; }
    bool root() const { return true; }
    int size() const { return 1; }
    bool agree(const std::string& error) { return error.empty(); }
};
}  // namespace flockgen
#endif

namespace {

using namespace flockgen;

// Options shared by the subcommands that build a Config.
struct ConfigOptions {
    std::string preset = "flock";  // the default (docs/generator.md, "Defaults"); paper: Table I
    std::string file;
    std::vector<std::string> sets;
    int64_t seed = -1;

    void add_to(CLI::App& app)
    {
        app.add_option("--preset", preset, "Parameter preset: flock (default: paper grid, K = 8, fitted leader), paper (Table I), quick, tiny, fine");
        app.add_option("-c,--config", file, "TOML config file (docs/generator.md)");
        app.add_option("--set", sets, "Override one key, e.g. --set solver.samples_np=200 (repeatable)");
        app.add_option("--seed", seed, "Random seed (solver.seed; roll.seed for roll-model)")->check(CLI::NonNegativeNumber);
    }
    // The preset and the config file: a file that cannot be read or parsed is a bad input.
    Config from_file() const
    {
        Config c = preset_config();
        if (file.empty()) return c;
        try {
            apply_toml_file(c, file);
        } catch (const Error& e) {
            throw Error::bad_input(e.what());
        }
        return c;
    }
    Config build() const
    {
        Config c = from_file();
        for (const auto& s : sets) {
            try {
                apply_override(c, s);
            } catch (const Error& e) {
                throw Error::usage(e.what());
            }
        }
        return c;
    }
    // A configuration that does not validate is the config file's fault (a bad input) when
    // the preset and the file alone do not validate either, else the command line's.
    void validate(const Config& c) const
    {
        try {
            c.validate();
        } catch (const Error& e) {
            if (!file.empty() && !valid(from_file())) throw Error::bad_input(e.what());
            throw Error::usage(e.what());
        }
    }

private:
    Config preset_config() const
    {
        try {
            return Config::preset(preset);
        } catch (const Error& e) {
            throw Error::usage(e.what());
        }
    }
    static bool valid(const Config& c)
    {
        try {
            c.validate();
            return true;
        } catch (const Error&) {
            return false;
        }
    }
};

struct SolveOptions {
    ConfigOptions config;
    std::string output = "policy.h5";
    std::string roll_file;
    std::string table;  // policy table path (default: next to output, .flkt)
    bool no_table = false;
    TableCodecOptions table_codec;  // --table-codec, --table-budget
    static constexpr int64_t kUnset = INT64_MIN;
    int64_t samples = kUnset, horizon = kUnset, deflate = kUnset;
    std::vector<int64_t> horizons;  // --horizons: one file per K from one solve of the largest
    std::string solver_mode;        // --solver: solver.mode
    std::string kernel = "merged";  // --kernel: the hot loop (Solver::set_kernel)
    int threads = 0;
    bool mirror = false, keep_stages = false, quiet = false, print_config = false, dry_run = false;
    double memory_limit_gib = 0;
    bool mpi_private = false;  // every rank holds all arrays (as one rank per node would)
};

// What one solve did, for the sweep's summary table.
struct SolveReport {
    std::string preset;
    uint64_t states = 0, hash = 0, table_bytes = 0, peak_bytes = 0;
    uint32_t samples = 0, horizon = 0;
    double seconds = 0, hold = 0;
};

// The project's exit code of each kind of error (docs/architecture.md, "Exit status").
int exit_code(Error::Kind kind)
{
    switch (kind) {
    case Error::Kind::usage: return HOST_EXIT_USAGE;
    case Error::Kind::bad_input: return HOST_EXIT_BAD_INPUT;
    case Error::Kind::io: return HOST_EXIT_IO;
    case Error::Kind::failure: break;
    }
    return HOST_EXIT_FAILURE;
}

// Fails early (before any work) when the output's directory cannot take it.
void check_writable(const std::string& path)
{
    const auto slash = path.rfind('/');
    const std::string dir = slash == std::string::npos ? "." : (slash == 0 ? "/" : path.substr(0, slash));
    if (access(dir.c_str(), W_OK | X_OK) != 0)
        throw Error::io("cannot create '" + path + "': directory '" + dir + "': " + std::strerror(errno));
}

// --horizons: solver.horizon_k becomes the largest; each target's config is the
// one a separate `--horizon K` run would use (its hash, its policy.h5 metadata).
std::vector<HorizonFanout::Target> horizon_targets(const SolveOptions& o, Config& c)
{
    if (o.horizon != SolveOptions::kUnset) throw Error::usage("--horizon and --horizons exclude each other");
    if (!o.table.empty()) throw Error::usage("--table cannot name one table for several --horizons (tables go next to each output)");
    std::vector<HorizonFanout::Target> targets;
    int64_t largest = 0;
    for (int64_t k : o.horizons) {
        HorizonFanout::Target t;
        t.config = c;
        t.config.horizon_k = k;
        t.config.validate();
        t.k = static_cast<uint32_t>(k);
        t.output = horizon_path(o.output, t.k);
        if (!o.no_table) t.table = table_path_for(t.output);
        targets.push_back(std::move(t));
        largest = std::max(largest, k);
    }
    c.horizon_k = largest;
    return targets;
}

void print_written(const HorizonFanout::Written& w)
{
    const double n = static_cast<double>(w.turns[0] + w.turns[1] + w.turns[2]);
    std::fprintf(stderr,
                 "flockgen: K = %u: wrote %s%s%s at %.1f s; F0: %.1f%% decrease, %.1f%% hold, %.1f%% increase; "
                 "config hash %016llx\n",
                 w.k, w.output.c_str(), w.table.empty() ? "" : " and ", w.table.c_str(), w.seconds, 100.0 * static_cast<double>(w.turns[0]) / n,
                 100.0 * static_cast<double>(w.turns[1]) / n, 100.0 * static_cast<double>(w.turns[2]) / n,
                 static_cast<unsigned long long>(w.config_hash));
}

// --solver average: the stationary policy, one line per iteration (docs/model.md).
Solution solve_average(const Config& c, const Solver& solver, PolicyWriter& writer, bool quiet)
{
    StationaryOptions so;
    so.tolerance_m = c.tolerance_m;
    so.max_iterations = static_cast<uint32_t>(c.max_iterations);
    so.log = quiet ? nullptr : stderr;
    const Solution sol = solver.solve_stationary(so, &writer);
    if (!quiet)
        std::fprintf(stderr, "flockgen: stationary policy after %u iterations in %.1f s: span %.3g m < %.3g m, average g per step in [%.6g, %.6g] m\n",
                     sol.horizon_k, sol.seconds, sol.gain_hi - sol.gain_lo, c.tolerance_m, sol.gain_lo, sol.gain_hi);
    return sol;
}

// Every rank runs the same set-up; job.agree() is the collective point at
// which a rank's error stops all of them (distributed.hpp).
void agreed(MpiJob& job)
{
    if (!job.agree("")) throw ReportedError();
}

Config solve_config(const SolveOptions& o)
{
    Config c = o.config.build();
    if (o.config.seed >= 0) c.seed = static_cast<uint64_t>(o.config.seed);
    if (o.samples != SolveOptions::kUnset) c.samples_np = o.samples;
    if (o.horizon != SolveOptions::kUnset) c.horizon_k = o.horizon;
    if (o.deflate != SolveOptions::kUnset) c.deflate_level = o.deflate;
    if (!o.roll_file.empty()) c.roll_file = o.roll_file;
    if (o.mirror) c.mirror = true;
    if (!o.solver_mode.empty()) c.solver_mode = o.solver_mode;
    if (o.keep_stages) c.keep_stages = true;
    o.config.validate(c);
    return c;
}

void print_summary(const SolveOptions& o, const Config& c, const Solution& sol, bool distributed, SolveReport* report)
{
    uint64_t turns[3] = {0, 0, 0};
    for (int8_t f : sol.f0) ++turns[f + 1];
    const double n = static_cast<double>(sol.f0.size());
    if (report) {
        report->seconds = sol.seconds;
        report->hold = 100.0 * static_cast<double>(turns[1]) / n;
        report->peak_bytes = peak_rss_bytes();
    }
    if (o.quiet) return;
    std::fprintf(stderr,
                 "flockgen: wrote %s in %s (%.3g gather-accumulates/s), peak memory %s\n"
                 "flockgen: F0: %.1f%% decrease, %.1f%% hold, %.1f%% increase; config hash %016llx\n",
                 o.output.c_str(), format_duration(sol.seconds).c_str(), static_cast<double>(sol.work) / sol.seconds,
                 format_bytes(peak_rss_bytes()).c_str(), 100.0 * static_cast<double>(turns[0]) / n,
                 100.0 * static_cast<double>(turns[1]) / n, 100.0 * static_cast<double>(turns[2]) / n,
                 static_cast<unsigned long long>(c.hash()));
    // Under MPI each rank counts the reads of its own slices: the ratio is the single process's.
    if (!distributed)
        std::fprintf(stderr, "flockgen: kernel %s: %.4g reads of V_k+1, %.3gx fewer than one per sample and point\n",
                     o.kernel.c_str(), static_cast<double>(sol.gathers),
                     sol.gathers ? static_cast<double>(sol.work) / static_cast<double>(sol.gathers) : 0.0);
}

#if FLOCKGEN_MPI
void print_mpi_summary(const MpiStats& st, double sink_s)
{
    std::string peaks, cpu;
    for (uint64_t b : st.peak_rss) peaks += (peaks.empty() ? "" : ", ") + format_bytes(b);
    for (double t : st.cpu_s) cpu += (cpu.empty() ? "" : ", ") + format_duration(t);
    std::fprintf(stderr,
                 "flockgen: MPI: %d ranks on %d node(s), %s of arrays per node, %s exchanged per stage and node, "
                 "imbalance %.2f; rank 0: %.1f s computing, %.1f s in collectives, %.1f s writing stages; "
                 "peak RSS per rank %s; CPU per rank %s\n",
                 st.ranks, st.nodes, format_bytes(st.node_bytes).c_str(), format_bytes(st.exchange_bytes).c_str(),
                 st.imbalance, st.compute_s, st.wait_s, sink_s, peaks.c_str(), cpu.c_str());
}
#endif

int run_solve(const SolveOptions& o, MpiJob& job, SolveReport* report = nullptr)
{
    Config c = solve_config(o);
    std::vector<HorizonFanout::Target> targets;
    if (!o.horizons.empty() && c.solver_mode != "finite") throw Error::usage("--horizons needs solver.mode = \"finite\"");
    // Both keep whole arrays in one process (the stage control, the fan-out's files).
    if (job.active() && (!o.horizons.empty() || c.solver_mode != "finite"))
        throw Error::usage("--horizons and solver.mode = \"average\" run in one process, not under MPI");
    if (!o.horizons.empty()) targets = horizon_targets(o, c);
    agreed(job);
    if (o.print_config) {
        if (job.root()) std::fputs(c.canonical_toml().c_str(), stdout);
        return 0;
    }
    if (o.threads > 0) omp_set_num_threads(o.threads);
    const bool quiet = o.quiet || !job.root();  // progress and summaries from rank 0 only
    if (job.root()) check_writable(o.output);

    // Roll-response data.
    RollData roll;
    if (!c.roll_file.empty()) {
        roll = read_roll_data(c.roll_file, c.step_s);
    } else {
        roll = SyntheticRollModel(c.roll_model).collect(c.command_values_rad(), c.step_s, c.roll_seed);
        roll.validate(c.step_s, "synthetic roll data");
    }
    const SampleSet samples = build_samples(c, roll);
    const flock_grid_t grid = c.grid();
    Solver solver(grid, c.cost(), samples);
    solver.set_kernel(parse_kernel(o.kernel));

    // Work size and memory, before anything big is allocated.
    const uint32_t k = static_cast<uint32_t>(c.horizon_k);
    const uint64_t work = solver.work(k);
    const uint64_t need = solver.memory_bytes() + (64ull << 20);
    const uint64_t avail = o.memory_limit_gib > 0 ? static_cast<uint64_t>(o.memory_limit_gib * 1073741824.0)
                                                  : available_memory_bytes();
    if (!quiet) {
        std::fprintf(stderr,
                     "flockgen: preset %s, %u states (%u x %u x %u x %u^3), %u samples%s, K = %u, %d threads%s\n"
                     "flockgen: work %.3g gather-accumulates (%.3g without the z5 symmetry), memory %s (available %s)\n",
                     c.preset_name.c_str(), solver.points(), grid.axis[0].count, grid.axis[1].count,
                     grid.axis[2].count, grid.axis[3].count, samples.count(), samples.mirrored() ? " (mirrored)" : "",
                     k, omp_get_max_threads(),
                     job.active() ? (", " + std::to_string(job.size()) + " MPI ranks").c_str() : "",
                     static_cast<double>(work), static_cast<double>(solver.work_naive(k)), format_bytes(need).c_str(),
                     avail ? format_bytes(avail).c_str() : "unknown");
    }
    if (avail && need > avail)
        throw Error("needs " + format_bytes(need) + " of memory but only " + format_bytes(avail) +
                    " is available; use a coarser grid (see --preset quick)");
    agreed(job);
    if (o.dry_run) return 0;

    StageExchange* exchange = nullptr;
#if FLOCKGEN_MPI
    MpiStages* stages = job.active() ? &job.stages(solver, !o.mpi_private) : nullptr;
    exchange = stages;
#endif
    if (!targets.empty()) {
        HorizonFanout fan(k, std::move(targets), samples, roll, o.table_codec);
        Progress progress(work, "flockgen", o.quiet);
        const Solution sol = solver.solve(k, &fan, &progress);
        progress.finish();
        if (!o.quiet) {
            for (const auto& w : fan.written()) print_written(w);
            std::fprintf(stderr, "flockgen: %zu horizons from one K = %u solve in %s, peak memory %s\n",
                         fan.written().size(), k, format_duration(sol.seconds).c_str(),
                         format_bytes(peak_rss_bytes()).c_str());
        }
        return 0;
    }
    // Rank 0 writes, under a temporary name removed on an error or on SIGINT/SIGTERM.
    std::unique_ptr<PolicyWriter> writer;
    if (job.root()) writer = std::make_unique<PolicyWriter>(o.output, c, samples, roll);
    agreed(job);
    Progress progress(work, "flockgen", quiet);
    const Solution sol = c.solver_mode == "average"
                             ? solve_average(c, solver, *writer, o.quiet)
                             : solver.solve(k, writer.get(), job.root() ? &progress : nullptr, exchange);
    progress.finish();
    if (job.root()) {
        writer->finish(sol);
        if (!o.no_table) {
            const std::string table_path = o.table.empty() ? table_path_for(o.output) : o.table;
            const std::vector<uint8_t> table = TableWriter(o.table_codec).encode(read_policy_meta(o.output), sol.f0);
            write_table_file(table_path, table);
            if (report) report->table_bytes = table.size();
            if (!o.quiet) {
                std::fprintf(stderr, "flockgen: wrote %s (%s, policy table)\n", table_path.c_str(),
                             format_bytes(table.size()).c_str());
            }
        }
        print_summary(o, c, sol, job.active(), report);
#if FLOCKGEN_MPI
        if (stages && !o.quiet) print_mpi_summary(stages->stats(), sol.sink_seconds);
#endif
    }
    if (report) {
        report->preset = c.preset_name;
        report->states = solver.points();
        report->hash = c.hash();
        report->samples = samples.count();
        report->horizon = k;
    }
    agreed(job);  // rank 0 has written the outputs (or failed)
    return 0;
}

struct PackOptions {
    std::string input;
    std::string output;  // default: next to input, .flkt
    TableCodecOptions codec;
    bool no_verify = false, quiet = false;
};

int run_pack(PackOptions o)
{
    if (o.output.empty()) o.output = table_path_for(o.input);
    o.codec.verify_all = !o.no_verify;
    const PolicyF0 policy = read_policy_f0(o.input);
    const std::vector<uint8_t> table = TableWriter(o.codec).encode(policy.meta, policy.f0);
    write_table_file(o.output, table);
    if (!o.quiet) {
        std::fprintf(stderr, "flockgen: wrote %s: %zu bytes for %zu states (%.3f bits/state, 2-bit packing %zu bytes)%s\n",
                     o.output.c_str(), table.size(), policy.f0.size(),
                     8.0 * static_cast<double>(table.size()) / static_cast<double>(policy.f0.size()),
                     (policy.f0.size() + 3) / 4, o.no_verify ? "" : ", every state verified");
    }
    return 0;
}

struct RollModelOptions {
    ConfigOptions config;
    std::string output;
};

int run_roll_model(const RollModelOptions& o)
{
    Config c = o.config.build();
    if (o.config.seed >= 0) c.roll_seed = static_cast<uint64_t>(o.config.seed);
    c.roll_file.clear();
    o.config.validate(c);
    RollData roll = SyntheticRollModel(c.roll_model).collect(c.command_values_rad(), c.step_s, c.roll_seed);
    roll.validate(c.step_s, "synthetic roll data");
    write_roll_data(o.output, roll);
    std::fprintf(stderr, "flockgen: wrote %s: %u decrease, %u hold, %u increase trajectories of %u samples\n",
                 o.output.c_str(), roll.count(Family::decrease), roll.count(Family::hold),
                 roll.count(Family::increase), roll.samples());
    return 0;
}

std::string read_text(const std::string& path);

struct RollDataOptions {
    std::string input = "-";
    std::string output;
    double dt_s = 0;
    std::string source = "flockgen roll-data";
};

// Trajectories in the text form (docs/roll-data.md) to a roll-data file: the one writer of
// roll.h5, also for flock-rollid.
int run_roll_data(const RollDataOptions& o)
{
    std::string text;
    if (o.input == "-") {
        std::ostringstream ss;
        ss << std::cin.rdbuf();
        if (std::cin.bad()) throw Error::bad_input("cannot read the standard input");
        text = ss.str();
    } else {
        text = read_text(o.input);
    }
    RollData roll = parse_roll_text(text, o.dt_s, o.input == "-" ? "roll data (standard input)" : "roll data '" + o.input + "'");
    roll.source = o.source;
    write_roll_data(o.output, roll, RollStringPad::null_padded);
    std::fprintf(stderr, "flockgen: wrote %s: %u decrease, %u hold, %u increase trajectories of %u samples\n",
                 o.output.c_str(), roll.count(Family::decrease), roll.count(Family::hold),
                 roll.count(Family::increase), roll.samples());
    return 0;
}

struct SweepOptions {
    std::string list;
    std::string dir = ".";
    int64_t task = -1;  // only this entry (0-based), e.g. $SLURM_ARRAY_TASK_ID
    bool summary_only = false, quiet = false, mpi_private = false;
    int threads = 0;
};

std::string read_text(const std::string& path)
{
    std::ifstream in(path, std::ios::binary);
    if (!in) throw Error::bad_input("cannot read '" + path + "'");
    std::ostringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

std::string sweep_row(const std::string& name, const SolveReport& r)
{
    char buf[512];
    std::snprintf(buf, sizeof buf, "%s\t%s\t%llu\t%u\t%u\t%016llx\t%.1f\t%llu\t%.1f\t%s\n", name.c_str(),
                  r.preset.c_str(), static_cast<unsigned long long>(r.states), r.samples, r.horizon,
                  static_cast<unsigned long long>(r.hash), r.seconds, static_cast<unsigned long long>(r.table_bytes),
                  r.hold, format_bytes(r.peak_bytes).c_str());
    return buf;
}

// Solves the list's configs one after another, each on every rank of the job
// (or only entry --task, one Slurm array task each), writes DIR/NAME.{h5,flkt,tsv};
// rank 0 prints the summary table of every entry solved so far.
int run_sweep(const SweepOptions& o, MpiJob& job)
{
    const auto slash = o.list.rfind('/');
    const std::string list_dir = slash == std::string::npos ? "" : o.list.substr(0, slash);
    const std::vector<SweepEntry> entries = parse_sweep_list(read_text(o.list), o.list, list_dir);
    if (o.task >= static_cast<int64_t>(entries.size()))
        throw Error::usage("--task " + std::to_string(o.task) + " but the list has " + std::to_string(entries.size()) + " configs");
    for (const SweepEntry& e : entries) (void)e.build(o.list);  // every config checked before any solve
    agreed(job);
    for (size_t i = 0; i < entries.size() && !o.summary_only; ++i) {
        if (o.task >= 0 && static_cast<size_t>(o.task) != i) continue;
        const SweepEntry& e = entries[i];
        SolveOptions so;
        so.config.preset = e.preset;
        so.config.file = e.config;
        so.config.sets = e.overrides;
        so.output = o.dir + "/" + e.name + ".h5";
        so.quiet = o.quiet;
        so.threads = o.threads;
        so.mpi_private = o.mpi_private;
        SolveReport report;
        run_solve(so, job, &report);
        if (job.root()) {
            const std::string row = sweep_row(e.name, report);
            write_table_file(o.dir + "/" + e.name + ".tsv", std::vector<uint8_t>(row.begin(), row.end()));
        }
    }
    if (!job.root()) return 0;
    std::printf("%s\n", kSweepHeader);
    for (const SweepEntry& e : entries) {
        std::ifstream in(o.dir + "/" + e.name + ".tsv");
        std::string row;
        if (in && std::getline(in, row))
            std::printf("%s\n", row.c_str());
        else
            std::printf("%s\t(not solved)\n", e.name.c_str());
    }
    return 0;
}

}  // namespace

CLI::App* add_sweep(CLI::App& app, SweepOptions& o)
{
    CLI::App* w = app.add_subcommand("sweep", "Solve every config of a list (docs/generator.md), with a summary table");
    w->add_option("list", o.list, "Sweep list: one 'NAME [preset=P] [config=FILE] [KEY=VALUE ...]' per line")
        ->required();
    w->add_option("-o,--output-dir", o.dir, "Directory of the outputs NAME.h5, NAME.flkt, NAME.tsv (default .)")
        ->check(CLI::ExistingDirectory);
    w->add_option("--task", o.task, "Solve only entry N (0-based; a Slurm array's $SLURM_ARRAY_TASK_ID)")
        ->check(CLI::NonNegativeNumber);
    w->add_flag("--summary", o.summary_only, "Only print the summary table of the entries solved so far");
    w->add_option("-j,--threads", o.threads, "OpenMP threads per rank (default: all cores)")->check(CLI::PositiveNumber);
    w->add_flag("-q,--quiet", o.quiet, "No progress or per-config summary");
    w->add_flag("--mpi-private", o.mpi_private, "MPI: every rank holds all arrays (no shared memory)");
    return w;
}

int main(int argc, char** argv)
{
    CLI::App app{"flockgen: stochastic optimal flocking policy generator"};
    app.set_version_flag("--version", std::string("flockgen ") + FLOCK_VERSION_STRING);
    app.require_subcommand(1, 1);

    SolveOptions solve;
    CLI::App* s = app.add_subcommand("solve", "Solve the DP and write policy.h5 (the default subcommand)");
    solve.config.add_to(*s);
    s->add_option("-o,--output", solve.output, "Output policy file (default policy.h5)");
    s->add_option("--roll-data", solve.roll_file, "Roll-response data (HDF5, docs/roll-data.md) instead of the synthetic model");
    s->add_option("--samples", solve.samples, "Samples Np (solver.samples_np)");
    s->add_option("--horizon", solve.horizon, "Stages K (solver.horizon_k)");
    s->add_option("--horizons", solve.horizons,
                  "Comma-separated K list: one solve of the largest writes OUTPUT-k<K>.h5 (and table) per K")
        ->delimiter(',')
        ->check(CLI::Range(int64_t{1}, int64_t{1000}));
    s->add_option("--solver", solve.solver_mode,
                  "finite (default: K stages) or average (the average-cost stationary policy, solver.mode)");
    s->add_option("--deflate", solve.deflate, "Deflate level 0-9 for the grid datasets");
    s->add_option("-j,--threads", solve.threads, "OpenMP threads (default: all cores)")->check(CLI::PositiveNumber);
    s->add_option("--kernel", solve.kernel,
                  "Hot loop: merged (default: each run of samples reaching the same cell read once) or reference "
                  "(one read per sample and point); results equal up to float rounding")
        ->check(CLI::IsMember({"merged", "reference"}));
    s->add_flag("--mirror", solve.mirror, "Also use every sample mirrored (symmetric policy)");
    s->add_flag("--keep-stages", solve.keep_stages, "Store every V_k and F_k under /stages");
    s->add_flag("-q,--quiet", solve.quiet, "No progress or summary");
    s->add_flag("--print-config", solve.print_config, "Print the canonical TOML config and exit");
    s->add_flag("--dry-run", solve.dry_run, "Print work size and memory, then exit");
    s->add_option("--memory-limit-gib", solve.memory_limit_gib, "Refuse above this much memory (default: MemAvailable)");
    s->add_flag("--mpi-private", solve.mpi_private, "MPI: every rank holds all arrays (no shared memory; as one rank per node)");

    SweepOptions sweep;
    CLI::App* w = add_sweep(app, sweep);

    RollModelOptions roll;
    CLI::App* r = app.add_subcommand("roll-model", "Write synthetic roll-response data (the paper's procedure)");
    roll.config.add_to(*r);
    r->add_option("-o,--output", roll.output, "Output roll data file")->required();

    RollDataOptions rolldata;
    CLI::App* d = app.add_subcommand("roll-data", "Write a roll data file from trajectories in the text form (docs/roll-data.md)");
    d->add_option("input", rolldata.input, "Trajectories, one per line: FAMILY E0 E1 ... (radians); - for the standard input (default)");
    d->add_option("-o,--output", rolldata.output, "Output roll data file")->required();
    d->add_option("--dt", rolldata.dt_s, "Sample interval of the trajectories, s")->required()->check(CLI::Range(1e-6, 60.0));
    d->add_option("--source", rolldata.source, "Where the data came from (the file's source attribute)");

    PackOptions pack;
    CLI::App* p = app.add_subcommand("pack", "Write the runtime's policy table (docs/table-format.md) from a policy.h5");
    p->add_option("input", pack.input, "policy.h5 written by flockgen solve")->required();
    p->add_option("-o,--output", pack.output, "Output table (default: the input's name with .flkt)");
    p->add_option("--checkpoint-rows", pack.codec.checkpoint_rows, "Rows between random-access checkpoints (default 8)")
        ->check(CLI::Range(1u, FLOCK_TBL_MAX_CHECKPOINT_ROWS));
    p->add_flag("--no-dedup", [&pack](std::int64_t) { pack.codec.dedup_slices = false; }, "Do not share records between identical slices");
    p->add_flag("--no-copy-rows", [&pack](std::int64_t) { pack.codec.copy_rows = false; }, "Do not code rows as copies of the row above");
    p->add_option("--codec", pack.codec.codec, "Table codec: 1 row runs (default), 2 edge model + range coder (about 0.4x the size)")
        ->check(CLI::Range(FLOCK_TBL_CODEC_ROWRUN, FLOCK_TBL_CODEC_EDGE));
    p->add_option("--decision-budget", pack.codec.decision_budget, "Codec 2: most decisions a lookup decodes, where a row allows (default 256)")
        ->check(CLI::Range(1u, FLOCK_TBL_C2_MAX_BUDGET));
    p->add_flag("--no-verify", pack.no_verify, "Skip looking up every state in the written table");
    p->add_flag("-q,--quiet", pack.quiet, "No summary");
    s->add_option("--table", solve.table, "Policy table path (default: the output's name with .flkt)");
    s->add_flag("--no-table", solve.no_table, "Do not write the policy table");
    s->add_option("--table-codec", solve.table_codec.codec, "Policy table codec: 1 (default) or 2 (as pack --codec)")
        ->check(CLI::Range(FLOCK_TBL_CODEC_ROWRUN, FLOCK_TBL_CODEC_EDGE));
    s->add_option("--table-budget", solve.table_codec.decision_budget, "Codec 2: decision budget (as pack --decision-budget)")
        ->check(CLI::Range(1u, FLOCK_TBL_C2_MAX_BUDGET));

    // `solve` is the default: insert it unless a subcommand or top-level flag comes first.
    std::vector<std::string> args(argv + 1, argv + argc);
    const bool top_flag = !args.empty() && (args[0] == "-h" || args[0] == "--help" || args[0] == "--version");
    if (args.empty() || (!top_flag && args[0] != "solve" && args[0] != "roll-model" && args[0] != "roll-data" && args[0] != "pack" && args[0] != "sweep"))
        args.insert(args.begin(), "solve");
    std::reverse(args.begin(), args.end());  // CLI11 takes a reversed vector
    MpiJob job(&argc, &argv);  // MPI only under an MPI launcher (FLOCK_WITH_MPI)
    try {
        app.parse(args);
    } catch (const CLI::ParseError& e) {
        if (!job.root()) return e.get_exit_code() == 0 ? 0 : 2;  // every rank parsed the same: one message
        if (e.get_exit_code() == 0) return app.exit(e);
        std::fprintf(stderr, "flockgen: %s\n", e.what());  // one line, as every program (docs/architecture.md)
        return HOST_EXIT_USAGE;
    }
    // Ctrl-C / SIGTERM stop a run (also one started in the background, where SIGINT
    // comes ignored) and remove its temporary output (flock/atomic_file.h).
    flock_atomic_catch_signals();
    // Under MPI a rank's error joins the collective agreement that the other
    // ranks reach next (distributed.hpp): one line, from the lowest failing rank.
    auto fail = [&job](const std::string& what, int code) {
        if (job.active()) {
            job.agree(what);
        } else {
            std::fprintf(stderr, "flockgen: error: %s\n", what.c_str());
        }
        return code;
    };
    try {
        if (s->parsed()) return run_solve(solve, job);
        if (w->parsed()) return run_sweep(sweep, job);
        if (!job.root()) return 0;  // roll-model and pack: rank 0 alone
        if (r->parsed()) return run_roll_model(roll);
        if (d->parsed()) return run_roll_data(rolldata);
        if (p->parsed()) return run_pack(pack);
    } catch (const ReportedError&) {
        return HOST_EXIT_FAILURE;  // under MPI: the failing rank has said why, with its code
    } catch (const Error& e) {
        return fail(e.what(), exit_code(e.kind()));
    } catch (const std::bad_alloc&) {
        return fail("out of memory", HOST_EXIT_FAILURE);
    }
    return 2;
}
