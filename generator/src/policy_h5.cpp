// policy_h5.cpp - see policy_h5.hpp.
#include "flockgen/policy_h5.hpp"

#include <zlib.h>

#include <array>
#include <cstring>

#include "flockgen/error.hpp"
#include "h5util.hpp"

namespace flockgen {

namespace {

constexpr const char* kFormat = "flock-policy";
constexpr uint32_t kFormatVersion = 1;

std::array<hsize_t, 6> grid_dims(const flock_grid_t& g)
{
    return {g.axis[5].count, g.axis[4].count, g.axis[3].count, g.axis[2].count, g.axis[1].count, g.axis[0].count};
}

// Writes a [n6..n1] dataset chunked one (z1, z2) slice per chunk, deflated.
void write_grid_dataset(hid_t parent, const std::string& name, const flock_grid_t& g, hid_t type,
                        size_t elem_size, const void* data, int level)
{
    const auto dims = grid_dims(g);
    const hsize_t chunk[6] = {1, 1, 1, 1, dims[4], dims[5]};
    h5::Handle space(h5::check(H5Screate_simple(6, dims.data(), nullptr), "HDF5: dataspace for " + name));
    h5::Handle dcpl(h5::check(H5Pcreate(H5P_DATASET_CREATE), "HDF5: H5Pcreate"));
    h5::check_status(H5Pset_obj_track_times(dcpl, 0), "HDF5: track times");
    h5::check_status(H5Pset_chunk(dcpl, 6, chunk), "HDF5: H5Pset_chunk");
    // Multi-byte values: byte shuffle before deflate (HDF5's shuffle filter, applied
    // here because the chunks are written pre-filtered), which roughly halves V.
    const bool shuffle = level > 0 && elem_size > 1;
    if (shuffle) h5::check_status(H5Pset_shuffle(dcpl), "HDF5: H5Pset_shuffle");
    if (level > 0) h5::check_status(H5Pset_deflate(dcpl, static_cast<unsigned>(level)), "HDF5: H5Pset_deflate");
    h5::check_status(H5Pset_fill_time(dcpl, H5D_FILL_TIME_NEVER), "HDF5: fill time");
    h5::check_status(H5Pset_alloc_time(dcpl, H5D_ALLOC_TIME_INCR), "HDF5: alloc time");
    h5::Handle d(h5::check(H5Dcreate2(parent, name.c_str(), type, space, H5P_DEFAULT, dcpl, H5P_DEFAULT),
                           "HDF5: cannot create dataset " + name));
    const size_t slice_bytes = static_cast<size_t>(dims[4] * dims[5]) * elem_size;
    const size_t slices = static_cast<size_t>(dims[0] * dims[1] * dims[2] * dims[3]);
    const size_t batch = 512;
    std::vector<std::vector<unsigned char>> out(batch);
    std::vector<int> ok(batch);
    const unsigned char* bytes = static_cast<const unsigned char*>(data);
    for (size_t b0 = 0; b0 < slices; b0 += batch) {
        const size_t nb = std::min(batch, slices - b0);
        if (level > 0) {
#pragma omp parallel for schedule(dynamic, 4)
            for (int64_t jj = 0; jj < static_cast<int64_t>(nb); ++jj) {
                const size_t j = static_cast<size_t>(jj);
                const unsigned char* src = bytes + (b0 + j) * slice_bytes;
                std::vector<unsigned char> shuffled;
                if (shuffle) {  // H5Z shuffle: byte k of every element together, k = 0..size-1
                    shuffled.resize(slice_bytes);
                    const size_t n = slice_bytes / elem_size;
                    for (size_t e = 0; e < n; ++e)
                        for (size_t b = 0; b < elem_size; ++b) shuffled[b * n + e] = src[e * elem_size + b];
                    src = shuffled.data();
                }
                uLongf len = compressBound(static_cast<uLong>(slice_bytes));
                out[j].resize(len);
                ok[j] = compress2(out[j].data(), &len, src, static_cast<uLong>(slice_bytes), level) == Z_OK;
                out[j].resize(len);
            }
        }
        for (size_t j = 0; j < nb; ++j) {
            size_t s = b0 + j;
            hsize_t off[6] = {0, 0, 0, 0, 0, 0};
            off[3] = s % dims[3];
            s /= dims[3];
            off[2] = s % dims[2];
            s /= dims[2];
            off[1] = s % dims[1];
            off[0] = s / dims[1];
            if (level > 0) {
                if (!ok[j]) throw Error("zlib: compression failed for " + name);
                h5::check_status(H5Dwrite_chunk(d, H5P_DEFAULT, 0, off, out[j].size(), out[j].data()),
                                 "HDF5: cannot write " + name + " (disk full?)");
            } else {
                h5::check_status(H5Dwrite_chunk(d, H5P_DEFAULT, 0, off, slice_bytes, bytes + (b0 + j) * slice_bytes),
                                 "HDF5: cannot write " + name + " (disk full?)");
            }
        }
    }
}

void write_grid_group(hid_t file, const flock_grid_t& g)
{
    h5::Handle grp = h5::create_group(file, "grid");
    float first[6], step[6];
    uint32_t count[6], wraps[6];
    for (int i = 0; i < 6; ++i) {
        first[i] = g.axis[i].first;
        step[i] = g.axis[i].step;
        count[i] = g.axis[i].count;
        wraps[i] = g.axis[i].wraps;
    }
    h5::attr_f32_array(grp, "first", first, 6);
    h5::attr_f32_array(grp, "step", step, 6);
    h5::attr_u32_array(grp, "count", count, 6);
    h5::attr_u32_array(grp, "wraps", wraps, 6);
    h5::attr_string(grp, "units", "m,m,rad,rad,rad,rad");
    h5::attr_string(grp, "axes", "z1,z2,z3,z4,z5,z6");
}

void write_samples(hid_t file, const SampleSet& s)
{
    h5::Handle grp = h5::create_group(file, "samples");
    h5::attr_u32(grp, "count", s.count());
    h5::attr_u32(grp, "mirrored", s.mirrored() ? 1u : 0u);
    h5::attr_string(grp, "fields", "dx_m,dy_m,dpsi_rad,roll_end_rad");
    h5::attr_string(grp, "families", "decrease,hold,increase");
    const std::vector<hsize_t> dims = {s.count(), s.commands(), 3, 4};
    std::vector<double> buf(static_cast<size_t>(s.count()) * s.commands() * 12);
    for (int who = 0; who < 2; ++who) {
        const auto& all = who == 0 ? s.follower_all() : s.leader_all();
        for (size_t i = 0; i < all.size(); ++i) {
            buf[i * 4 + 0] = all[i].dx_m;
            buf[i * 4 + 1] = all[i].dy_m;
            buf[i * 4 + 2] = all[i].dpsi_rad;
            buf[i * 4 + 3] = all[i].roll_end_rad;
        }
        h5::write_dataset(grp, who == 0 ? "follower" : "leader", H5T_NATIVE_DOUBLE, dims, buf.data());
    }
    h5::write_dataset(grp, "leader_next", H5T_NATIVE_INT8, {s.count(), s.commands()}, s.leader_next_all().data());
    h5::write_dataset(grp, "airspeed_mps", H5T_NATIVE_DOUBLE, {s.count(), 2}, s.airspeed_mps.data());
    h5::write_dataset(grp, "trajectory", H5T_NATIVE_UINT32, {s.count(), 2, 3}, s.trajectory.data());
}

void write_roll(hid_t file, const RollData& r)
{
    h5::Handle grp = h5::create_group(file, "roll");
    h5::attr_f64(grp, "dt_s", r.dt_s());
    h5::attr_string(grp, "units", "rad");
    h5::attr_string(grp, "source", r.source);
    for (int f = 0; f < 3; ++f) {
        const Family fam = static_cast<Family>(f);
        h5::write_dataset(grp, family_name(fam), H5T_NATIVE_DOUBLE, {r.count(fam), r.samples()},
                          r.values(fam).data());
    }
}

}  // namespace

struct PolicyWriter::Impl {
    AtomicPath path;
    h5::Handle file;
    h5::Handle stages;
    flock_grid_t grid;
    bool keep_stages;
    int level;
    explicit Impl(const std::string& p) : path(p) {}
};

PolicyWriter::PolicyWriter(const std::string& path, const Config& config, const SampleSet& samples,
                           const RollData& roll)
    : impl_(std::make_unique<Impl>(path))
{
    h5::quiet();
    impl_->grid = config.grid();
    impl_->keep_stages = config.keep_stages;
    impl_->level = static_cast<int>(config.deflate_level);
    h5::Handle fcpl = h5::file_create_plist();
    impl_->file = h5::Handle(H5Fcreate(impl_->path.temp().c_str(), H5F_ACC_TRUNC, fcpl, H5P_DEFAULT));
    if (!impl_->file.valid()) throw Error("cannot create '" + impl_->path.temp() + "' (directory missing or not writable?)");
    hid_t f = impl_->file;
    h5::attr_string(f, "format", kFormat);
    h5::attr_u32(f, "format_version", kFormatVersion);
    h5::attr_string(f, "flock_version", FLOCK_VERSION_STRING);
    write_grid_group(f, impl_->grid);
    {
        h5::Handle p = h5::create_group(f, "params");
        h5::attr_f32(p, "a_m", static_cast<float>(config.a_m));
        h5::attr_f32(p, "b_m", static_cast<float>(config.b_m));
        h5::attr_f32(p, "beta_per_m", static_cast<float>(config.beta_per_m));
        h5::attr_f64(p, "airspeed_mean_mps", config.airspeed_mean_mps);
        h5::attr_f64(p, "airspeed_sigma_mps", config.airspeed_sigma_mps);
        h5::attr_f64(p, "step_s", config.step_s);
        h5::attr_f64(p, "gravity_mps2", config.gravity_mps2);
        h5::attr_u32(p, "horizon_k", static_cast<uint32_t>(config.horizon_k));
        h5::attr_u32(p, "samples_np", static_cast<uint32_t>(config.samples_np));
        h5::attr_u32(p, "mirror", config.mirror ? 1u : 0u);
        h5::attr_u64(p, "seed", config.seed);
        const std::string text = config.canonical_toml();
        h5::attr_u64(p, "config_hash", fnv1a64(text.data(), text.size()));
        h5::attr_string(p, "config", text);
    }
    write_samples(f, samples);
    write_roll(f, roll);
    impl_->stages = h5::create_group(f, "stages");
}

PolicyWriter::~PolicyWriter() = default;

const std::string& PolicyWriter::temp_path() const { return impl_->path.temp(); }

void PolicyWriter::stage(uint32_t k, const float* v, const int8_t* f)
{
    const bool keep = impl_->keep_stages && k > 0;
    if (keep || k == 1)
        write_grid_dataset(impl_->stages, "V" + std::to_string(k), impl_->grid, H5T_NATIVE_FLOAT, sizeof(float), v,
                           impl_->level);
    if (keep && f)
        write_grid_dataset(impl_->stages, "F" + std::to_string(k), impl_->grid, H5T_NATIVE_INT8, 1, f, impl_->level);
}

void PolicyWriter::finish(const Solution& s)
{
    write_grid_dataset(impl_->file, "F0", impl_->grid, H5T_NATIVE_INT8, 1, s.f0.data(), impl_->level);
    write_grid_dataset(impl_->file, "V0", impl_->grid, H5T_NATIVE_FLOAT, sizeof(float), s.v0.data(), impl_->level);
    impl_->stages.reset();
    if (H5Fflush(impl_->file, H5F_SCOPE_GLOBAL) < 0) throw Error("cannot write '" + impl_->path.temp() + "'");
    impl_->file.reset();
    impl_->path.commit();
}

namespace {

std::vector<hsize_t> expect_dims(hid_t d, const std::string& name, const std::vector<hsize_t>& want)
{
    auto dims = h5::dataset_dims(d);
    if (dims != want) throw Error("dataset " + name + " has the wrong shape");
    return dims;
}

template <typename T>
std::vector<T> read_all(hid_t file, const std::string& name, hid_t type, const std::vector<hsize_t>& want)
{
    if (H5Lexists(file, name.c_str(), H5P_DEFAULT) <= 0) throw Error("dataset " + name + " missing");
    h5::Handle d(H5Dopen2(file, name.c_str(), H5P_DEFAULT));
    if (!d.valid()) throw Error("cannot open dataset " + name);
    expect_dims(d, name, want);
    size_t n = 1;
    for (hsize_t x : want) n *= static_cast<size_t>(x);
    std::vector<T> v(n);
    if (H5Dread(d, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()) < 0) throw Error("cannot read dataset " + name);
    return v;
}

h5::Handle open_policy(const std::string& path)
{
    h5::quiet();
    if (H5Fis_hdf5(path.c_str()) <= 0) throw Error("policy '" + path + "': not an HDF5 file (or unreadable)");
    h5::Handle f(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT));
    if (!f.valid()) throw Error("policy '" + path + "': cannot open");
    return f;
}

std::vector<hsize_t> grid_shape(const flock_grid_t& g)
{
    const auto a = grid_dims(g);
    return std::vector<hsize_t>(a.begin(), a.end());
}

flock_grid_t read_grid(hid_t file)
{
    h5::Handle g(H5Gopen2(file, "grid", H5P_DEFAULT));
    if (!g.valid()) throw Error("group /grid missing");
    const auto first = h5::read_attr_f64_array(g, "first");
    const auto step = h5::read_attr_f64_array(g, "step");
    const auto count = h5::read_attr_u64_array(g, "count");
    const auto wraps = h5::read_attr_u64_array(g, "wraps");
    if (first.size() != 6 || step.size() != 6 || count.size() != 6 || wraps.size() != 6)
        throw Error("/grid attributes must have 6 values");
    flock_grid_t grid;
    for (int i = 0; i < 6; ++i) {
        if (count[i] > UINT32_MAX) throw Error("/grid count out of range");
        grid.axis[i] = {static_cast<float>(first[i]), static_cast<float>(step[i]), static_cast<uint32_t>(count[i]),
                        wraps[i] ? 1u : 0u};
    }
    if (flock_grid_validate(&grid) != FLOCK_OK) throw Error("/grid is not a valid grid");
    return grid;
}

}  // namespace

