// The simulated robot's cameras (robot/sim), apart from the compositor's stages: the
// simulator links the robot side (assimp, OpenCV's image and video modules), which the
// compositor's benchmarks must not need (bench_data.hpp).
// Run: build/bench/panoview_bench_sim  (see docs/performance.md)
#include <benchmark/benchmark.h>

#include <array>
#include <cmath>

#include "panoview/gl/gl.hpp"
#include "panoview/io/camera_yaml.hpp"
#include "panoview/robot/stereo_depth.hpp"
#include "panoview/sim/scene_renderer.hpp"
#include "bandwidth.hpp"
#include "bench_data.hpp"

using namespace panoview;

namespace {

gl::HeadlessContext& context() {
    static gl::HeadlessContext* ctx = new gl::HeadlessContext();  // lives for the process
    return *ctx;
}

std::array<CameraModel, 2> icub_cameras() {
    const std::string assets = bench::asset_dir();
    return {io::load_camera_yaml(assets + "/robots/icub_left.yaml"), io::load_camera_yaml(assets + "/robots/icub_right.yaml")};
}

// One 640x480 eye of the built-in room (2x supersampled pinhole with depth, then the lens
// lookup) including the read-back the robot needs.
void BM_SimulatedEyeCamera(benchmark::State& st) {
    context();
    const std::array<CameraModel, 2> cams = icub_cameras();
    sim::SceneRenderer r(robot::builtin_room(robot::default_photo_dir()), cams, bench::shader_dir(), true);
    double yaw = 0;
    for (auto _ : st) benchmark::DoNotOptimize(r.render(0, {yaw = std::fmod(yaw + 1, 40), 5, 0}));
}
BENCHMARK(BM_SimulatedEyeCamera)->Unit(benchmark::kMillisecond)->UseRealTime();

// The same eye with its true range image (the scene's second output, the lens pass on it,
// the read-back and the 2x2 nearest range): --depth true's cost on the robot side.
void BM_SimulatedEyeCameraWithRange(benchmark::State& st) {
    context();
    const std::array<CameraModel, 2> cams = icub_cameras();
    sim::SceneRenderer r(robot::builtin_room(robot::default_photo_dir()), cams, bench::shader_dir(), true, 2, true);
    double yaw = 0;
    DepthImage d;
    for (auto _ : st) benchmark::DoNotOptimize(r.render(0, {yaw = std::fmod(yaw + 1, 40), 5, 0}, &d));
}
BENCHMARK(BM_SimulatedEyeCameraWithRange)->Unit(benchmark::kMillisecond)->UseRealTime();

// Depth per stereo pair on the robot side (--depth stereo): both half-resolution images
// rectified and matched both ways by OpenCV's SGBM, each eye's range image made.
void BM_StereoDepthPair(benchmark::State& st) {
    context();
    const std::array<CameraModel, 2> cams = icub_cameras();
    sim::SceneRenderer r(robot::builtin_room(robot::default_photo_dir()), cams, bench::shader_dir(), true);
    const Image left = r.render(0, {0, -10, 0}), right = r.render(1, {0, -10, 0});
    robot::StereoDepth stereo(cams);
    std::size_t known = 0;
    for (auto _ : st) {
        const auto d = stereo.compute(left, right);
        known = d[0].known() + d[1].known();
    }
    st.counters["matched"] = double(known) / (2.0 * 320 * 240);
}
BENCHMARK(BM_StereoDepthPair)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

int main(int argc, char** argv) {
    return bench::run_benchmarks(argc, argv, "panoview_bench_sim", [] {
        benchmark::AddCustomContext("gl_renderer", context().info().renderer);
        benchmark::AddCustomContext("gl_version", context().info().version);
    });
}
