// table_h5_roundtrip POLICY_H5 TABLE: checks that the policy table decodes, for every state,
// to exactly the action stored in /F0 of policy.h5, and that its header carries the file's
// grid and parameters. F0 is read here with the HDF5 C API directly (not through the table
// writer's reader), so a reader bug on either side shows up. Exit 0 = equal, 1 = mismatch.
#include <hdf5.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <vector>

#include "flock/table.h"

namespace {

int fail(const char* what)
{
    std::fprintf(stderr, "table_h5_roundtrip: %s\n", what);
    return 1;
}

template <typename T>
bool read_attr(hid_t obj, const char* name, hid_t type, T* out)
{
    const hid_t a = H5Aopen(obj, name, H5P_DEFAULT);
    if (a < 0) {
        return false;
    }
    const bool ok = H5Aread(a, type, out) >= 0;
    H5Aclose(a);
    return ok;
}

}  // namespace

int main(int argc, char** argv)
{
    if (argc != 3 && argc != 4) {
        std::fprintf(stderr, "usage: table_h5_roundtrip POLICY_H5 TABLE [CODEC]\n");
        return 2;
    }
    std::ifstream tf(argv[2], std::ios::binary);
    const std::vector<char> bytes((std::istreambuf_iterator<char>(tf)), std::istreambuf_iterator<char>());
    flock_table_t table;
    const int st = flock_table_open(&table, bytes.data(), bytes.size());
    if (st != FLOCK_OK) {
        std::fprintf(stderr, "table_h5_roundtrip: %s: %s\n", argv[2], flock_strerror(st));
        return 1;
    }
    if (argc == 4 && table.codec != std::strtoul(argv[3], nullptr, 10)) {
        std::fprintf(stderr, "table_h5_roundtrip: %s: codec %u, expected %s\n", argv[2], table.codec, argv[3]);
        return 1;
    }

    const hid_t file = H5Fopen(argv[1], H5F_ACC_RDONLY, H5P_DEFAULT);
    if (file < 0) {
        return fail("cannot open the HDF5 file");
    }
    const hid_t grid = H5Gopen2(file, "grid", H5P_DEFAULT);
    const hid_t params = H5Gopen2(file, "params", H5P_DEFAULT);
    float first[6], step[6], a_m, b_m, beta;
    uint32_t count[6], wraps[6], k, np;
    uint64_t seed, hash;
    if (grid < 0 || params < 0 || !read_attr(grid, "first", H5T_NATIVE_FLOAT, first) ||
        !read_attr(grid, "step", H5T_NATIVE_FLOAT, step) || !read_attr(grid, "count", H5T_NATIVE_UINT32, count) ||
        !read_attr(grid, "wraps", H5T_NATIVE_UINT32, wraps) || !read_attr(params, "a_m", H5T_NATIVE_FLOAT, &a_m) ||
        !read_attr(params, "b_m", H5T_NATIVE_FLOAT, &b_m) ||
        !read_attr(params, "beta_per_m", H5T_NATIVE_FLOAT, &beta) ||
        !read_attr(params, "horizon_k", H5T_NATIVE_UINT32, &k) ||
        !read_attr(params, "samples_np", H5T_NATIVE_UINT32, &np) ||
        !read_attr(params, "seed", H5T_NATIVE_UINT64, &seed) ||
        !read_attr(params, "config_hash", H5T_NATIVE_UINT64, &hash)) {
        return fail("cannot read /grid or /params attributes");
    }
    for (int i = 0; i < 6; ++i) {
        const flock_axis_t& ax = table.grid.axis[i];
        if (ax.first != first[i] || ax.step != step[i] || ax.count != count[i] || ax.wraps != wraps[i]) {
            std::fprintf(stderr, "table_h5_roundtrip: axis %d differs\n", i + 1);
            return 1;
        }
    }
    if (table.cost.a_m != a_m || table.cost.b_m != b_m || table.cost.beta_per_m != beta || table.horizon_k != k ||
        table.samples_np != np || table.seed != seed || table.config_hash != hash) {
        return fail("cost/model parameters, seed or config hash differ");
    }

    const hid_t d = H5Dopen2(file, "F0", H5P_DEFAULT);
    if (d < 0) {
        return fail("no /F0");
    }
    std::vector<int8_t> f0(table.n_states);
    const hid_t space = H5Dget_space(d);
    if (H5Sget_simple_extent_npoints(space) != static_cast<hssize_t>(table.n_states) ||
        H5Dread(d, H5T_NATIVE_INT8, H5S_ALL, H5S_ALL, H5P_DEFAULT, f0.data()) < 0) {
        return fail("/F0 has the wrong size or cannot be read");
    }
    H5Sclose(space);
    H5Dclose(d);
    H5Gclose(grid);
    H5Gclose(params);
    H5Fclose(file);

    uint64_t counts[3] = {0, 0, 0};
    for (uint32_t f = 0; f < table.n_states; ++f) {
        int8_t a = 9;
        if (flock_table_action(&table, f, &a) != FLOCK_OK || a != f0[f]) {
            std::fprintf(stderr, "table_h5_roundtrip: state %u: table %d, F0 %d\n", f, a, f0[f]);
            return 1;
        }
        ++counts[a + 1];
    }
    std::printf("table_h5_roundtrip: all %u states equal (-1: %llu, 0: %llu, +1: %llu); table %zu bytes\n",
                table.n_states, static_cast<unsigned long long>(counts[0]),
                static_cast<unsigned long long>(counts[1]), static_cast<unsigned long long>(counts[2]),
                bytes.size());
    return 0;
}
