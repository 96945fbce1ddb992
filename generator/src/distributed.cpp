// distributed.cpp - see distributed.hpp. Only built with FLOCK_WITH_MPI.
#include "flockgen/distributed.hpp"

// The C API only: no MPI C++ bindings to link.
#define OMPI_SKIP_MPICXX 1
#define MPICH_SKIP_MPICXX 1
#include <mpi.h>
#include <omp.h>
#include <sys/resource.h>

#include <algorithm>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <new>

#include "flockgen/resources.hpp"

namespace flockgen {

namespace {

bool under_launcher()
{
    for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_RANK"})
        if (std::getenv(v)) return true;
    return false;
}

}  // namespace

MpiJob::MpiJob(int* argc, char*** argv)
{
    if (!under_launcher()) return;
    int provided = 0;
    // OpenMP threads compute; MPI is called from the main thread only.
    MPI_Init_thread(argc, argv, MPI_THREAD_FUNNELED, &provided);
    active_ = true;
    MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
    MPI_Comm_size(MPI_COMM_WORLD, &size_);
}

MpiJob::~MpiJob()
{
    stages_.reset();  // MPI_Win_free is collective: every rank gets here after the same agreements
    if (active_) MPI_Finalize();
}

bool MpiJob::agree(const std::string& error)
{
    if (!active_) {
        if (!error.empty()) std::fprintf(stderr, "flockgen: error: %s\n", error.c_str());
        return error.empty();
    }
    int mine = error.empty() ? size_ : rank_, lowest = size_;
    MPI_Allreduce(&mine, &lowest, 1, MPI_INT, MPI_MIN, MPI_COMM_WORLD);
    if (lowest == size_) return true;
    if (lowest == rank_) {
        if (rank_ == 0)
            std::fprintf(stderr, "flockgen: error: %s\n", error.c_str());
        else
            std::fprintf(stderr, "flockgen: error: rank %d: %s\n", rank_, error.c_str());
        std::fflush(stderr);
    }
    return false;
}

MpiStages& MpiJob::stages(const Solver& solver, bool shared)
{
    stages_.reset();
    stages_ = std::make_unique<MpiStages>(*this, solver, shared);
    return *stages_;
}

struct MpiStages::Impl {
    MPI_Comm world = MPI_COMM_NULL, node = MPI_COMM_NULL, leaders = MPI_COMM_NULL;
    MPI_Win win[3] = {MPI_WIN_NULL, MPI_WIN_NULL, MPI_WIN_NULL};  // V (two) and F
    MPI_Datatype vslice = MPI_DATATYPE_NULL, fslice = MPI_DATATYPE_NULL;
    int node_rank = 0, node_size = 1, position = 0, node_index = 0, nodes = 1;
    std::vector<int> node_first;  // per node: its first position (node-major order), then the end
    uint32_t slices = 0, n12 = 0;
    uint64_t points = 0;
    std::vector<double> weight, seconds;
    std::vector<uint32_t> cut;
    int fail_rank = -1;
    bool fail_kill = false;

