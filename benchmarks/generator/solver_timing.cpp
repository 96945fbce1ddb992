// solver_timing - measures the generator (docs/RESULTS.md, Generator section).
//
//   solver_timing [--preset paper] [--output build/paper/policy.h5] [--floor-stride 8]
//                  [--speedup-preset quick] [--speedup-states 300] [--skip-solve]
//   solver_timing --floor-only [--preset paper] [--floor-stride 64]
//   solver_timing --compare-kernels [--preset paper] [--samples NP] [--floor-stride 64]
//   solver_timing --compare-policies REFERENCE.h5 MERGED.h5
//
// 0. Machine: the CPU, its AVX-512 and VNNI support, the hot loop this build
//    compiled (Solver::kernel_isa()), threads and load.
// 1. Floor: a tight vectorised gather loop (floor.cpp) over the same data
//    sizes, run on every floor-stride-th slice of one stage, all threads.
//    --floor-only prints the machine and this floor and stops (seconds: the
//    solve time of a preset depends mostly on it).
// 2. Solve: the full preset (K stages) through the real pipeline, writing
//    policy.h5 (kept: other benchmarks reuse it); wall time, peak memory, rate.
// 3. Speed-up: on a reduced grid, the fast backup vs the plain per-state
//    double implementation (reference.hpp), both on one thread.
// 4. --compare-kernels (alone): the reference and the merged kernel on the
//    floor's slices, interleaved with the floor twice: wall and CPU time, reads
//    of V, the distinct cells on a few slices (benchmarks/generator/kernel_study.sh).
// Prints every figure; the ratio solve rate / floor rate is the headline.
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <ctime>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include "floor.hpp"
#include "flock/host/machine.h"
#include "flock/host/parse.h"
#include "flockgen/config.hpp"
#include "flockgen/error.hpp"
#include "flockgen/policy_file.hpp"
#include "flockgen/progress.hpp"
#include "flockgen/reference.hpp"
#include "flockgen/resources.hpp"
#include "flockgen/rng.hpp"
#include "flockgen/roll_data.hpp"
#include "flockgen/samples.hpp"
#include "flockgen/solver.hpp"

using namespace flockgen;

