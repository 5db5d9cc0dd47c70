// The simulated iCub's cameras: geometry proven against the camera model, stereo depth
// from disparity, stamps, and a round trip through the renderer.
#include <gtest/gtest.h>

#include "gl_fixture.hpp"
#include "image_compare.hpp"
#include "panoview/core/panorama_geometry.hpp"
#include "panoview/io/image_io.hpp"
#include "panoview/core/error.hpp"
#include "panoview/eval/measures.hpp"
#include "panoview/gl/shader_compiler.hpp"
#include "panoview/sim/scene_renderer.hpp"
#include "panoview/sim/simulated_robot.hpp"
#include "bindings.inc.glsl"

#include <fstream>
#include <thread>

using namespace panoview;
using test::GlTest;

namespace {

constexpr TimeNs kMs = 1'000'000;

// A scene with one bright square marker (side `size` m, centred at `p`, facing the robot)
// in front of a black wall far away.
robot::Scene marker_scene(const Vec3& p, double size) {
    robot::Scene s;
    Image black(4, 4, PixelFormat::Bgr8), white(4, 4, PixelFormat::Bgr8);
    std::fill(white.pixels.begin(), white.pixels.end(), 255);
    const int tb = s.add_texture(black), tw = s.add_texture(white);
    s.add_quad({20, 20, 20}, {0, -40, 0}, {0, 0, -40}, tb);
    s.add_quad(p + Vec3(0, size / 2, size / 2), {0, -size, 0}, {0, 0, -size}, tw);
    return s;
}

sim::SimConfig sim_config(bool distortion) {
    sim::SimConfig c;
    c.cameras = {test::icub_camera(0, distortion), test::icub_camera(1, distortion)};
    c.distort = distortion;
    c.guard.watchdog_ns = 100'000 * kMs;
    return c;
}

}  // namespace

class Sim : public GlTest {};

TEST_F(Sim, MarkerAppearsWhereTheCameraModelPredicts) {
    double worst = 0;
    for (bool distortion : {false, true}) {
        const Vec3 marker(2.5, 0.3, 0.2);
        sim::SceneRenderer r(marker_scene(marker, 0.02), {test::icub_camera(0, distortion), test::icub_camera(1, distortion)},
                             PANOVIEW_TEST_SHADER_DIR, distortion);
        for (const YprDeg head : {YprDeg{0, 0, 0}, YprDeg{10, 5, 3}, YprDeg{-8, -4, -6}}) {
            for (int e = 0; e < 2; ++e) {
                const CameraModel cam = test::icub_camera(e, distortion);
                const Image img = r.render(e, head);
                const PlacedCamera pc = place_camera(cam, head);
                const Vec3 centre = rotation_from_ypr(head) * cam.extrinsics.t_head_eye_m;
                const auto expect = project_point(cam.intrinsics, pc.R_world_cam.transpose() * (marker - centre));
                ASSERT_TRUE(expect);
                const auto got = test::centroid(img, 1, 20, int(expect->x()) - 15, int(expect->y()) - 15,
                                                int(expect->x()) + 16, int(expect->y()) + 16);
                ASSERT_TRUE(got) << "no marker near " << expect->transpose();
                EXPECT_LT((*got - *expect).norm(), 0.5) << "eye " << e << " distortion " << distortion << " got "
                                                        << got->transpose() << " expected " << expect->transpose();
                worst = std::max(worst, (*got - *expect).norm());
            }
        }
    }
    RecordProperty("worst_px", std::to_string(worst));
}

// Z = f * B / d for a marker straight ahead at known depths (camera-frame depth).
TEST_F(Sim, DisparityGivesDepthWithinTwoPercent) {
    for (double depth : {0.5, 1.0, 2.0, 4.0}) {
        const CameraModel l = test::icub_camera(0, false), rc = test::icub_camera(1, false);
        const Vec3 marker(l.extrinsics.t_head_eye_m.x() + depth, 0.0, l.extrinsics.t_head_eye_m.z());
        sim::SceneRenderer r(marker_scene(marker, 0.004 * depth + 0.004), {l, rc}, PANOVIEW_TEST_SHADER_DIR, false);
        const auto cl = test::centroid(r.render(0, {0, 0, 0}), 1, 20);
        const auto cr = test::centroid(r.render(1, {0, 0, 0}), 1, 20);
        ASSERT_TRUE(cl && cr);
        const double d = cl->x() - cr->x();
        const double baseline = (l.extrinsics.t_head_eye_m - rc.extrinsics.t_head_eye_m).norm();
        const double z = l.intrinsics.fx * baseline / d;
        EXPECT_NEAR(z, depth, 0.02 * depth) << "disparity " << d << " px";
    }
}

