#include "bandwidth.hpp"

#include <algorithm>
#include <cstdio>
#include <exception>
#include <string>
#include <cstdint>
#include <cstring>
#include <vector>

namespace panoview::bench {

double copy_bandwidth() {
    static const double bw = [] {
        std::vector<std::uint8_t> a(256u << 20, 1), b(256u << 20);
        std::memcpy(b.data(), a.data(), a.size());  // fault every page in first
        double best = 1e30;
        for (int i = 0; i < 5; ++i) {
            const auto t0 = std::chrono::steady_clock::now();
            std::memcpy(b.data(), a.data(), a.size());
            benchmark::DoNotOptimize(b.data());
            best = std::min(best, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
        }
        return 2.0 * double(a.size()) / best;
    }();
    return bw;
}

namespace {
double g_gl_copy_bw = 0;
}
void set_gl_copy_bandwidth(double bytes_per_s) { g_gl_copy_bw = bytes_per_s; }
double gl_copy_bandwidth() { return g_gl_copy_bw; }

int run_benchmarks(int argc, char** argv, const char* binary, const std::function<void()>& add_context) {
    try {
        benchmark::Initialize(&argc, argv);
        benchmark::AddCustomContext("copy_bandwidth_GB/s", std::to_string(copy_bandwidth() * 1e-9));
        if (add_context) add_context();
        benchmark::RunSpecifiedBenchmarks();
        benchmark::Shutdown();
        return 0;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "%s: %s\n", binary, e.what());
        return 1;
    }
}

void StageTimer::report(benchmark::State& st, double min_bytes, double seconds_override) const {
    const double seconds = seconds_override > 0
                               ? seconds_override
                               : std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
    const double rate = st.iterations() > 0 && seconds > 0 ? min_bytes * double(st.iterations()) / seconds : 0;
    st.counters["min_bytes"] = min_bytes;
    st.counters["min_GB/s"] = rate * 1e-9;
    st.counters["of_copy_bw"] = rate / copy_bandwidth();
    if (g_gl_copy_bw > 0) st.counters["of_gl_copy_bw"] = rate / g_gl_copy_bw;
}

}  // namespace panoview::bench
