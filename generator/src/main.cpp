// flockgen - computes the follower policy (docs/model.md).
//
//   flockgen [solve] [options]         solve the DP, write policy.h5 (default preset: flock)
//   flockgen roll-model -o roll.h5     write synthetic roll-response data
//   flockgen pack policy.h5 -o policy.flkt   write the runtime's policy table
//
// Pipeline of `solve`: config -> roll-response data -> transition samples ->
// value iteration -> policy.h5. Exit codes: 0 ok, 1 error (one line on
// stderr), 2 usage error.
#include <omp.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include <algorithm>
#include <CLI/CLI.hpp>

#include "flock/atomic_file.h"
#include "flockgen/config.hpp"
#include "flockgen/error.hpp"
#include "flockgen/horizons.hpp"
#include "flockgen/policy_h5.hpp"
#include "flockgen/progress.hpp"
#include "flockgen/resources.hpp"
#include "flockgen/roll_data.hpp"
#include "flockgen/samples.hpp"
#include "flockgen/solver.hpp"
#include "flockgen/table_writer.hpp"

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
        app.add_option("--preset", preset, "Parameter preset: flock (default: paper grid, K = 8, fitted leader), paper (Table I), quick, tiny");
        app.add_option("-c,--config", file, "TOML config file (docs/generator.md)")->check(CLI::ExistingFile);
        app.add_option("--set", sets, "Override one key, e.g. --set solver.samples_np=200 (repeatable)");
        app.add_option("--seed", seed, "Random seed (solver.seed; roll.seed for roll-model)")->check(CLI::NonNegativeNumber);
    }
    Config build() const
    {
        Config c = Config::preset(preset);
        if (!file.empty()) apply_toml_file(c, file);
        for (const auto& s : sets) apply_override(c, s);
        return c;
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
    int threads = 0;
    bool mirror = false, keep_stages = false, quiet = false, print_config = false, dry_run = false;
    double memory_limit_gib = 0;
};

// Fails early (before any work) when the output's directory cannot take it.
void check_writable(const std::string& path)
{
    const auto slash = path.rfind('/');
    const std::string dir = slash == std::string::npos ? "." : (slash == 0 ? "/" : path.substr(0, slash));
    if (access(dir.c_str(), W_OK | X_OK) != 0)
        throw Error("cannot create '" + path + "': directory '" + dir + "': " + std::strerror(errno));
}

