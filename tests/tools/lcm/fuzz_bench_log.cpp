// fuzz_bench_log.cpp - libFuzzer target over `flock-bench analyze`'s parser of
// outside bytes: arbitrary log events (channel, payload) fed to LogAnalyzer,
// then the metrics computed. A bad log may make finish() throw its one-line
// std::runtime_error; anything else (a crash, a sanitizer report, another
// exception) is a bug.
//
// Input: records [channel length:1][data length:2][channel][data].
// Built as a libFuzzer target by scripts/fuzz.sh (tests/fuzz/CMakeLists.txt)
// and, without libFuzzer, as fuzz_bench_log_replay: it runs the files and
// directories on its command line, each plus 500 deterministic mutations,
// and with --from-log LOG OUT turns an LCM log into a seed input.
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
    size_t pos = 0;
    while (pos + 3 <= size) {
        const size_t clen = data[pos];
        size_t dlen = static_cast<size_t>(data[pos + 1]) | (static_cast<size_t>(data[pos + 2]) << 8);
        pos += 3;
        if (clen > size - pos) break;
        const std::string ch(reinterpret_cast<const char*>(data + pos), clen);
        pos += clen;
        if (dlen > size - pos) dlen = size - pos;
        an.add(ch, data + pos, dlen);
        pos += dlen;
    }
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
#include <lcm/eventlog.h>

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
    if (argc == 4 && std::strcmp(argv[1], "--from-log") == 0) {
        lcm_eventlog_t* log = lcm_eventlog_create(argv[2], "r");
        if (!log) {
            std::fprintf(stderr, "fuzz_bench_log_replay: cannot read %s\n", argv[2]);
            return 1;
        }
        std::vector<uint8_t> out;
        for (lcm_eventlog_event_t* ev; (ev = lcm_eventlog_read_next_event(log)) != nullptr;) {
            if (ev->channellen < 256 && ev->datalen < 65536) {
                out.push_back(static_cast<uint8_t>(ev->channellen));
                out.push_back(static_cast<uint8_t>(ev->datalen & 0xff));
                out.push_back(static_cast<uint8_t>(ev->datalen >> 8));
                out.insert(out.end(), ev->channel, ev->channel + ev->channellen);
                const uint8_t* d = static_cast<const uint8_t*>(ev->data);
                out.insert(out.end(), d, d + ev->datalen);
            }
            lcm_eventlog_free_event(ev);
        }
        lcm_eventlog_destroy(log);
        FILE* fp = std::fopen(argv[3], "wb");
        if (!fp || std::fwrite(out.data(), 1, out.size(), fp) != out.size()) return 1;
        std::fclose(fp);
        return 0;
    }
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