PolicyFile read_policy_h5(const std::string& path, bool load_values)
{
    h5::Handle f = open_policy(path);
    try {
        PolicyFile p;
        if (h5::read_attr_string(f, "format") != kFormat) throw Error("format is not flock-policy");
        if (h5::read_attr_u64(f, "format_version") != kFormatVersion) throw Error("unsupported format_version");
        p.flock_version = h5::read_attr_string(f, "flock_version");
        p.grid = read_grid(f);
        {
            h5::Handle g(H5Gopen2(f, "params", H5P_DEFAULT));
            if (!g.valid()) throw Error("group /params missing");
            p.cost.a_m = static_cast<float>(h5::read_attr_f64(g, "a_m"));
            p.cost.b_m = static_cast<float>(h5::read_attr_f64(g, "b_m"));
            p.cost.beta_per_m = static_cast<float>(h5::read_attr_f64(g, "beta_per_m"));
            p.airspeed_mean_mps = h5::read_attr_f64(g, "airspeed_mean_mps");
            p.airspeed_sigma_mps = h5::read_attr_f64(g, "airspeed_sigma_mps");
            p.step_s = h5::read_attr_f64(g, "step_s");
            p.gravity_mps2 = h5::read_attr_f64(g, "gravity_mps2");
            p.horizon_k = static_cast<uint32_t>(h5::read_attr_u64(g, "horizon_k"));
            p.samples_np = static_cast<uint32_t>(h5::read_attr_u64(g, "samples_np"));
            p.seed = h5::read_attr_u64(g, "seed");
            p.config_hash = h5::read_attr_u64(g, "config_hash");
            p.config = h5::read_attr_string(g, "config");
        }
        {
            h5::Handle g(H5Gopen2(f, "samples", H5P_DEFAULT));
            if (!g.valid()) throw Error("group /samples missing");
            const uint32_t n = static_cast<uint32_t>(h5::read_attr_u64(g, "count"));
            const uint32_t c = p.grid.axis[FLOCK_Z4].count;
            if (n == 0 || n > 10000000) throw Error("/samples count out of range");
            SampleSet s(n, c);
            s.set_mirrored(h5::read_attr_u64(g, "mirrored") != 0);
            for (int who = 0; who < 2; ++who) {
                const std::string name = who == 0 ? "samples/follower" : "samples/leader";
                auto v = read_all<double>(f, name, H5T_NATIVE_DOUBLE, {n, c, 3, 4});
                for (uint32_t i = 0; i < n; ++i)
                    for (uint32_t k = 0; k < c; ++k)
                        for (int fam = 0; fam < 3; ++fam) {
                            const double* q = &v[((static_cast<size_t>(i) * c + k) * 3 + fam) * 4];
                            StepOutcome& o = who == 0 ? s.follower(i, k, static_cast<Family>(fam))
                                                      : s.leader(i, k, static_cast<Family>(fam));
                            o = {q[0], q[1], q[2], q[3]};
                        }
            }
            auto next = read_all<int8_t>(f, "samples/leader_next", H5T_NATIVE_INT8, {n, c});
            for (uint32_t i = 0; i < n; ++i)
                for (uint32_t k = 0; k < c; ++k) {
                    const int8_t o = next[static_cast<size_t>(i) * c + k];
                    const int t = static_cast<int>(k) + o;
                    if (o < -1 || o > 1 || t < 0 || t >= static_cast<int>(c))
                        throw Error("/samples/leader_next holds an impossible command change");
                    s.leader_next(i, k) = o;
                }
            s.airspeed_mps = read_all<double>(f, "samples/airspeed_mps", H5T_NATIVE_DOUBLE, {n, 2});
            s.trajectory = read_all<uint32_t>(f, "samples/trajectory", H5T_NATIVE_UINT32, {n, 2, 3});
            p.samples = std::move(s);
        }
        if (load_values) {
            const auto shape = grid_shape(p.grid);
            p.f0 = read_all<int8_t>(f, "F0", H5T_NATIVE_INT8, shape);
            p.v0 = read_all<float>(f, "V0", H5T_NATIVE_FLOAT, shape);
            p.v1 = read_all<float>(f, "stages/V1", H5T_NATIVE_FLOAT, shape);
        }
        return p;
    } catch (const Error& e) {
        throw Error("policy '" + path + "': " + e.what());
    }
}

std::vector<float> read_policy_values(const std::string& path, const std::string& dataset)
{
    h5::Handle f = open_policy(path);
    try {
        return read_all<float>(f, dataset, H5T_NATIVE_FLOAT, grid_shape(read_grid(f)));
    } catch (const Error& e) {
        throw Error("policy '" + path + "': " + e.what());
    }
}

std::vector<int8_t> read_policy_actions(const std::string& path, const std::string& dataset)
{
    h5::Handle f = open_policy(path);
    try {
        return read_all<int8_t>(f, dataset, H5T_NATIVE_INT8, grid_shape(read_grid(f)));
    } catch (const Error& e) {
        throw Error("policy '" + path + "': " + e.what());
    }
}

}  // namespace flockgen
