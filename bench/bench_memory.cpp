// The compositor's memory: resident set and GL storage at each atlas size, and over a long
// run. Each measurement runs in a fresh child process (this binary re-run with --child),
// so what one size freed cannot hide in the next one's resident set.
// Run: build/bench/panoview_bench_memory [--frames N]   (see docs/performance.md)
#include <spawn.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "panoview/core/error.hpp"
#include "panoview/gl/gl.hpp"
#include "panoview/gl/shader_compiler.hpp"
#include "panoview/io/camera_yaml.hpp"
#include "panoview/io/hmd_profile_json.hpp"
#include "panoview/io/process_memory.hpp"
#include "panoview/renderer/panorama_renderer.hpp"
#include "bench_data.hpp"

extern char** environ;
using namespace panoview;

namespace {

const std::string kAssets = bench::asset_dir();

double mib(double bytes) { return bytes / (1024.0 * 1024.0); }
double rss_mib() {
    const auto m = io::process_memory();
    return m ? mib(double(m->resident_bytes)) : -1;
}

// One child: a DK2 compositor with an atlas of the given width, filled with the demo
// frames, then `frames` display frames with a new stereo pair every second one.
int child(int atlas_w, int frames) {
    gl::HeadlessContext ctx;
    const std::vector<StampedFrame> demo = bench::demo_frames();
    const double rss_context = rss_mib();
    renderer::RendererConfig cfg;
    cfg.atlas = {atlas_w, atlas_w / 2};
    cfg.shader_dir = bench::shader_dir();
    if (const char* b = std::getenv("PANOVIEW_SHADER_BACKEND")) cfg.shader_backend = renderer::parse_shader_backend(b);
    renderer::PanoramaRenderer r(cfg, {io::load_camera_yaml(kAssets + "/demo/left.yaml"), io::load_camera_yaml(kAssets + "/demo/right.yaml")},
                                 io::load_hmd_profile(kAssets + "/hmd/dk2.json"));
    for (const auto& f : demo) r.splice(f);
    renderer::ViewParams v;
    // Every program the loop uses, built before measuring: the shader compiler's and the
    // JIT's memory is a one-off, not growth.
    for (auto o : {renderer::kOverlayNone, renderer::kOverlayAgeTint}) {
        v.overlays = o;
        r.render(v);
    }
    double rss_warm = 0, gl_warm = 0;
    TimeNs t = 10'000'000'000;
    const int warm_at = std::min(frames, 100);
    for (int i = 0; i <= frames; ++i) {
        t += 13'333'333;
        if (i % 2 == 0)
            for (int e = 0; e < 2; ++e) {
                StampedFrame f = demo[(i + e) % demo.size()];
                f.stamp.capture_time_ns = t;
                r.splice(f);
            }
        v.hmd = {40 * std::sin(i * 0.01), 10 * std::sin(i * 0.023), 0};
        v.display_time_ns = t;
        v.overlays = (i / 100) % 2 ? renderer::kOverlayAgeTint : renderer::kOverlayNone;
        r.render(v);
        if (i % 3 == 0) r.start_output_readback(std::uint64_t(i));  // as the view recorder does
        while (r.poll_output_readback()) {
        }
        gl::flush();
        if (i == warm_at) {
            gl::finish();
            rss_warm = rss_mib();
            gl_warm = mib(double(gl::allocated_bytes()));
        }
    }
    gl::finish();
    r.drain_output_readbacks();
    const auto gpu = gl::gpu_memory_info();
    std::printf("| %dx%d | %d | %.0f | %.0f | %.0f | %+.1f | %+.2f | %s |\n", atlas_w, atlas_w / 2, frames,
                rss_warm - rss_context, gl_warm, rss_mib(), rss_mib() - rss_warm,
                mib(double(gl::allocated_bytes())) - gl_warm,
                gpu ? (std::to_string(gpu->available_kb / 1024) + " MiB free (" + gpu->source + ")").c_str()
                    : "no query (system memory)");
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    try {
        int frames = 300;
        for (int i = 1; i + 1 < argc; ++i)
            if (std::strcmp(argv[i], "--frames") == 0) frames = std::max(1, std::atoi(argv[i + 1]));
        if (argc >= 4 && std::strcmp(argv[1], "--child") == 0) return child(std::atoi(argv[2]), std::atoi(argv[3]));
        {
            gl::HeadlessContext ctx;
            std::printf("GL: %s, %s\n", ctx.info().renderer.c_str(), ctx.info().version.c_str());
        }
        std::printf("| atlas per eye | frames | resident set added, MiB | GL storage, MiB | resident at end, MiB | "
                    "resident growth after frame 100, MiB | GL growth, MiB | GPU memory |\n|---|---|---|---|---|---|---|---|\n");
        std::fflush(stdout);
        for (int w : {2048, 4096, 8192}) {
            const std::string aw = std::to_string(w), nf = std::to_string(frames);
            std::vector<char*> args{argv[0], const_cast<char*>("--child"), const_cast<char*>(aw.c_str()),
                                    const_cast<char*>(nf.c_str()), nullptr};
            pid_t pid = 0;
            if (posix_spawn(&pid, "/proc/self/exe", nullptr, nullptr, args.data(), environ) != 0)
                throw Error("bench memory", "cannot start a child process");
            int status = 0;
            waitpid(pid, &status, 0);
            if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
                std::printf("| %dx%d | failed (status %d) |\n", w, w / 2, status);
            std::fflush(stdout);
        }
        return 0;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "%s\n", e.what());
        return 1;
    }
}
