// fuzz_bench_log.cpp - libFuzzer target over `flock-bench analyze`'s parsers of
// outside bytes: an arbitrary file as an LCM event log (walk_lcm_log), its events
// fed to LogAnalyzer, then the metrics computed. A bad log may make finish() throw
// its one-line std::runtime_error; anything else (a crash, a sanitizer report,
// another exception) is a bug.
//
// Input: the bytes of a log file; the seeds are real bench logs (run-20s-slots.lcmlog: two
// followers with their own slot tables, so FLOCK_BENCH_FLOCK and the slot metrics are reached).
// Built as a libFuzzer target by scripts/fuzz.sh (tests/fuzz/CMakeLists.txt)
// and, without libFuzzer, as fuzz_bench_log_replay: it runs the files and
// directories on its command line, each plus 500 deterministic mutations.
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

#include "analysis.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size)
{
    flockbench::LogAnalyzer an;
    const size_t skipped = flockbench::walk_lcm_log(
        data, size, [&](const std::string& ch, const void* d, size_t n) { an.add(ch, d, n); });
    if (skipped > size) __builtin_trap();
    an.set_skipped(static_cast<int64_t>(skipped));
    try {
        const flockbench::RunMetrics m = an.finish();
        (void)flockbench::format_metrics(m);
    } catch (const std::runtime_error&) {
        // a log without a run: reported to the user, not a bug
    }
    return 0;
}

#ifdef FLOCK_FUZZ_REPLAY
#include <dirent.h>

static bool read_file(const std::string& path, std::vector<uint8_t>& out)
{
    FILE* fp = std::fopen(path.c_str(), "rb");
    if (!fp) return false;
    uint8_t buf[65536];
    size_t n;
    out.clear();
    while ((n = std::fread(buf, 1, sizeof buf, fp)) > 0) out.insert(out.end(), buf, buf + n);
    std::fclose(fp);
    return true;
}

static void run_with_mutations(const std::vector<uint8_t>& in)
{
    LLVMFuzzerTestOneInput(in.data(), in.size());
    uint32_t x = 2463534242u;
    for (int m = 0; m < 500 && !in.empty(); ++m) {
        std::vector<uint8_t> mut = in;
        for (int j = 0; j < 1 + m % 16; ++j) {
            x ^= x << 13;
            x ^= x >> 17;
            x ^= x << 5;
            mut[x % mut.size()] = static_cast<uint8_t>(x >> 24);
        }
        if (m % 5 == 0) mut.resize(mut.size() - (x >> 3) % (mut.size() / 2 + 1));
        LLVMFuzzerTestOneInput(mut.data(), mut.size());
    }
}

int main(int argc, char** argv)
{
    int files = 0;
    for (int i = 1; i < argc; ++i) {
        std::vector<std::string> paths;
        if (DIR* d = opendir(argv[i])) {
            while (dirent* e = readdir(d)) {
                if (e->d_name[0] != '.') paths.push_back(std::string(argv[i]) + "/" + e->d_name);
            }
            closedir(d);
        } else {
            paths.push_back(argv[i]);
        }
        for (const auto& p : paths) {
            std::vector<uint8_t> in;
            if (!read_file(p, in)) {
                std::fprintf(stderr, "fuzz_bench_log_replay: cannot read %s\n", p.c_str());
                return 1;
            }
            run_with_mutations(in);
            files++;
        }
    }
    std::printf("fuzz_bench_log_replay: %d inputs, each with 500 mutations\n", files);
    return files > 0 ? 0 : 1;
}
#endif