    void free_window(int i)
    {
        if (win[i] == MPI_WIN_NULL) return;
        MPI_Win_unlock_all(win[i]);
        MPI_Win_free(&win[i]);
    }
    void* allocate(int i, uint64_t bytes, int unit)
    {
        void* base = nullptr;
        const MPI_Aint size = node_rank == 0 ? static_cast<MPI_Aint>(bytes) : 0;
        MPI_Win_allocate_shared(size, unit, MPI_INFO_NULL, node, &base, &win[i]);
        MPI_Aint got = 0;
        int du = 0;
        MPI_Win_shared_query(win[i], 0, &got, &du, &base);
        MPI_Win_lock_all(MPI_MODE_NOCHECK, win[i]);
        return base;
    }
};

MpiStages::MpiStages(MpiJob& job, const Solver& solver, bool shared) : job_(job), impl_(std::make_unique<Impl>())
{
    Impl& m = *impl_;
    m.world = MPI_COMM_WORLD;
    if (shared)
        MPI_Comm_split_type(m.world, MPI_COMM_TYPE_SHARED, job.rank(), MPI_INFO_NULL, &m.node);
    else
        MPI_Comm_split(m.world, job.rank(), 0, &m.node);
    MPI_Comm_rank(m.node, &m.node_rank);
    MPI_Comm_size(m.node, &m.node_size);
    // Node-major order of the ranks (nodes by their first world rank): every
    // node's slices form one contiguous range, exchanged as one block.
    int leader = job.rank();
    MPI_Bcast(&leader, 1, MPI_INT, 0, m.node);
    std::vector<int> key(2 * static_cast<size_t>(job.size()));
    const int mine[2] = {leader, m.node_rank};
    MPI_Allgather(mine, 2, MPI_INT, key.data(), 2, MPI_INT, m.world);
    std::vector<std::pair<int, int>> order;
    for (int r = 0; r < job.size(); ++r) order.emplace_back(key[2 * r], key[2 * r + 1]);
    std::sort(order.begin(), order.end());
    for (int p = 0; p < job.size(); ++p) {
        if (p == 0 || order[p].first != order[p - 1].first) m.node_first.push_back(p);
        if (order[p] == std::make_pair(leader, m.node_rank)) m.position = p;
    }
    m.node_first.push_back(job.size());
    m.nodes = static_cast<int>(m.node_first.size()) - 1;
    for (int n = 0; n < m.nodes; ++n)
        if (order[m.node_first[n]].first == leader) m.node_index = n;
    MPI_Comm_split(m.world, m.node_rank == 0 ? 0 : MPI_UNDEFINED, leader, &m.leaders);

    m.slices = solver.slices();
    m.n12 = solver.slice_points();
    m.points = solver.points();
    MPI_Type_contiguous(static_cast<int>(m.n12), MPI_FLOAT, &m.vslice);
    MPI_Type_commit(&m.vslice);
    MPI_Type_contiguous(static_cast<int>(m.n12), MPI_INT8_T, &m.fslice);
    MPI_Type_commit(&m.fslice);
    v_[0] = static_cast<float*>(m.allocate(0, m.points * sizeof(float), sizeof(float)));
    v_[1] = static_cast<float*>(m.allocate(1, m.points * sizeof(float), sizeof(float)));
    f_ = static_cast<int8_t*>(m.allocate(2, m.points, 1));
    if (m.node_rank == 0) solver.terminal(v_[0]);
    sync();

    // The first stage is balanced by the cost model (gather-accumulates per
    // slice), every later one by the slice times measured in the stage before.
    m.weight.resize(m.slices);
    m.seconds.assign(m.slices, 0.0);
    for (uint32_t s = 0; s < m.slices; ++s) m.weight[s] = static_cast<double>(solver.slice_work(s));
    m.cut = partition(m.weight, job.size());

    if (const char* f = std::getenv("FLOCKGEN_FAIL_RANK")) {
        // Test hook (docs/generator.md): this rank fails in its first stage.
        m.fail_rank = std::atoi(f);
        m.fail_kill = std::strstr(f, ":kill") != nullptr;
    }
    stats_.ranks = job.size();
    stats_.nodes = m.nodes;
    stats_.node_ranks = m.node_size;
    stats_.node_bytes = m.points * (2 * sizeof(float) + 1);
    stats_.reduce_bytes = static_cast<uint64_t>(m.slices) * sizeof(double);
}

MpiStages::~MpiStages()
{
    Impl& m = *impl_;
    for (int i = 0; i < 3; ++i) m.free_window(i);
    if (m.vslice != MPI_DATATYPE_NULL) MPI_Type_free(&m.vslice);
    if (m.fslice != MPI_DATATYPE_NULL) MPI_Type_free(&m.fslice);
    if (m.leaders != MPI_COMM_NULL) MPI_Comm_free(&m.leaders);
    if (m.node != MPI_COMM_NULL) MPI_Comm_free(&m.node);
}

std::vector<uint32_t> MpiStages::partition(const std::vector<double>& weight, int parts)
{
    double total = 0;
    for (double w : weight) total += w;
    std::vector<uint32_t> cut(static_cast<size_t>(parts) + 1, static_cast<uint32_t>(weight.size()));
    cut[0] = 0;
    double sum = 0;
    uint32_t s = 0;
    for (int p = 1; p < parts; ++p) {
        // The first slice at which the running sum reaches p / parts of the total.
        const double goal = total * p / parts;
        while (s < weight.size() && sum + weight[s] * 0.5 < goal) sum += weight[s++];
        cut[static_cast<size_t>(p)] = s;
    }
    return cut;
}

void MpiStages::sync()
{
    Impl& m = *impl_;
    for (MPI_Win w : m.win)
        if (w != MPI_WIN_NULL) MPI_Win_sync(w);
    MPI_Barrier(m.node);
    for (MPI_Win w : m.win)
        if (w != MPI_WIN_NULL) MPI_Win_sync(w);
}

void MpiStages::agree_or_throw(const std::string& error)
{
    const double t = MPI_Wtime();
    const bool ok = job_.agree(error);
    stats_.wait_s += MPI_Wtime() - t;
    if (!ok) throw ReportedError();
}

void MpiStages::stage(const Solver& solver, uint32_t k, const std::vector<uint32_t>& reps,
                      const std::vector<uint32_t>& copies, const float* v_next, float* v_cur, int8_t* f_cur,
                      Progress* progress)
{
    (void)k;
    Impl& m = *impl_;
    const uint32_t lo = m.cut[static_cast<size_t>(m.position)], hi = m.cut[static_cast<size_t>(m.position) + 1];
    std::vector<uint32_t> mine;
    uint64_t own = 0, total = 0;
    for (uint32_t s : reps) {
        const uint64_t w = solver.slice_work(s);
        total += w;
        if (s >= lo && s < hi) {
            mine.push_back(s);
            own += w;
        }
    }
    std::string error;
    const double t0 = MPI_Wtime();
    try {
        if (m.fail_rank == job_.rank()) {
            m.fail_rank = -1;
            if (m.fail_kill) std::raise(SIGKILL);
            throw Error("injected failure (FLOCKGEN_FAIL_RANK)");
        }
        std::fill(m.seconds.begin(), m.seconds.end(), 0.0);
        // The progress bar (rank 0) counts its own work scaled to the stage's.
        const double scale = own ? static_cast<double>(total) / static_cast<double>(own) : 1.0;
        solver.backup_slices(mine, v_next, v_cur, f_cur, progress, scale, m.seconds.data());
        if (progress) {
            uint64_t added = 0;
            for (uint32_t s : mine)
                added += static_cast<uint64_t>(static_cast<double>(solver.slice_work(s)) * scale);
            if (total > added) progress->add(total - added);
        }
    } catch (const std::bad_alloc&) {
        error = "out of memory";
    } catch (const std::exception& e) {
        error = e.what();
    }
    stats_.compute_s += MPI_Wtime() - t0;
    agree_or_throw(error);

    const double t1 = MPI_Wtime();
    sync();
    if (m.leaders != MPI_COMM_NULL && m.nodes > 1) {
        // Every node's slices to every other node, in place.
        std::vector<int> counts(static_cast<size_t>(m.nodes)), displs(static_cast<size_t>(m.nodes));
        for (int n = 0; n < m.nodes; ++n) {
            displs[n] = static_cast<int>(m.cut[static_cast<size_t>(m.node_first[n])]);
            counts[n] = static_cast<int>(m.cut[static_cast<size_t>(m.node_first[n + 1])]) - displs[n];
        }
        MPI_Allgatherv(MPI_IN_PLACE, 0, MPI_DATATYPE_NULL, v_cur, counts.data(), displs.data(), m.vslice, m.leaders);
        MPI_Allgatherv(MPI_IN_PLACE, 0, MPI_DATATYPE_NULL, f_cur, counts.data(), displs.data(), m.fslice, m.leaders);
        const uint64_t others = m.slices - static_cast<uint32_t>(counts[static_cast<size_t>(m.node_index)]);
        stats_.exchange_bytes = others * m.n12 * (sizeof(float) + 1);
    }
    sync();
    stats_.wait_s += MPI_Wtime() - t1;

    const double t2 = MPI_Wtime();
    std::vector<uint32_t> my_copies;
    for (size_t j = static_cast<size_t>(m.node_rank); j < copies.size(); j += static_cast<size_t>(m.node_size))
        my_copies.push_back(copies[j]);
    solver.copy_slices(my_copies, v_cur, f_cur);
    stats_.compute_s += MPI_Wtime() - t2;

    const double t3 = MPI_Wtime();
    sync();
    // The next stage's partition from this one's slice times (every rank the same).
    MPI_Allreduce(MPI_IN_PLACE, m.seconds.data(), static_cast<int>(m.slices), MPI_DOUBLE, MPI_SUM, m.world);
    stats_.wait_s += MPI_Wtime() - t3;
    double busiest = 0, sum = 0;
    for (int p = 0; p < job_.size(); ++p) {
        double t = 0;
        for (uint32_t s = m.cut[static_cast<size_t>(p)]; s < m.cut[static_cast<size_t>(p) + 1]; ++s) t += m.seconds[s];
        busiest = std::max(busiest, t);
        sum += t;
    }
    stats_.imbalance = sum > 0 ? busiest * job_.size() / sum : 1.0;
    double measured = 0;
    for (uint32_t s : reps) measured += m.seconds[s];
    if (measured > 0) {
        // A slice too fast for the clock keeps its cost model's share.
        for (uint32_t s = 0; s < m.slices; ++s) m.weight[s] = m.seconds[s];
    }
    m.cut = partition(m.weight, job_.size());
}

void MpiStages::staged(uint32_t k)
{
    (void)k;
    agree_or_throw("");  // rank 0's sink has read the stage (or failed)
}

void MpiStages::finish(const float* v0, const int8_t* f0, Solution& sol)
{
    Impl& m = *impl_;
    // The other value array is dead: free it before rank 0 copies V_0 and F_0.
    const int dead = v0 == v_[0] ? 1 : 0;
    m.free_window(dead);
    v_[dead] = nullptr;
    std::string error;
    if (job_.root()) {
        try {
            sol.v0.assign(v0, v0 + m.points);
            sol.f0.assign(f0, f0 + m.points);
        } catch (const std::bad_alloc&) {
            error = "out of memory";
        }
    }
    agree_or_throw(error);
    uint64_t peak = peak_rss_bytes();
    stats_.peak_rss.assign(static_cast<size_t>(job_.size()), 0);
    MPI_Gather(&peak, 1, MPI_UINT64_T, stats_.peak_rss.data(), 1, MPI_UINT64_T, 0, m.world);
    rusage ru{};
    getrusage(RUSAGE_SELF, &ru);
    double cpu = static_cast<double>(ru.ru_utime.tv_sec + ru.ru_stime.tv_sec) +
                 1e-6 * static_cast<double>(ru.ru_utime.tv_usec + ru.ru_stime.tv_usec);
    stats_.cpu_s.assign(static_cast<size_t>(job_.size()), 0.0);
    MPI_Gather(&cpu, 1, MPI_DOUBLE, stats_.cpu_s.data(), 1, MPI_DOUBLE, 0, m.world);
    m.free_window(1 - dead);
    m.free_window(2);
    v_[1 - dead] = nullptr;
    f_ = nullptr;
}

}  // namespace flockgen
