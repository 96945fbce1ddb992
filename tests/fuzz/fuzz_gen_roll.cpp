// libFuzzer target: flockgen's roll-data reader (read_roll_data) on real HDF5
// files built from the input: which datasets exist, their rank, shape, type,
// the dt_s / format attributes, and every value (NaN, inf, huge) come from
// the fuzzer's bytes. The HDF5 library's own binary parser is not the target
// (a third-party library); the reader's checks of everything it gets are.
// Any file must be rejected with flockgen::Error or give data that validates.
#include <hdf5.h>
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "flockgen/error.hpp"
#include "flockgen/roll_data.hpp"

namespace {

struct Bytes {
    const uint8_t* p;
    size_t n;
    uint8_t u8() { return n ? (--n, *p++) : 0; }
    double f64()
    {
        double v = 0;
        if (n >= 8) {
            std::memcpy(&v, p, 8);
            p += 8;
            n -= 8;
        }
        return v;
    }
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size)
{
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    Bytes in{data, size};
    static const std::string path = "/tmp/fuzz_gen_roll_" + std::to_string(getpid()) + ".h5";
    const hid_t file = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
    if (file < 0) return 0;
    const uint8_t flags = in.u8();
    if (flags & 1) {  // dt_s: a normal value or raw fuzz bits
        const double dt = (flags & 2) ? in.f64() : 0.05 * (1 + (in.u8() % 3));
        const hid_t s = H5Screate(H5S_SCALAR);
        const hid_t a = H5Acreate2(file, "dt_s", (flags & 4) ? H5T_NATIVE_INT : H5T_NATIVE_DOUBLE, s, H5P_DEFAULT,
                                   H5P_DEFAULT);
        const int idt = static_cast<int>(std::isfinite(dt) && std::fabs(dt) < 1e9 ? dt : 0);
        H5Awrite(a, (flags & 4) ? H5T_NATIVE_INT : H5T_NATIVE_DOUBLE, (flags & 4) ? static_cast<const void*>(&idt)
                                                                               : static_cast<const void*>(&dt));
        H5Aclose(a);
        H5Sclose(s);
    }
    if (flags & 8) {  // a format attribute, right or wrong
        const hid_t t = H5Tcopy(H5T_C_S1);
        const char* v = (flags & 16) ? "flock-roll" : "flock-rol!";
        H5Tset_size(t, std::strlen(v) + 1);
        const hid_t s = H5Screate(H5S_SCALAR);
        const hid_t a = H5Acreate2(file, "format", t, s, H5P_DEFAULT, H5P_DEFAULT);
        H5Awrite(a, t, v);
        H5Aclose(a);
        H5Sclose(s);
        H5Tclose(t);
    }
    const char* names[3] = {"decrease", "hold", "increase"};
    for (int f = 0; f < 3; ++f) {
        const uint8_t d = in.u8();
        if (d & 1) continue;  // missing
        const int rank = 1 + (d >> 1) % 3;
        hsize_t dims[3] = {1u + in.u8() % 4u, (d & 32) ? 41u : 1u + in.u8() % 50u, 2};
        size_t count = 1;
        for (int r = 0; r < rank; ++r) count *= dims[r];
        std::vector<double> v(count);
        for (size_t i = 0; i < count; ++i) {
            const uint8_t k = in.u8();
            v[i] = k < 200 ? (k - 100) * 0.004 : (k < 250 ? in.f64() : (k & 1 ? NAN : INFINITY));
        }
        const hid_t type = (d & 64) ? H5T_NATIVE_INT : ((d & 128) ? H5T_NATIVE_FLOAT : H5T_NATIVE_DOUBLE);
        const hid_t s = H5Screate_simple(rank, dims, nullptr);
        const hid_t ds = H5Dcreate2(file, names[f], type, s, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
        H5Dwrite(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
        H5Dclose(ds);
        H5Sclose(s);
    }
    H5Fclose(file);
    try {
        const flockgen::RollData r = flockgen::read_roll_data(path, 2.0);
        r.validate(2.0, "fuzz");  // accepted data must satisfy the documented invariants
        for (int f = 0; f < 3; ++f)
            for (double x : r.values(static_cast<flockgen::Family>(f)))
                if (!std::isfinite(x)) std::abort();
    } catch (const flockgen::Error&) {
    }
    return 0;
}
