// Renderer stages at the default sizes: upload of one 640x480 frame, splice of one frame,
// the stereo pass at DK2 resolution, and one whole compositor frame. Each iteration ends
// with glFinish so the GPU work is inside the measured time (the display loop itself
// never waits like this). Run: build/bench/panoview_bench  (see docs/performance.md)
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <cstdlib>
#include <memory>

#include "panoview/gl/gl.hpp"
#include "panoview/io/camera_yaml.hpp"
#include "panoview/io/frame_index.hpp"
#include "panoview/io/hmd_profile_json.hpp"
#include "panoview/io/image_io.hpp"
#include "panoview/renderer/panorama_renderer.hpp"
#include "panoview/sim/scene_renderer.hpp"

using namespace panoview;

namespace {

const std::string kAssets = PANOVIEW_BENCH_ASSET_DIR;

gl::HeadlessContext& context() {
    static gl::HeadlessContext* ctx = new gl::HeadlessContext();  // lives for the process
    return *ctx;
}

struct Setup {
    std::array<CameraModel, 2> cams{io::load_camera_yaml(kAssets + "/demo/left.yaml"),
                                    io::load_camera_yaml(kAssets + "/demo/right.yaml")};
    std::vector<StampedFrame> frames;
    std::unique_ptr<renderer::PanoramaRenderer> r;

    explicit Setup(const std::string& hmd = "dk2", AtlasSize atlas = {4096, 2048}) {
        context();
        renderer::RendererConfig cfg;
        cfg.atlas = atlas;
        cfg.shader_dir = PANOVIEW_BENCH_SHADER_DIR;
        if (const char* b = std::getenv("PANOVIEW_SHADER_BACKEND")) cfg.shader_backend = gl::parse_backend(b);
        r = std::make_unique<renderer::PanoramaRenderer>(cfg, cams, io::load_hmd_profile(kAssets + "/hmd/" + hmd + ".json"));
        for (const auto& rec : io::read_frame_index(kAssets + "/demo/index.csv")) {
            StampedFrame f;
            f.stamp = rec.stamp;
            f.image = std::make_shared<Image>(io::read_image(rec.image));
            frames.push_back(f);
        }
    }
};

void BM_Upload640x480(benchmark::State& st) {
    context();
    Image img(640, 480, PixelFormat::Bgr8);
    for (size_t i = 0; i < img.pixels.size(); ++i) img.pixels[i] = std::uint8_t(i * 31);
    gl::Buffer pbo(640 * 480 * 4, gl::Buffer::Usage::PersistentWrite);
    gl::Texture2D tex(640, 480, gl::TexFormat::Rgba8);
    for (auto _ : st) {
        std::memcpy(pbo.mapped(), img.pixels.data(), img.pixels.size());
        tex.upload_from(pbo, 0, img.format, 640, 480);
        gl::finish();
    }
    st.SetBytesProcessed(st.iterations() * int64_t(img.pixels.size()));
}
BENCHMARK(BM_Upload640x480)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_SpliceOneFrame(benchmark::State& st) {
    Setup s;
    size_t i = 0;
    TimeNs t = 10'000'000'000;
    for (auto _ : st) {
        StampedFrame f = s.frames[i++ % s.frames.size()];
        f.stamp.capture_time_ns = t += 1'000'000;  // always newest: every texel is written
        s.r->splice(f);
        gl::finish();
    }
    st.counters["texels/frame"] = double(s.r->stats().texels_dispatched) / double(s.r->stats().frames_spliced);
}
BENCHMARK(BM_SpliceOneFrame)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_StereoPassDk2(benchmark::State& st) {
    Setup s;
    for (const auto& f : s.frames) s.r->splice(f);
    renderer::ViewParams v;
    double yaw = 0;
    for (auto _ : st) {
        v.hmd = {yaw = std::fmod(yaw + 1.0, 40.0), 5, 0};
        s.r->render(v);
        gl::finish();
    }
    st.counters["pixels"] = 1920 * 1080;
}
BENCHMARK(BM_StereoPassDk2)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_StereoPassDk2Direct(benchmark::State& st) {
    Setup s;
    for (const auto& f : s.frames) s.r->splice(f);
    renderer::ViewParams v;
    v.mode = renderer::ViewMode::Direct;
    for (auto _ : st) {
        s.r->render(v);
        gl::finish();
    }
}
BENCHMARK(BM_StereoPassDk2Direct)->Unit(benchmark::kMillisecond)->UseRealTime();

// One display frame in which a new stereo pair arrived (the busier case at 30 fps
// frames / 75 Hz display): splice both eyes, then the stereo pass, then finish.
void BM_CompositorFrameDk2(benchmark::State& st) {
    Setup s;
    for (const auto& f : s.frames) s.r->splice(f);
    renderer::ViewParams v;
    size_t i = 0;
    TimeNs t = 10'000'000'000;
    for (auto _ : st) {
        t += 33'000'000;
        for (int e = 0; e < 2; ++e) {
            StampedFrame f = s.frames[(2 * i + e) % s.frames.size()];
            f.stamp.capture_time_ns = t;
            s.r->splice(f);
        }
        ++i;
        v.hmd = {double(i % 40), 5, 0};
        v.display_time_ns = t;
        s.r->render(v);
        gl::finish();
    }
}
BENCHMARK(BM_CompositorFrameDk2)->Unit(benchmark::kMillisecond)->UseRealTime();

// The simulated robot's camera: one 640x480 eye of the built-in room (2x supersampled
// pinhole with depth, then the lens lookup) including the read-back the robot needs.
void BM_SimulatedEyeCamera(benchmark::State& st) {
    context();
    const std::array<CameraModel, 2> cams{io::load_camera_yaml(kAssets + "/robots/icub_left.yaml"),
                                          io::load_camera_yaml(kAssets + "/robots/icub_right.yaml")};
    sim::SceneRenderer r(robot::builtin_room(robot::default_photo_dir()), cams, PANOVIEW_BENCH_SHADER_DIR, true);
    double yaw = 0;
    for (auto _ : st) benchmark::DoNotOptimize(r.render(0, {yaw = std::fmod(yaw + 1, 40), 5, 0}));
}
BENCHMARK(BM_SimulatedEyeCamera)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

int main(int argc, char** argv) {
    benchmark::Initialize(&argc, argv);
    benchmark::AddCustomContext("gl_renderer", context().info().renderer);
    benchmark::AddCustomContext("gl_version", context().info().version);
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
    return 0;
}
