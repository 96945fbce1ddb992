// rng.hpp - reproducible random numbers.
//
// std::normal_distribution and friends are implementation-defined, so the
// generator uses std::mt19937_64 (fully specified by the standard) with its
// own transforms: uniform01() takes the top 53 bits, index() rejects to stay
// unbiased, normal() is the Marsaglia polar method. Same seed, same numbers,
// on every platform with IEEE doubles and a correctly rounded sqrt/log pair
// (glibc's log is what the project's reproducibility claims are tested on).
#pragma once

#include <cmath>
#include <cstdint>
#include <random>

namespace flockgen {

class Rng {
public:
    explicit Rng(uint64_t seed) : engine_(seed) {}

    /// Uniform on [0, 1), 53 random bits.
    double uniform01() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }

    /// Uniform integer in [0, n), n >= 1, without modulo bias.
    uint64_t index(uint64_t n)
    {
        const uint64_t limit = UINT64_MAX - UINT64_MAX % n;
        uint64_t x;
        do {
            x = engine_();
        } while (x >= limit);
        return x % n;
    }

    /// Standard normal N(0, 1) (Marsaglia polar method; caches the second value).
    double normal()
    {
        if (have_spare_) {
            have_spare_ = false;
            return spare_;
        }
        double u, v, s;
        do {
            u = 2.0 * uniform01() - 1.0;
            v = 2.0 * uniform01() - 1.0;
            s = u * u + v * v;
        } while (s >= 1.0 || s == 0.0);
        const double f = std::sqrt(-2.0 * std::log(s) / s);
        spare_ = v * f;
        have_spare_ = true;
        return u * f;
    }

private:
    std::mt19937_64 engine_;
    double spare_ = 0.0;
    bool have_spare_ = false;
};

}  // namespace flockgen