TEST_F(Sim, StampsAreMonotonicAndSharedByBothEyes) {
    auto cfg = sim_config(true);
    cfg.encoders.rate_hz = 100;
    sim::SimulatedRobot robot(cfg, marker_scene({3, 0, 0}, 0.2), PANOVIEW_TEST_SHADER_DIR, 0);
    std::vector<StampedFrame> eye_frames;
    std::vector<robot::EncoderSample> states;
    for (TimeNs t = 0; t <= 1000 * kMs; t += 10 * kMs) {
        robot.command({30.0 * t / 1e9, -10.0 * t / 1e9, 0}, t);
        robot.advance_to(t, eye_frames, states);
    }
    ASSERT_EQ(eye_frames.size(), 62u);  // 30 fps over 1 s, both ends included, two eyes
    const auto frames = test::pairs_by_sequence(eye_frames);
    ASSERT_EQ(frames.size(), 31u);
    for (size_t i = 0; i < frames.size(); ++i) {
        const auto& f = frames[i];
        EXPECT_EQ(f.eyes[0].stamp.capture_time_ns, f.eyes[1].stamp.capture_time_ns);
        EXPECT_EQ(f.eyes[0].stamp.sequence, f.eyes[1].stamp.sequence);
        EXPECT_DOUBLE_EQ(f.eyes[0].stamp.head.yaw, f.eyes[1].stamp.head.yaw);
        EXPECT_EQ(f.eyes[0].stamp.eye, Eye::Left);
        EXPECT_EQ(f.eyes[1].stamp.eye, Eye::Right);
        if (i) {
            EXPECT_GT(f.eyes[0].stamp.capture_time_ns, frames[i - 1].eyes[0].stamp.capture_time_ns);
        }
        // The stamp is the head at exposure (ideal encoders: within interpolation error).
        EXPECT_NEAR(f.eyes[0].stamp.head.yaw, robot.head().actual_at(f.eyes[0].stamp.capture_time_ns).yaw, 0.01);
    }
    EXPECT_GT(frames.back().eyes[0].stamp.head.yaw, 5.0);  // the head moved
    for (size_t i = 1; i < states.size(); ++i) EXPECT_EQ(states[i].time_ns - states[i - 1].time_ns, 10 * kMs);
}

TEST_F(Sim, EncoderOffsetShowsUpInTheStamps) {
    auto cfg = sim_config(false);
    cfg.encoders.stamp_offset_ns = 50 * kMs;  // encoders stamped 50 ms late
    sim::SimulatedRobot robot(cfg, marker_scene({3, 0, 0}, 0.2), PANOVIEW_TEST_SHADER_DIR, 0);
    std::vector<StampedFrame> eye_frames;
    std::vector<robot::EncoderSample> states;
    for (TimeNs t = 0; t <= 1500 * kMs; t += 10 * kMs) {
        robot.command({40, 0, 0}, t);
        robot.advance_to(t, eye_frames, states);
    }
    // While the head moves, the stamped yaw lags the true one.
    double max_err = 0;
    for (const auto& f : eye_frames)
        max_err = std::max(max_err, robot.head().actual_at(f.stamp.capture_time_ns).yaw - f.stamp.head.yaw);
    EXPECT_GT(max_err, 2.0);
}

TEST_F(Sim, WarmUpCoversMostOfTheReachableField) {
    auto cfg = sim_config(false);
    sim::SimulatedRobot robot(cfg, robot::builtin_room(robot::default_photo_dir()), PANOVIEW_TEST_SHADER_DIR, 0);
    const auto sweep = robot::WarmUpSweep::corners(robot.head().guard().safe_limits());
    const auto frames = robot::run_warm_up(robot, sweep, 0);
    const double cov = robot::reachable_coverage(frames, cfg.cameras[0], cfg.guard.limits);
    RecordProperty("coverage", std::to_string(cov));
    EXPECT_GT(cov, 0.85);
    EXPECT_LE(cov, 1.0);
}