// --horizons: solver.horizon_k becomes the largest; each target's config is the
// one a separate `--horizon K` run would use (its hash, its policy.h5 metadata).
std::vector<HorizonFanout::Target> horizon_targets(const SolveOptions& o, Config& c)
{
    if (o.horizon != SolveOptions::kUnset) throw Error("--horizon and --horizons exclude each other");
    if (!o.table.empty()) throw Error("--table cannot name one table for several --horizons (tables go next to each output)");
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

int run_solve(const SolveOptions& o)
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
    c.validate();
    std::vector<HorizonFanout::Target> targets;
    if (!o.horizons.empty() && c.solver_mode != "finite") throw Error("--horizons needs solver.mode = \"finite\"");
    if (!o.horizons.empty()) targets = horizon_targets(o, c);
    if (o.print_config) {
        std::fputs(c.canonical_toml().c_str(), stdout);
        return 0;
    }
    if (o.threads > 0) omp_set_num_threads(o.threads);
    check_writable(o.output);  // the same directory as every --horizons file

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
    const Solver solver(grid, c.cost(), samples);

    // Work size and memory, before anything big is allocated.
    const uint32_t k = static_cast<uint32_t>(c.horizon_k);
    const uint64_t work = solver.work(k);
    const uint64_t need = solver.memory_bytes() + (64ull << 20);
    const uint64_t avail = o.memory_limit_gib > 0 ? static_cast<uint64_t>(o.memory_limit_gib * 1073741824.0)
                                                  : available_memory_bytes();
    if (!o.quiet) {
        std::fprintf(stderr,
                     "flockgen: preset %s, %u states (%u x %u x %u x %u^3), %u samples%s, K = %u, %d threads\n"
                     "flockgen: work %.3g gather-accumulates (%.3g without the z5 symmetry), memory %s (available %s)\n",
                     c.preset_name.c_str(), solver.points(), grid.axis[0].count, grid.axis[1].count,
                     grid.axis[2].count, grid.axis[3].count, samples.count(), samples.mirrored() ? " (mirrored)" : "",
                     k, omp_get_max_threads(), static_cast<double>(work),
                     static_cast<double>(solver.work_naive(k)), format_bytes(need).c_str(),
                     avail ? format_bytes(avail).c_str() : "unknown");
    }
    if (avail && need > avail)
        throw Error("needs " + format_bytes(need) + " of memory but only " + format_bytes(avail) +
                    " is available; use a coarser grid (see --preset quick)");
    if (o.dry_run) return 0;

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
    // Written under a temporary name, removed on an error or on SIGINT/SIGTERM.
    PolicyWriter writer(o.output, c, samples, roll);
    Progress progress(work, "flockgen", o.quiet);
    const Solution sol = c.solver_mode == "average" ? solve_average(c, solver, writer, o.quiet)
                                                    : solver.solve(k, &writer, &progress);
    progress.finish();
    writer.finish(sol);
    if (!o.no_table) {
        const std::string table_path = o.table.empty() ? table_path_for(o.output) : o.table;
        const std::vector<uint8_t> table = TableWriter(o.table_codec).encode(read_policy_meta(o.output), sol.f0);
        write_table_file(table_path, table);
        if (!o.quiet) {
            std::fprintf(stderr, "flockgen: wrote %s (%s, policy table)\n", table_path.c_str(),
                         format_bytes(table.size()).c_str());
        }
    }
    if (!o.quiet) {
        uint64_t turns[3] = {0, 0, 0};
        for (int8_t f : sol.f0) ++turns[f + 1];
        std::fprintf(stderr,
                     "flockgen: wrote %s in %s (%.3g gather-accumulates/s), peak memory %s\n"
                     "flockgen: F0: %.1f%% decrease, %.1f%% hold, %.1f%% increase; config hash %016llx\n",
                     o.output.c_str(), format_duration(sol.seconds).c_str(),
                     static_cast<double>(sol.work) / sol.seconds, format_bytes(peak_rss_bytes()).c_str(),
                     100.0 * static_cast<double>(turns[0]) / static_cast<double>(sol.f0.size()),
                     100.0 * static_cast<double>(turns[1]) / static_cast<double>(sol.f0.size()),
                     100.0 * static_cast<double>(turns[2]) / static_cast<double>(sol.f0.size()),
                     static_cast<unsigned long long>(c.hash()));
    }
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
    c.validate();
    RollData roll = SyntheticRollModel(c.roll_model).collect(c.command_values_rad(), c.step_s, c.roll_seed);
    roll.validate(c.step_s, "synthetic roll data");
    write_roll_data(o.output, roll);
    std::fprintf(stderr, "flockgen: wrote %s: %u decrease, %u hold, %u increase trajectories of %u samples\n",
                 o.output.c_str(), roll.count(Family::decrease), roll.count(Family::hold),
                 roll.count(Family::increase), roll.samples());
    return 0;
}

}  // namespace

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
    s->add_flag("--mirror", solve.mirror, "Also use every sample mirrored (symmetric policy)");
    s->add_flag("--keep-stages", solve.keep_stages, "Store every V_k and F_k under /stages");
    s->add_flag("-q,--quiet", solve.quiet, "No progress or summary");
    s->add_flag("--print-config", solve.print_config, "Print the canonical TOML config and exit");
    s->add_flag("--dry-run", solve.dry_run, "Print work size and memory, then exit");
    s->add_option("--memory-limit-gib", solve.memory_limit_gib, "Refuse above this much memory (default: MemAvailable)");

    RollModelOptions roll;
    CLI::App* r = app.add_subcommand("roll-model", "Write synthetic roll-response data (the paper's procedure)");
    roll.config.add_to(*r);
    r->add_option("-o,--output", roll.output, "Output roll data file")->required();

    PackOptions pack;
    CLI::App* p = app.add_subcommand("pack", "Write the runtime's policy table (docs/table-format.md) from a policy.h5");
    p->add_option("input", pack.input, "policy.h5 written by flockgen solve")->required()->check(CLI::ExistingFile);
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
    if (args.empty() || (!top_flag && args[0] != "solve" && args[0] != "roll-model" && args[0] != "pack")) args.insert(args.begin(), "solve");
    std::reverse(args.begin(), args.end());  // CLI11 takes a reversed vector
    try {
        app.parse(args);
    } catch (const CLI::ParseError& e) {
        if (e.get_exit_code() == 0) return app.exit(e);
        app.exit(e);
        return 2;
    }
    // Ctrl-C / SIGTERM stop a run (also one started in the background, where SIGINT
    // comes ignored) and remove its temporary output (flock/atomic_file.h).
    flock_atomic_catch_signals();
    try {
        if (s->parsed()) return run_solve(solve);
        if (r->parsed()) return run_roll_model(roll);
        if (p->parsed()) return run_pack(pack);
    } catch (const Error& e) {
        std::fprintf(stderr, "flockgen: error: %s\n", e.what());
        return 1;
    } catch (const std::bad_alloc&) {
        std::fprintf(stderr, "flockgen: error: out of memory\n");
        return 1;
    }
    return 2;
}
