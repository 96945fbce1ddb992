// policy_file.cpp - see policy_file.hpp. The file itself is read and written by
// policy-files/ (flock/policy_files.h); this adds the generator's types, the
// parallel compression of the grid datasets, and exceptions.
#include "flockgen/policy_file.hpp"

#include <algorithm>
#include <cstdlib>
#include <cstring>

#include "flock/policy_files.h"
#include "flockgen/error.hpp"

namespace flockgen {

namespace {

// Error text of the policy-files calls: "<path>: <what>".
struct Err {
    char text[FLOCK_ATOMIC_PATH_BYTES + 512] = {0};
    char* buf() { return text; }
    std::size_t size() const { return sizeof text; }
};

// A reader's failure is the input file's (a bad input), a writer's the output's.
void check(int rc, const Err& e, Error::Kind kind = Error::Kind::bad_input)
{
    if (rc != 0) throw Error(e.text, kind);
}

void check_write(int rc, const Err& e) { check(rc, e, Error::Kind::io); }

// Owns a reader; closes it on scope exit.
struct Reader {
    flock_pf_reader_t* r = nullptr;
    explicit Reader(const std::string& path)
    {
        Err e;
        check(flock_pf_open(&r, path.c_str(), 0, e.buf(), e.size()), e);
    }
    ~Reader() { flock_pf_close(r); }
    Reader(const Reader&) = delete;
    Reader& operator=(const Reader&) = delete;
    TableMeta meta() const
    {
        TableMeta m;
        static_cast<flock_policy_meta_t&>(m) = *flock_pf_meta(r);
        return m;
    }
    std::string string_attr(const char* object, const char* name)
    {
        Err e;
        char* s = nullptr;
        check(flock_pf_read_string(r, object, name, &s, e.buf(), e.size()), e);
        std::string out(s);
        std::free(s);
        return out;
    }
    template <typename T>
    std::vector<T> grid_dataset(const std::string& name, flock_pf_elem_t elem)
    {
        uint32_t n = 0;
        flock_grid_size(&flock_pf_meta(r)->grid, &n);  // valid: checked on open
        std::vector<T> v(n);
        Err e;
        check(flock_pf_read_grid_dataset(r, name.c_str(), elem, v.data(), e.buf(), e.size()), e);
        return v;
    }
    SampleSet samples();
};

// Dataset names as the reader takes them (no leading slash).
std::string dataset_name(const std::string& name)
{
    return !name.empty() && name[0] == '/' ? name.substr(1) : name;
}

SampleSet Reader::samples()
{
    Err e;
    uint32_t n = 0, mirrored = 0;
    check(flock_pf_read_samples_count(r, &n, &mirrored, e.buf(), e.size()), e);
    const uint32_t c = flock_pf_meta(r)->grid.axis[FLOCK_Z4].count;
    const std::size_t outcomes = static_cast<std::size_t>(n) * c * 12;
    std::vector<double> follower(outcomes), leader(outcomes);
    std::vector<int8_t> next(static_cast<std::size_t>(n) * c);
    SampleSet s(n, c);
    s.set_mirrored(mirrored != 0);
    s.airspeed_mps.resize(static_cast<std::size_t>(n) * 2);
    s.trajectory.resize(static_cast<std::size_t>(n) * 6);
    flock_pf_samples_t in{n, c, mirrored, follower.data(), leader.data(), next.data(), s.airspeed_mps.data(),
                          s.trajectory.data()};
    check(flock_pf_read_samples(r, &in, e.buf(), e.size()), e);
    for (uint32_t i = 0; i < n; ++i) {
        for (uint32_t k = 0; k < c; ++k) {
            s.leader_next(i, k) = next[static_cast<std::size_t>(i) * c + k];
            for (int fam = 0; fam < 3; ++fam) {
                const std::size_t at = ((static_cast<std::size_t>(i) * c + k) * 3 + static_cast<std::size_t>(fam)) * 4;
                const double* q = &follower[at];
                const double* l = &leader[at];
                s.follower(i, k, static_cast<Family>(fam)) = {q[0], q[1], q[2], q[3]};
                s.leader(i, k, static_cast<Family>(fam)) = {l[0], l[1], l[2], l[3]};
            }
        }
    }
    return s;
}

// The sample outcomes as the [N][nC][3][4] doubles of /samples.
std::vector<double> outcome_table(const std::vector<StepOutcome>& all)
{
    std::vector<double> buf(all.size() * 4);
    for (std::size_t i = 0; i < all.size(); ++i) {
        buf[i * 4 + 0] = all[i].dx_m;
        buf[i * 4 + 1] = all[i].dy_m;
        buf[i * 4 + 2] = all[i].dpsi_rad;
        buf[i * 4 + 3] = all[i].roll_end_rad;
    }
    return buf;
}

}  // namespace

TableMeta policy_meta(const Config& config)
{
    // The mapping from the configuration to FLOCK_POLICY_PARAMS (flock/policy_meta.h).
    constexpr int kFields = 0
#define COUNT_FIELD_(...) +1
        FLOCK_POLICY_PARAMS(COUNT_FIELD_);
#undef COUNT_FIELD_
    static_assert(kFields == 16, "policy_meta(): set every field of FLOCK_POLICY_PARAMS");
    const std::string text = config.canonical_toml();
    TableMeta m;
    m.grid = config.grid();
    m.cost = config.cost();
    m.airspeed_mean_mps = config.airspeed_mean_mps;
    m.airspeed_sigma_mps = config.airspeed_sigma_mps;
    m.step_s = config.step_s;
    m.gravity_mps2 = config.gravity_mps2;
    m.horizon_k = static_cast<uint32_t>(config.horizon_k);
    m.samples_np = static_cast<uint32_t>(config.samples_np);
    m.mirror = config.mirror ? 1u : 0u;
    m.seed = config.seed;
    m.config_hash = fnv1a64(text.data(), text.size());
    m.leader_model = leader_model_kind(config);
    m.leader_model_hash = leader_model_hash(config);
    return m;
}

struct PolicyWriter::Impl {
    flock_pf_writer_t* w = nullptr;
    std::string temp;
    flock_grid_t grid{};
    bool keep_stages = false;
    int level = 0;
    ~Impl() { flock_pf_abort(w); }