// glTF/OBJ through assimp: a user's scene lands in the world frame (Y-up turned Z-up).
TEST_F(Sim, ObjSceneLoadsIntoTheWorldFrame) {
    namespace fs = std::filesystem;
    const fs::path dir = test::test_output_dir("sim/obj");
    Image tex(8, 8, PixelFormat::Bgr8);
    std::fill(tex.pixels.begin(), tex.pixels.end(), 255);
    io::write_image(dir / "white.png", tex);
    std::ofstream(dir / "quad.mtl") << "newmtl white\nKd 1 1 1\nmap_Kd white.png\n";
    // A 0.2 m square 3 m ahead (OBJ/glTF: +Z forward, +X left, +Y up).
    std::ofstream(dir / "quad.obj") << "mtllib quad.mtl\nusemtl white\n"
                                       "v 0.1 0.1 3\nv -0.1 0.1 3\nv -0.1 -0.1 3\nv 0.1 -0.1 3\n"
                                       "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nf 1/1 2/2 3/3 4/4\n";
    const robot::Scene s = robot::load_scene(dir / "quad.obj");
    ASSERT_EQ(s.meshes.size(), 1u);
    float xmin = 1e9, xmax = -1e9, ymin = 1e9, ymax = -1e9;
    for (size_t i = 0; i < s.meshes[0].vertices.size(); i += 5) {
        xmin = std::min(xmin, s.meshes[0].vertices[i]);
        xmax = std::max(xmax, s.meshes[0].vertices[i]);
        ymin = std::min(ymin, s.meshes[0].vertices[i + 1]);
        ymax = std::max(ymax, s.meshes[0].vertices[i + 1]);
    }
    EXPECT_FLOAT_EQ(xmin, 3.0f);
    EXPECT_FLOAT_EQ(xmax, 3.0f);
    EXPECT_FLOAT_EQ(ymax, 0.1f);
    EXPECT_FLOAT_EQ(ymin, -0.1f);
    // Seen from the head at rest: a bright square around the image centre.
    const CameraModel cam = test::icub_camera(0, false);
    sim::SceneRenderer r(s, {cam, test::icub_camera(1, false)}, PANOVIEW_TEST_SHADER_DIR, false);
    const auto c = test::centroid(r.render(0, {0, 0, 0}), 1, 128);
    ASSERT_TRUE(c);
    const auto expect = project_point(cam.intrinsics, T_cv_rep() * (Vec3(3, 0, 0) - cam.extrinsics.t_head_eye_m));
    EXPECT_LT((*c - *expect).norm(), 0.5);
    EXPECT_THROW(robot::load_scene(dir / "missing.obj"), Error);
    std::ofstream(dir / "broken.obj") << "this is not an obj file {{{";
    EXPECT_THROW(robot::load_scene(dir / "broken.obj"), Error);
}

// Frames dumped by the robot during warm-up, spliced into the renderer: where two frames
// overlap in the atlas they agree. Walls only, at 3.5-4 m, against the 3 m proxy sphere.
TEST_F(Sim, WarmUpFramesAgreeWhereTheyOverlapInTheAtlas) {
    robot::Scene walls = robot::builtin_room(robot::default_photo_dir());
    walls.meshes.resize(walls.meshes.size() - 6 - 6 - 6 - 1);  // drop the boxes and the poster (added last)
    auto cfg = sim_config(true);
    sim::SimulatedRobot robot(cfg, walls, PANOVIEW_TEST_SHADER_DIR, 0);
    auto sweep = robot::WarmUpSweep::corners(robot.head().guard().safe_limits());
    sweep.waypoints = {{0, 0, 0}, {20, 8, 0}, {-20, -8, 0}};
    const auto frames = test::pairs_by_sequence(robot::run_warm_up(robot, sweep, 0));
    ASSERT_GT(frames.size(), 20u);
    // The proxy sphere at the walls' mean distance: what remains is parallax within the room.
    auto r1 = std::make_unique<renderer::PanoramaRenderer>(config(2048, 1024, 4.0), cfg.cameras, pinhole_of(cfg.cameras[0].intrinsics));
    double worst = 1e9;
    int pairs = 0;
    // Pairs of frames far apart in the sweep (large, partial overlaps).
    for (size_t i = 0; i + 25 < frames.size(); i += 25) {
        const size_t j = i + 25;
        r1->clear();
        r1->splice(frames[i].eyes[0]);
        const Image a = r1->read_atlas(Eye::Left);
        r1->clear();
        r1->splice(frames[j].eyes[0]);
        const Image b = r1->read_atlas(Eye::Left);
        Image mask(a.width, a.height, PixelFormat::Rgba8);
        int overlap = 0;
        for (size_t k = 0; k < a.pixels.size(); k += 4)
            if (a.pixels[k + 3] == 255 && b.pixels[k + 3] == 255) {
                mask.pixels[k] = 255;
                ++overlap;
            }
        if (overlap < 2000) continue;
        const double p = test::psnr_db(a, b, &mask);
        worst = std::min(worst, p);
        ++pairs;
    }
    ASSERT_GT(pairs, 2);
    RecordProperty("worst_overlap_psnr_db", std::to_string(worst));
    EXPECT_GT(worst, 28.0);  // measured 31.9 dB; with the proxy at 3 m instead, 22.2 dB (parallax)
}