namespace {

std::string loadavg()
{
    std::ifstream in("/proc/loadavg");
    std::string a, b, c;
    in >> a >> b >> c;
    return a + " " + b + " " + c;
}

// CPU seconds of the calling thread: the kernels' comparison less exposed to other load.
double thread_cpu_seconds()
{
    timespec ts{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

struct Problem {
    Config config;
    RollData roll;
    SampleSet samples;
};

Problem make_problem(const std::string& preset, int64_t samples = 0)
{
    Problem p;
    p.config = Config::preset(preset);
    if (samples > 0) p.config.samples_np = samples;
    p.config.validate();
    p.roll = SyntheticRollModel(p.config.roll_model).collect(p.config.command_values_rad(), p.config.step_s,
                                                            p.config.roll_seed);
    p.samples = build_samples(p.config, p.roll);
    return p;
}

// Gather floor over every stride-th slice of one stage; returns gathers/s.
// values: V to read (null: V = g of its own).
double measure_floor(const Solver& solver, const flock_grid_t& grid, const SampleSet& samples, uint32_t stride,
                     uint64_t* work_out, double* seconds_out, const float* values = nullptr)
{
    const uint32_t n12 = solver.slice_points();
    const uint32_t padded = (n12 + 127) / 128 * 128;
    const uint32_t ns = samples.count();
    std::vector<float> own(values ? 0 : solver.points());
    if (!values) solver.terminal(own.data());
    const float* v = values ? values : own.data();
    // Index table: a representative map (a 10 deg rotation and a shift) rounded
    // with the runtime's quantizer, as the solver would produce.
    const uint32_t n1 = grid.axis[0].count, n2 = grid.axis[1].count;
    std::vector<int32_t> idx(padded, 0);
    const float c = 0.98480775f, s = 0.17364818f;
    for (uint32_t p = 0; p < n12; ++p) {
        const float j1 = static_cast<float>(p % n1), j2 = static_cast<float>(p / n1);
        uint32_t cl = 0;
        const uint32_t r1 = flock_axis_round(c * j1 + s * j2 - 3.3f, n1, 0, &cl);
        const uint32_t r2 = flock_axis_round(-s * j1 + c * j2 + 7.6f, n2, 0, &cl);
        idx[p] = static_cast<int32_t>(r1 + n1 * r2);
    }
    uint64_t work = 0;
    const uint32_t slices = solver.slices();
    double checksum = 0;
    const double t0 = omp_get_wtime();
#pragma omp parallel reduction(+ : work, checksum)
    {
        std::vector<uint32_t> bases(ns);
        std::vector<float> out(padded), acc(128);
#pragma omp for schedule(dynamic, 1)
        for (int64_t ss = 0; ss < static_cast<int64_t>(slices); ss += stride) {
            const uint32_t sl = static_cast<uint32_t>(ss);
            const uint32_t i4 = (sl / grid.axis[2].count) % grid.axis[3].count;
            int8_t off[3];
            uint32_t na = 0;
            flock_actions(&grid, i4, off, &na);
            for (uint32_t a = 0; a < na; ++a) {
                solver.transition_targets(sl, off[a], bases.data());
                flockbench::gather_floor(v, idx.data(), padded, bases.data(), ns, out.data(), acc.data());
                checksum += out[n12 / 2];
                work += static_cast<uint64_t>(n12) * ns;
            }
        }
    }
    *seconds_out = omp_get_wtime() - t0;
    *work_out = work;
    if (checksum == 42.0) std::printf(" ");  // keep the loop observable
    return static_cast<double>(work) / *seconds_out;
}

// The solver's own backup over the same slices as the floor; returns gathers/s
// (gather-accumulates of the reference kernel's count, whatever the kernel).
double measure_kernel(const Solver& solver, uint32_t stride, double* seconds_out)
{
    std::vector<float> v(solver.points());
    solver.terminal(v.data());
    uint64_t work = 0;
    double checksum = 0;
    const uint32_t slices = solver.slices();
    const double t0 = omp_get_wtime();
#pragma omp parallel reduction(+ : work, checksum)
    {
        std::vector<float> q(3ull * solver.slice_points());
        int8_t off[3];
        uint32_t na = 0;
#pragma omp for schedule(dynamic, 1)
        for (int64_t ss = 0; ss < static_cast<int64_t>(slices); ss += stride) {
            solver.slice_q(static_cast<uint32_t>(ss), v.data(), q.data(), off, &na);
            checksum += q[solver.slice_points() / 2];
            work += static_cast<uint64_t>(na) * solver.slice_points();
        }
    }
    *seconds_out = omp_get_wtime() - t0;
    if (checksum == 42.0) std::printf(" ");
    return static_cast<double>(work) / *seconds_out;
}

// --compare-kernels: the reference and the merged kernel on every stride-th slice of one
// stage (V = g), interleaved with the floor twice; per kernel the best time, the reads of V
// performed and the largest relative difference of q between the two.
void compare_kernels(const Problem& p, uint32_t stride)
{
    Solver solver(p.config.grid(), p.config.cost(), p.samples);
    const uint32_t n12 = solver.slice_points();
    std::vector<uint32_t> slices;
    for (uint32_t s = 0; s < solver.slices(); s += stride)
        if (solver.representative(s) == s) slices.push_back(s);
    std::vector<float> v(solver.points());
    solver.terminal(v.data());
    std::vector<float> q[2];
    double best[2] = {1e300, 1e300}, best_cpu[2] = {1e300, 1e300}, best_floor = 0;
    uint64_t reads[2] = {0, 0}, work = 0;
    const Kernel kernels[2] = {Kernel::reference, Kernel::merged};
    for (int round = 0; round < 2; ++round) {
        uint64_t fw = 0;
        double fs = 0;
        best_floor =
            std::max(best_floor, measure_floor(solver, p.config.grid(), p.samples, stride, &fw, &fs, v.data()));
        for (int k = 0; k < 2; ++k) {
            solver.set_kernel(kernels[k]);
            q[k].assign(slices.size() * 3ull * n12, 0.0f);
            const uint64_t g0 = solver.gathers();
            uint64_t w = 0;
            double cpu_s = 0;
            const double t0 = omp_get_wtime();
#pragma omp parallel reduction(+ : w, cpu_s)
            {
                const double c0 = thread_cpu_seconds();
#pragma omp for schedule(dynamic, 1)
                for (int64_t j = 0; j < static_cast<int64_t>(slices.size()); ++j) {
                    int8_t off[3];
                    uint32_t na = 0;
                    solver.slice_q(slices[static_cast<size_t>(j)], v.data(),
                                   q[k].data() + static_cast<size_t>(j) * 3 * n12, off, &na);
                    w += static_cast<uint64_t>(na) * n12 * p.samples.count();
                }
                cpu_s += thread_cpu_seconds() - c0;
            }
            best[k] = std::min(best[k], omp_get_wtime() - t0);
            best_cpu[k] = std::min(best_cpu[k], cpu_s);
            reads[k] = solver.gathers() - g0;
            work = w;
        }
    }
    // The least any merge of equal reads can do: the distinct cells per point and action,
    // on the first (at most) 8 of these slices, against the merged kernel's reads there.
    uint64_t distinct = 0, merged_reads = 0, sub_work = 0;
    {
        const uint32_t ns = p.samples.count();
        std::vector<uint32_t> t(static_cast<size_t>(n12) * ns);
        std::vector<float> qs(3ull * n12);
        solver.set_kernel(Kernel::merged);
        for (size_t j = 0; j < std::min<size_t>(8, slices.size()); ++j) {
            int8_t off[3];
            uint32_t na = 0;
            const uint64_t g0 = solver.gathers();
            solver.slice_q(slices[j], v.data(), qs.data(), off, &na);
            merged_reads += solver.gathers() - g0;
            for (uint32_t a = 0; a < na; ++a) {
                solver.point_targets(slices[j], off[a], t.data());
                for (uint32_t pt = 0; pt < n12; ++pt) {
                    uint32_t* b = t.data() + static_cast<size_t>(pt) * ns;
                    std::sort(b, b + ns);
                    distinct += static_cast<uint64_t>(std::unique(b, b + ns) - b);
                }
                sub_work += static_cast<uint64_t>(n12) * ns;
            }
        }
    }
    std::printf("kernels: on the first %zu of these slices: %.3gx fewer distinct cells per point than samples "
                "(the least any merge reads), the merged kernel %.3gx fewer reads\n",
                std::min<size_t>(8, slices.size()), static_cast<double>(sub_work) / static_cast<double>(distinct),
                static_cast<double>(sub_work) / static_cast<double>(merged_reads));
    double worst = 0;
    for (size_t i = 0; i < q[0].size(); ++i)
        if (q[0][i] != 0.0f) worst = std::max(worst, std::fabs(double(q[1][i]) - q[0][i]) / std::fabs(double(q[0][i])));
    std::printf("kernels: %zu slices (every %u-th representative slice of one stage), %.4g gather-accumulates; "
                "floor %.4g /s = %.3f s for that work\n",
                slices.size(), stride, static_cast<double>(work), best_floor, static_cast<double>(work) / best_floor);
    for (int k = 0; k < 2; ++k)
        std::printf("kernel %s: %.3f s wall, %.3f s CPU, %.4g reads of V (%.3gx fewer than the reference's), %.2fx the floor's time "
                    "of the reference's work\n",
                    kernel_name(kernels[k]), best[k], best_cpu[k], static_cast<double>(reads[k]),
                    static_cast<double>(reads[0]) / static_cast<double>(reads[k]),
                    best[k] / (static_cast<double>(work) / best_floor));
    std::printf("row: %s, Np %u, %zu slices of one stage | reference %.3f s wall, %.3f s CPU, %.4g reads, floor "
                "%.3f s | merged %.3f s wall, %.3f s CPU, %.4g reads, floor %.3f s | merged/reference wall %.3f, "
                "CPU %.3f, reads 1/%.2f | solve memory %s (both kernels), this process's peak RSS %s\n",
                p.config.preset_name.c_str(), p.samples.count(), slices.size(), best[0], best_cpu[0],
                static_cast<double>(reads[0]), static_cast<double>(reads[0]) / best_floor, best[1], best_cpu[1],
                static_cast<double>(reads[1]), static_cast<double>(reads[1]) / best_floor, best[1] / best[0],
                best_cpu[1] / best_cpu[0], static_cast<double>(reads[0]) / static_cast<double>(reads[1]),
                format_bytes(solver.memory_bytes()).c_str(), format_bytes(peak_rss_bytes()).c_str());
    std::printf("kernels: merged / reference wall time %.3f, CPU time %.3f, reads %.4f; largest relative difference "
                "of q %.3g\n",
                best[1] / best[0], best_cpu[1] / best_cpu[0], static_cast<double>(reads[1]) / static_cast<double>(reads[0]), worst);
}

// --compare-policies A.h5 B.h5: B's V0 and F0 against A's (compare_solutions(): ties from A's
// V1 within 1e-6 relative). Returns 0.
int compare_policies(const std::string& a, const std::string& b)
{
    const PolicyFile pa = read_policy_file(a), pb = read_policy_file(b);
    Solver solver(pa.grid, pa.cost, pa.samples);
    const PolicyDifference d = compare_solutions(solver, pa.v1, pa.v0, pa.f0, pb.v0, pb.f0, 1e-6);
    std::printf("policies: %s against %s: V0 largest relative difference %.3g; F0 differs at %llu of %u states, "
                "%llu of them ties of the Q-values within 1e-6 relative, %llu not\n",
                b.c_str(), a.c_str(), d.v0_relative, static_cast<unsigned long long>(d.f0_differ), solver.points(),
                static_cast<unsigned long long>(d.ties), static_cast<unsigned long long>(d.f0_differ - d.ties));
    return 0;
}

// Fast backup vs plain per-state backup on one thread, on `preset`'s grid.
void measure_speedup(const std::string& preset, uint32_t states)
{
    Problem p = make_problem(preset);
    const flock_grid_t grid = p.config.grid();
    const Solver solver(grid, p.config.cost(), p.samples);
    std::vector<float> v(solver.points());
    solver.terminal(v.data());
    omp_set_num_threads(1);
    // Fast: whole slices (every action), timed.
    std::vector<float> q(3ull * solver.slice_points());
    int8_t off[3];
    uint32_t na = 0;
    const uint32_t slices_fast = 16;
    uint64_t fast_states = 0;
    double t0 = omp_get_wtime();
    for (uint32_t k = 0; k < slices_fast; ++k) {
        solver.slice_q((k * 2654435761u) % solver.slices(), v.data(), q.data(), off, &na);
        fast_states += solver.slice_points();
    }
    const double fast_s = (omp_get_wtime() - t0) / static_cast<double>(fast_states);
    // Reference: random states.
    Rng rng(7);
    double sink = 0;
    t0 = omp_get_wtime();
    for (uint32_t k = 0; k < states; ++k) {
        uint32_t idx[FLOCK_DIMS];
        for (int d = 0; d < FLOCK_DIMS; ++d) idx[d] = static_cast<uint32_t>(rng.index(grid.axis[d].count));
        sink += reference_backup(grid, p.config.cost(), p.samples, v.data(), idx).v;
    }
    const double ref_s = (omp_get_wtime() - t0) / states;
    std::printf("speedup: preset %s (%u states, Np %u), one thread: fast %.3g s/state, per-state reference %.3g "
                "s/state, speed-up %.0fx (checksum %.3g)\n",
                preset.c_str(), solver.points(), p.samples.count(), fast_s, ref_s, ref_s / fast_s, sink);
}

struct Options {
    std::string preset = "paper", output = "build/paper/policy.h5", speedup_preset = "quick";
    uint32_t stride = 8, speedup_states = 300;
    int64_t samples = 0;  // --samples: Np instead of the preset's
    bool stride_given = false, skip_solve = false, floor_only = false, compare = false;
    std::string policy_a, policy_b;  // --compare-policies
};

// Returns false (after the usage line) on a bad command line; exits 2 on a missing value.
bool parse_args(int argc, char** argv, Options* o)
{
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        auto next = [&]() -> std::string {
            if (i + 1 >= argc) {
                std::fprintf(stderr, "solver_timing: %s needs a value\n", a.c_str());
                std::exit(2);
            }
            return argv[++i];
        };
        // A whole number in [lo, hi], else the one refusal line and exit 2 (docs/architecture.md).
        auto number = [&](int64_t lo, int64_t hi) -> int64_t {
            const std::string text = next();
            int64_t v = 0;
            const host_parse_status_t st = host_parse_int64(text.c_str(), lo, hi, &v);
            if (st != HOST_PARSE_OK)
                std::exit(host_option_error("solver_timing", a.c_str(), text.c_str(), st, double(lo), double(hi)));
            return v;
        };
        if (a == "--preset") o->preset = next();
        else if (a == "--output") o->output = next();
        else if (a == "--floor-stride") {
            o->stride = static_cast<uint32_t>(number(1, UINT32_MAX));
            o->stride_given = true;
        } else if (a == "--speedup-preset") o->speedup_preset = next();
        else if (a == "--speedup-states") o->speedup_states = static_cast<uint32_t>(number(1, UINT32_MAX));
        else if (a == "--skip-solve") o->skip_solve = true;
        else if (a == "--floor-only") o->floor_only = true;
        else if (a == "--compare-kernels") o->compare = true;
        else if (a == "--samples") o->samples = number(1, INT32_MAX);
        else if (a == "--compare-policies") {
            o->policy_a = next();
            o->policy_b = next();
        }
        else {
            std::fprintf(stderr,
                         "usage: solver_timing [--preset P] [--samples NP] [--output FILE] [--floor-stride N] "
                         "[--speedup-preset P] [--speedup-states N] [--skip-solve] [--floor-only] "
                         "[--compare-kernels] [--compare-policies A.h5 B.h5]\n");
            return false;
        }
    }
    // The floor alone: fewer slices by default, so that it takes seconds on the paper preset.
    if (o->floor_only && !o->stride_given) o->stride = 64;
    return true;
}

// The machine description: CPU, logical CPUs, AVX-512 and VNNI, the build's hot loop.
void print_machine(int threads)
{
    char model[256];
    host_cpu_model(model, sizeof model);
    const bool avx512 = host_cpu_has_flag("avx512f") != 0, vnni = host_cpu_has_flag("avx512_vnni") != 0;
    std::printf("cpu: %s, %d logical CPUs, AVX-512 %s, AVX-512 VNNI %s; this build's hot loop: %s\n", model,
                omp_get_num_procs(), avx512 ? "yes" : "no", vnni ? "yes" : "no", Solver::kernel_isa());
    std::printf("machine: %d OpenMP threads, load average at start %s\n", threads, loadavg().c_str());
}

// Floor (and, unless floor_only, the solver's own backup) on the same slices, interleaved
// twice so both see the same machine load; the best of each counts. Returns the best floor.
double floor_rounds(const Solver& solver, const Problem& p, const Options& o, uint64_t total, uint64_t naive)
{
    const flock_grid_t grid = p.config.grid();
    const int threads = omp_get_max_threads();
    double best_floor = 0, best_kernel = 0;
    for (int round = 0; round < 2; ++round) {
        uint64_t fw = 0;
        double fs = 0, ks = 0;
        const double f = measure_floor(solver, grid, p.samples, o.stride, &fw, &fs);
        best_floor = std::max(best_floor, f);
        if (o.floor_only) {
            std::printf("round %d: floor %.4g gather-accumulates in %.2f s = %.4g /s\n", round + 1,
                        static_cast<double>(fw), fs, f);
            continue;
        }
        const double k = measure_kernel(solver, o.stride, &ks) * p.samples.count();
        std::printf("round %d: floor %.4g gather-accumulates in %.2f s = %.4g /s; solver backup on the same "
                    "slices %.2f s = %.4g /s (%.2fx the floor's time)\n",
                    round + 1, static_cast<double>(fw), fs, f, ks, k, f / k);
        best_kernel = std::max(best_kernel, k);
    }
    std::printf("floor: %.4g gather-accumulates/s (%d threads, every %u-th slice of one stage, best of 2); "
                "floor time for the work performed %.1f s, for the plain method's %.4g %.1f s\n",
                best_floor, threads, o.stride, static_cast<double>(total) / best_floor,
                static_cast<double>(naive), static_cast<double>(naive) / best_floor);
    if (!o.floor_only)
        std::printf("kernel: %.4g gather-accumulates/s on the same slices, %.2fx the floor's time\n", best_kernel,
                    best_floor / best_kernel);
    return best_floor;
}

// The full preset through the real pipeline, writing policy.h5; rates against the floor.
void run_solve(const Problem& p, const std::string& output, uint64_t total, uint64_t naive, double floor_rate)
{
    const double t0 = omp_get_wtime();
    const Solver solver(p.config.grid(), p.config.cost(), p.samples);
    PolicyWriter writer(output, p.config, p.samples, p.roll);
    Progress progress(total, "solve", false);
    const Solution sol = solver.solve(static_cast<uint32_t>(p.config.horizon_k), &writer, &progress);
    progress.finish();
    writer.finish(sol);
    const double wall = omp_get_wtime() - t0;
    const double rate = static_cast<double>(sol.work) / sol.seconds;
    std::printf("solve: value iteration %.1f s (%.4g gather-accumulates/s), wall with policy.h5 %.1f s, "
                "peak memory %s, wrote %s\n",
                sol.seconds, rate, wall, format_bytes(peak_rss_bytes()).c_str(), output.c_str());
    const double compute = sol.seconds - sol.sink_seconds;
    std::printf("solve: of the %.1f s, %.1f s wrote stages (V_1) to policy.h5; computing %.1f s = %.4g "
                "gather-accumulates/s\n",
                sol.seconds, sol.sink_seconds, compute, static_cast<double>(sol.work) / compute);
    std::printf("ratio: computing time / floor time of the same work = %.2f; value iteration time / floor "
                "time of the plain method's work = %.2f\n",
                (static_cast<double>(sol.work) / floor_rate) > 0 ? compute / (static_cast<double>(sol.work) / floor_rate) : 0.0,
                sol.seconds / (static_cast<double>(naive) / floor_rate));
}

}  // namespace

int main(int argc, char** argv)
{
    Options o;
    if (!parse_args(argc, argv, &o)) return 2;
    try {
        if (!o.policy_a.empty()) return compare_policies(o.policy_a, o.policy_b);
        print_machine(omp_get_max_threads());
        const Problem p = make_problem(o.preset, o.samples);
        if (o.compare) {
            compare_kernels(p, o.stride);
            std::printf("machine: load average at end %s\n", loadavg().c_str());
            return 0;
        }
        const uint32_t K = static_cast<uint32_t>(p.config.horizon_k);
        uint64_t total = 0, naive = 0;
        double floor_rate = 0;
        {
            const Solver solver(p.config.grid(), p.config.cost(), p.samples);
            total = solver.work(K);
            naive = solver.work_naive(K);
            std::printf("problem: preset %s, %u states, %u samples, K = %u, %.4g gather-accumulates for the plain "
                        "method, %.4g performed (slices equal by the z5 symmetry are computed once)\n",
                        o.preset.c_str(), solver.points(), p.samples.count(), K, static_cast<double>(naive),
                        static_cast<double>(total));
            floor_rate = floor_rounds(solver, p, o, total, naive);
        }
        if (!o.floor_only) {
            if (!o.skip_solve) run_solve(p, o.output, total, naive, floor_rate);
            measure_speedup(o.speedup_preset, o.speedup_states);
        }
        std::printf("machine: load average at end %s\n", loadavg().c_str());
    } catch (const Error& e) {
        std::fprintf(stderr, "solver_timing: error: %s\n", e.what());
        return 1;
    }
    return 0;
}