    // Writes a grid dataset: slices compressed in parallel, batch by batch, written in order.
    void grid_dataset(const std::string& name, flock_pf_elem_t elem, const void* data)
    {
        Err e;
        flock_pf_dataset_t d;
        check_write(flock_pf_dataset_create(w, &d, name.c_str(), &grid, elem, level, e.buf(), e.size()), e);
        struct Close {
            flock_pf_dataset_t* d;
            ~Close() { flock_pf_dataset_close(d); }
        } close{&d};
        const std::size_t slice_bytes = flock_pf_slice_bytes(&d), bound = flock_pf_chunk_bound(&d);
        const std::size_t slices = grid.axis[2].count * std::size_t{grid.axis[3].count} * grid.axis[4].count *
                                   grid.axis[5].count;
        const std::size_t batch = 512;
        std::vector<std::vector<unsigned char>> out(batch, std::vector<unsigned char>(bound));
        std::vector<std::size_t> len(batch);
        std::vector<int> ok(batch);
        const unsigned char* bytes = static_cast<const unsigned char*>(data);
        for (std::size_t b0 = 0; b0 < slices; b0 += batch) {
            const std::size_t nb = std::min(batch, slices - b0);
#pragma omp parallel for schedule(dynamic, 4)
            for (int64_t jj = 0; jj < static_cast<int64_t>(nb); ++jj) {
                const std::size_t j = static_cast<std::size_t>(jj);
                ok[j] = flock_pf_chunk_encode(&d, bytes + (b0 + j) * slice_bytes, out[j].data(), &len[j]) == 0;
            }
            for (std::size_t j = 0; j < nb; ++j) {
                if (!ok[j]) throw Error("zlib: compression failed for " + name);
                check_write(flock_pf_dataset_write_chunk(w, &d, static_cast<uint32_t>(b0 + j), out[j].data(), len[j],
                                                   e.buf(), e.size()),
                      e);
            }
        }
    }
};

PolicyWriter::PolicyWriter(const std::string& path, const Config& config, const SampleSet& samples,
                           const RollData& roll)
    : impl_(std::make_unique<Impl>())
{
    Err e;
    const TableMeta meta = policy_meta(config);
    impl_->grid = meta.grid;
    impl_->keep_stages = config.keep_stages;
    impl_->level = static_cast<int>(config.deflate_level);
    check_write(flock_pf_create(&impl_->w, path.c_str(), FLOCK_PF_FORMAT_POLICY, nullptr, e.buf(), e.size()), e);
    flock_pf_writer_t* w = impl_->w;
    impl_->temp = flock_pf_temp_path(w);
    check_write(flock_pf_write_grid(w, &meta.grid, e.buf(), e.size()), e);
    check_write(flock_pf_write_params(w, &meta, config.canonical_toml().c_str(), e.buf(), e.size()), e);
    std::vector<double> follower = outcome_table(samples.follower_all()), leader = outcome_table(samples.leader_all());
    // The writer only reads the arrays.
    const flock_pf_samples_t s{samples.count(),
                               samples.commands(),
                               samples.mirrored() ? 1u : 0u,
                               follower.data(),
                               leader.data(),
                               const_cast<int8_t*>(samples.leader_next_all().data()),
                               const_cast<double*>(samples.airspeed_mps.data()),
                               const_cast<uint32_t*>(samples.trajectory.data())};
    check_write(flock_pf_write_samples(w, &s, e.buf(), e.size()), e);
    if (!config.leader_transitions.empty()) {
        // Only with per-command rows, so that a policy.h5 without them stays as it was.
        const std::vector<double> p = leader_probabilities(config);
        const uint32_t dims[2] = {samples.commands(), 3u};
        check_write(flock_pf_write_group(w, "leader", e.buf(), e.size()), e);
        check_write(flock_pf_write_array(w, "leader/transitions", FLOCK_PF_FLOAT64, 2, dims, p.data(), e.buf(), e.size()),
              e);
    }
    const uint32_t counts[3] = {roll.count(Family::decrease), roll.count(Family::hold), roll.count(Family::increase)};
    const double* const values[3] = {roll.values(Family::decrease).data(), roll.values(Family::hold).data(),
                                     roll.values(Family::increase).data()};
    check_write(flock_pf_write_roll(w, roll.dt_s(), roll.source.c_str(), counts, roll.samples(), values, e.buf(), e.size()),
          e);
    check_write(flock_pf_write_group(w, "stages", e.buf(), e.size()), e);
}

PolicyWriter::~PolicyWriter() = default;

const std::string& PolicyWriter::temp_path() const { return impl_->temp; }

void PolicyWriter::stage(uint32_t k, const float* v, const int8_t* f)
{
    const bool keep = impl_->keep_stages && k > 0;
    if (keep || k == 1) impl_->grid_dataset("stages/V" + std::to_string(k), FLOCK_PF_FLOAT32, v);
    if (keep && f) impl_->grid_dataset("stages/F" + std::to_string(k), FLOCK_PF_INT8, f);
}

void PolicyWriter::finish(const Solution& s) { finish(s.f0.data(), s.v0.data()); }

void PolicyWriter::finish(const int8_t* f0, const float* v0)
{
    impl_->grid_dataset("F0", FLOCK_PF_INT8, f0);
    impl_->grid_dataset("V0", FLOCK_PF_FLOAT32, v0);
    Err e;
    flock_pf_writer_t* w = impl_->w;
    impl_->w = nullptr;  // commit frees it, also on failure
    check_write(flock_pf_commit(w, e.buf(), e.size()), e);
}

PolicyFile read_policy_file(const std::string& path, bool load_values)
{
    Reader rd(path);
    PolicyFile p;
    static_cast<TableMeta&>(p) = rd.meta();
    p.flock_version = rd.string_attr("/", "flock_version");
    p.config = rd.string_attr("/params", "config");
    p.samples = rd.samples();
    if (load_values) {
        p.f0 = rd.grid_dataset<int8_t>("F0", FLOCK_PF_INT8);
        p.v0 = rd.grid_dataset<float>("V0", FLOCK_PF_FLOAT32);
        p.v1 = rd.grid_dataset<float>("stages/V1", FLOCK_PF_FLOAT32);
    }
    return p;
}

std::vector<float> read_policy_values(const std::string& path, const std::string& dataset)
{
    Reader rd(path);
    return rd.grid_dataset<float>(dataset_name(dataset), FLOCK_PF_FLOAT32);
}

std::vector<int8_t> read_policy_actions(const std::string& path, const std::string& dataset)
{
    Reader rd(path);
    return rd.grid_dataset<int8_t>(dataset_name(dataset), FLOCK_PF_INT8);
}

PolicyF0 read_policy_f0(const std::string& h5_path)
{
    Reader rd(h5_path);
    PolicyF0 out;
    out.meta = rd.meta();
    out.f0 = rd.grid_dataset<int8_t>("F0", FLOCK_PF_INT8);
    return out;
}

TableMeta read_policy_meta(const std::string& h5_path)
{
    return Reader(h5_path).meta();
}

std::size_t pack_policy(const std::string& h5_path, const std::string& table_path, const TableCodecOptions& options)
{
    const PolicyF0 policy = read_policy_f0(h5_path);
    const std::vector<uint8_t> bytes = TableWriter(options).encode(policy.meta, policy.f0);
    write_table_file(table_path, bytes);
    return bytes.size();
}

}  // namespace flockgen
