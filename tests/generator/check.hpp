// check.hpp - minimal test harness for the generator's C++ tests.
// CHECK(cond, ...) prints what failed (printf-style detail) and counts it;
// main returns the count, so ctest sees a non-zero exit on any failure.
#pragma once

#include <cstdio>

namespace flockgen_test {
inline int& failures()
{
    static int n = 0;
    return n;
}
}  // namespace flockgen_test

#define CHECK(cond, ...)                                                               \
    do {                                                                               \
        if (!(cond)) {                                                                 \
            std::fprintf(stderr, "%s:%d: CHECK(%s) failed: ", __FILE__, __LINE__, #cond); \
            std::fprintf(stderr, __VA_ARGS__);                                         \
            std::fputc('\n', stderr);                                                  \
            ++flockgen_test::failures();                                               \
        }                                                                              \
    } while (0)

#define RUN(test)                                         \
    do {                                                  \
        const int before = flockgen_test::failures();     \
        test();                                           \
        std::printf("%-40s %s\n", #test,                  \
                    flockgen_test::failures() == before ? "ok" : "FAILED"); \
    } while (0)