// The built-in room from fixed head orientations (left eye, with lens distortion).
TEST_F(Sim, GoldenBuiltInRoom) {
    const auto cfg = sim_config(true);
    sim::SceneRenderer r(robot::builtin_room(robot::default_photo_dir()), cfg.cameras, PANOVIEW_TEST_SHADER_DIR, true);
    const test::Tolerance tol{48, 0.6, 38.0};
    EXPECT_TRUE(test::matches_golden(r.render(0, {0, 0, 0}), "sim_room_centre", tol));
    EXPECT_TRUE(test::matches_golden(r.render(0, {40, 18, 10}), "sim_room_left_up", tol));
    EXPECT_TRUE(test::matches_golden(r.render(1, {-40, -25, -10}), "sim_room_right_down_right_eye", tol));
}


// The scene pass's uniform block as the driver laid it out against its C++ mirror and
// the binding named in shaders/include/bindings.inc.glsl.
TEST_F(Sim, SceneViewBlockMatchesItsCppMirror) {
    gl::ShaderCompiler glsl(PANOVIEW_TEST_SHADER_DIR, gl::ShaderBackend::Glsl);  // names survive GLSL only
    const gl::Program p = glsl.build({{"scene.vert.glsl", gl::ShaderStage::Vertex, {}},
                                      {"scene.frag.glsl", gl::ShaderStage::Fragment, {}}});
    const auto b = p.uniform_block("SceneViewBlock");
    ASSERT_TRUE(b);
    EXPECT_EQ(b->binding, BINDING_SCENE_VIEW_BLOCK);
    EXPECT_EQ(std::size_t(b->size_bytes), sizeof(sim::SceneViewBlock));
}

// The evaluation's ground truth is stamped with the time it is true at: the simulator runs
// its head past each exposure (for the encoder samples around it), so the truth read after
// advance_to(now) is the head's at its own time, not at `now`. Recorded so, the truth
// interpolated at a frame's exposure is the head's true orientation then; stamped at `now`
// (up to 21 ms early), it was off by about a degree while the head turned.
TEST_F(Sim, TrueHeadComesWithTheTimeItIsTrueAt) {
    auto cfg = sim_config(false);
    sim::SimulatedRobot robot(cfg, marker_scene({3, 0, 0}, 0.2), PANOVIEW_TEST_SHADER_DIR, 0);
    std::vector<StampedFrame> eye_frames;
    std::vector<robot::EncoderSample> states;
    eval::Track truth, truth_at_now;
    for (TimeNs t = 0; t <= 1500 * kMs; t += 10 * kMs) {
        robot.command({40, 0, 0}, t);
        robot.advance_to(t, eye_frames, states);
        const auto tr = robot.true_head();
        ASSERT_TRUE(tr);
        EXPECT_GE(tr->time_ns, t);
        EXPECT_NEAR(rotation_angle_deg(tr->ypr, robot.head().actual_at(tr->time_ns)), 0, 1e-9);
        if (truth.empty() || tr->time_ns > truth.back().t) truth.push_back({tr->time_ns, tr->ypr});
        truth_at_now.push_back({t, tr->ypr});
    }
    ASSERT_GT(eye_frames.size(), 20u);
    double worst = 0, worst_at_now = 0;
    for (const auto& f : eye_frames) {
        const TimeNs tc = f.stamp.capture_time_ns;
        if (tc < truth.front().t) continue;
        const YprDeg exact = robot.head().actual_at(tc);  // an exactly stamped frame's pose
        worst = std::max(worst, eval::beta_off(exact, eval::sample_at(truth, tc)).angle);
        worst_at_now = std::max(worst_at_now, eval::beta_off(exact, eval::sample_at(truth_at_now, tc)).angle);
    }
    RecordProperty("worst_deg", std::to_string(worst));
    RecordProperty("worst_at_now_deg", std::to_string(worst_at_now));
    EXPECT_LT(worst, 0.1);         // interpolation between samples 10-30 ms apart only
    EXPECT_GT(worst_at_now, 0.3);  // the old stamping: the truth runs ahead
}
