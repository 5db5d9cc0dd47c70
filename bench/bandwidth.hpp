#pragma once
// The distance of each stage from the memory-bandwidth limit, made explicit: every
// benchmark reports the bytes its stage must at least read and write, the bandwidth that
// gives at the measured time, and that bandwidth as a fraction of this machine's copy
// bandwidth, measured in the same process (the whole suite shares one measurement).
#include <benchmark/benchmark.h>

#include <chrono>
#include <functional>

namespace panoview::bench {

/// memcpy bandwidth of this machine, read + write counted (bytes/s): the best of a few
/// copies of 256 MiB, measured on first use.
double copy_bandwidth();

/// The GL's own buffer-to-buffer copy bandwidth, read + write counted, where a benchmark
/// binary has a GL (bench_renderer measures it at start): on a GPU the limit its stages
/// are read against (of_gl_copy_bw), on llvmpipe a memcpy like copy_bandwidth(). 0: unset.
void set_gl_copy_bandwidth(double bytes_per_s);
double gl_copy_bandwidth();

/// A benchmark binary's main: Google Benchmark's flags, the copy bandwidth and whatever
/// `add_context` adds as context lines, then the run. A failure outside any benchmark (a GL
/// that cannot start) is a message naming `binary` and exit status 1, not an abort.
int run_benchmarks(int argc, char** argv, const char* binary, const std::function<void()>& add_context = {});

/// Wall time of a benchmark's loop, from construction to report().
class StageTimer {
public:
    StageTimer() : t0_(std::chrono::steady_clock::now()) {}
    /// Sets min_bytes (per iteration), min_GB/s and of_copy_bw (the fraction of
    /// copy_bandwidth()), and of_gl_copy_bw where gl_copy_bandwidth() is set, from the loop's wall time; seconds_override > 0 replaces it
    /// (benchmarks that time only part of each iteration).
    void report(benchmark::State& st, double min_bytes, double seconds_override = 0) const;

private:
    std::chrono::steady_clock::time_point t0_;
};

/// What a splice must at least move: read the eye frame (4 B per pixel as uploaded), read
/// and write colour (4 B) and stamp (8 B) per footprint texel.
inline double splice_min_bytes(double frame_pixels, double footprint_texels) {
    return frame_pixels * 4 + footprint_texels * 24;
}
/// What a stereo pass must at least move: write every output pixel (4 B) and read one
/// atlas texel per colour channel.
inline double stereo_min_bytes(double panel_pixels) { return panel_pixels * (4 + 3 * 4); }

}  // namespace panoview::bench
