// libFuzzer target: the table writer's input side, `flockgen pack`'s path: read_policy_f0()
// on real HDF5 files built from the input, then TableWriter::encode(). Which groups,
// attributes and the /F0 dataset exist, their shapes and types, the grid, the parameters and
// every F0 value come from the fuzzer's bytes. The HDF5 library's own binary parser is not
// the target (a third-party library); the reader's and the writer's checks are.
// Every file must be rejected with flockgen::Error, or give a table that the runtime opens and
// that decodes every state to exactly the F0 value read; then codec 2 (decision budget from the
// input's last byte) must give such a table too.
#include <hdf5.h>
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "flock/table.h"
#include "flockgen/error.hpp"
#include "flockgen/policy_file.hpp"
#include "flockgen/table_writer.hpp"

namespace {

struct Bytes {
    const uint8_t* p;
    size_t n;
    uint8_t u8() { return n ? (--n, *p++) : 0; }
    float f32()
    {
        float v = 0;
        if (n >= 4) {
            std::memcpy(&v, p, 4);
            p += 4;
            n -= 4;
        }
        return v;
    }
};

void attr(hid_t obj, const char* name, hid_t type, const void* v, hsize_t count)
{
    const hid_t s = count == 0 ? H5Screate(H5S_SCALAR) : H5Screate_simple(1, &count, nullptr);
    const hid_t a = H5Acreate2(obj, name, type, s, H5P_DEFAULT, H5P_DEFAULT);
    H5Awrite(a, type, v);
    H5Aclose(a);
    H5Sclose(s);
}

void string_attr(hid_t obj, const char* name, const std::string& v)
{
    const hid_t t = H5Tcopy(H5T_C_S1);
    H5Tset_size(t, v.size() + 1);
    attr(obj, name, t, v.c_str(), 0);
    H5Tclose(t);
}

// The root's format attributes, each present or not.
void write_root(hid_t file, Bytes& in, uint8_t f1)
{
    if (!(f1 & 1)) {
        string_attr(file, "format", (f1 & 2) ? "flock-policy" : "flock-roll");
    }
    if (!(f1 & 4)) {
        const uint32_t v = (f1 & 8) ? in.u8() : 1u;
        attr(file, "format_version", H5T_NATIVE_UINT32, &v, 0);
    }
}

struct Grid {
    uint32_t count[6], wraps[6];
    float first[6], step[6];
};

// Small counts; canonical values, or one raw fuzz value or flag.
Grid make_grid(Bytes& in, uint8_t f1)
{
    Grid g{};
    g.wraps[2] = 1;
    g.count[0] = 1 + in.u8() % 12;
    g.count[1] = 1 + in.u8() % 12;
    g.count[2] = 1 + in.u8() % 6;
    g.count[3] = g.count[4] = g.count[5] = 1 + 2 * (in.u8() % 2);  // 1 or 3 commands
    for (int i = 0; i < 6; ++i) {
        if (i < 2) {
            g.first[i] = -10.0f * static_cast<float>(g.count[i] / 2);
            g.step[i] = 10.0f;
        } else if (i == 2) {
            g.first[i] = 0.0f;
            g.step[i] = 6.2831853f / static_cast<float>(g.count[2]);
        } else {
            g.first[i] = g.count[i] == 1 ? 0.0f : -0.17453292f;
            g.step[i] = 0.17453292f;
        }
    }
    if (f1 & 16) {  // fuzz one grid value or flag
        const uint8_t which = in.u8() % 24;
        if (which < 6) {
            g.first[which] = in.f32();
        } else if (which < 12) {
            g.step[which - 6] = in.f32();
        } else if (which < 18) {
            g.wraps[which - 12] = in.u8();
        } else {
            g.count[which - 18] = in.u8();
        }
    }
    return g;
}

// /grid with a wrong length, a missing count or a wrong type sometimes.
void write_grid(hid_t file, const Grid& grid, uint8_t f2)
{
    const hid_t g = H5Gcreate2(file, "grid", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    const hsize_t n = (f2 & 1) ? 5 : 6;  // a wrong length sometimes
    attr(g, "first", H5T_NATIVE_FLOAT, grid.first, n);
    attr(g, "step", H5T_NATIVE_FLOAT, grid.step, 6);
    if (!(f2 & 2)) {
        attr(g, "count", H5T_NATIVE_UINT32, grid.count, 6);
    }
    attr(g, "wraps", (f2 & 4) ? H5T_NATIVE_FLOAT : H5T_NATIVE_UINT32, grid.wraps, 6);
    H5Gclose(g);
}

// /params: the paper's values, a fuzzed a, airspeed and horizon, gravity missing sometimes.
void write_params(hid_t file, Bytes& in, uint8_t f2)
{
    const hid_t g = H5Gcreate2(file, "params", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    const float a = (f2 & 8) ? in.f32() : 40.0f, b = 65.0f, beta = 0.05f;
    const double mean = (f2 & 16) ? static_cast<double>(in.f32()) : 18.0, sigma = 0.8, dt = 2.0, g0 = 9.81;
    const uint32_t k = in.u8(), np = 100;
    const uint64_t seed = 1, hash = 0x1234;
    attr(g, "a_m", H5T_NATIVE_FLOAT, &a, 0);
    attr(g, "b_m", H5T_NATIVE_FLOAT, &b, 0);
    attr(g, "beta_per_m", H5T_NATIVE_FLOAT, &beta, 0);
    attr(g, "airspeed_mean_mps", H5T_NATIVE_DOUBLE, &mean, 0);
    attr(g, "airspeed_sigma_mps", H5T_NATIVE_DOUBLE, &sigma, 0);
    attr(g, "step_s", H5T_NATIVE_DOUBLE, &dt, 0);
    if (!(f2 & 32)) {
        attr(g, "gravity_mps2", H5T_NATIVE_DOUBLE, &g0, 0);
    }
    attr(g, "horizon_k", H5T_NATIVE_UINT32, &k, 0);
    attr(g, "samples_np", H5T_NATIVE_UINT32, &np, 0);
    attr(g, "seed", H5T_NATIVE_UINT64, &seed, 0);
    attr(g, "config_hash", H5T_NATIVE_UINT64, &hash, 0);
    H5Gclose(g);
}

// /F0: shape from the grid (or off by one, or rank 5), values from the input.
void write_f0(hid_t file, Bytes& in, const uint32_t count[6], uint8_t f2)
{
    hsize_t dims[6];
    uint64_t n = 1;
    for (int i = 0; i < 6; ++i) {
        dims[i] = count[5 - i] > 0 && count[5 - i] <= 64 ? count[5 - i] : 1;
        n *= dims[i];
    }
    if (f2 & 64) {
        dims[0] += 1;
        n = n / (dims[0] - 1) * dims[0];
    }
    const int rank = (f2 & 128) ? 5 : 6;
    std::vector<int8_t> v(static_cast<size_t>(n));
    const uint8_t mode = in.u8();
    for (size_t i = 0; i < v.size(); ++i) {
        // Mostly legal values with runs; sometimes any byte.
        const uint8_t b = in.n ? in.p[i % in.n] : 0;
        v[i] = (mode & 1) ? static_cast<int8_t>(b) : static_cast<int8_t>(static_cast<int>((b >> (i % 3)) % 3) - 1);
        if (mode & 2) {  // keep the command on its axis, as a real policy does
            const uint64_t i4 = (i / (dims[5] * dims[4] * dims[3])) % dims[2];
            if ((i4 == 0 && v[i] < 0) || (i4 + 1 == dims[2] && v[i] > 0)) {
                v[i] = 0;
            }
        }
    }
    const hid_t s = H5Screate_simple(rank, dims, nullptr);
    const hid_t d = H5Dcreate2(file, "F0", H5T_STD_I8LE, s, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    H5Dwrite(d, H5T_NATIVE_INT8, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
    H5Dclose(d);
    H5Sclose(s);
}

// The policy.h5 the input describes, at path; false if it cannot be created.
bool write_policy_file(const std::string& path, Bytes& in)
{
    const hid_t file = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
    if (file < 0) {
        return false;
    }
    const uint8_t f1 = in.u8(), f2 = in.u8();
    write_root(file, in, f1);
    const Grid grid = make_grid(in, f1);
    if (!(f1 & 32)) {
        write_grid(file, grid, f2);
    }
    if (!(f1 & 64)) {
        write_params(file, in, f2);
    }
    if (!(f1 & 128)) {
        write_f0(file, in, grid.count, f2);
    }
    H5Fclose(file);
    return true;
}

// A policy read from the file must be rejected by the writer with flockgen::Error, or give a
// table that the runtime opens and that decodes every state to exactly the F0 value read; the
// same with codec 2, at a decision budget taken from the rest of the input.
void check_pack(const flockgen::PolicyF0& policy, Bytes& in)
{
    std::vector<uint8_t> table;
    try {
        table = flockgen::TableWriter().encode(policy.meta, policy.f0);
    } catch (const flockgen::Error&) {
        return;
    }
    flockgen::TableCodecOptions c2;
    c2.codec = FLOCK_TBL_CODEC_EDGE;
    c2.decision_budget = 1u + 4u * in.u8();
    std::vector<uint8_t> table2;
    try {
        table2 = flockgen::TableWriter(c2).encode(policy.meta, policy.f0);  // the grid is small: n1 <= 12
    } catch (const flockgen::Error&) {
        std::abort();
    }
    for (const std::vector<uint8_t>* b : {&table, &table2}) {
        flock_table_t t;
        if (flock_table_open(&t, b->data(), b->size()) != FLOCK_OK || t.n_states != policy.f0.size()) {
            std::abort();
        }
        for (uint32_t f = 0; f < t.n_states; ++f) {
            int8_t a = 9;
            if (flock_table_action(&t, f, &a) != FLOCK_OK || a != policy.f0[f]) {
                std::abort();
            }
        }
    }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size)
{
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    Bytes in{data, size};
    static const std::string path = "/tmp/fuzz_table_pack_" + std::to_string(getpid()) + ".h5";
    if (!write_policy_file(path, in)) {
        return 0;
    }
    flockgen::PolicyF0 policy;
    bool read_ok = true;
    try {
        policy = flockgen::read_policy_f0(path);
    } catch (const flockgen::Error&) {
        read_ok = false;
    }
    std::remove(path.c_str());
    if (read_ok) {
        check_pack(policy, in);
    }
    return 0;
}
