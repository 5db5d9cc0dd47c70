// panoview robot / panoview operator: the two ends of a link as two processes. The robot
// side is the simulated iCub or a replayed frame directory (robot::RobotSource).
#include <spdlog/spdlog.h>

#include <atomic>
#include <csignal>
#include <cstdlib>
#include <cmath>
#include <map>
#include <algorithm>
#include <fstream>
#include <functional>
#include <future>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <nlohmann/json.hpp>
#include <thread>

#include "commands.hpp"
#include "link_options.hpp"
#include "panoview/core/error.hpp"
#include "panoview/core/log_limiter.hpp"
#include "panoview/io/camera_yaml.hpp"
#include "panoview/io/frame_index.hpp"
#include "panoview/io/image_io.hpp"
#include "panoview/gl/gl.hpp"
#include "panoview/gl/window.hpp"
#include "panoview/io/hmd_profile_json.hpp"
#include "panoview/io/recording.hpp"
#include "panoview/net/endpoints.hpp"
#include "panoview/operator/compositor.hpp"
#include "panoview/operator/openhmd_pose.hpp"
#include "panoview/operator/status_text.hpp"
#include "panoview/operator/view_recorder.hpp"
#include "panoview/renderer/panorama_renderer.hpp"
#include "panoview/robot/command_tracker.hpp"
#include "panoview/robot/replay_source.hpp"
#include "panoview/robot/video_source.hpp"
#include "panoview/robot/yarp_robot.hpp"
#include "panoview/sim/simulated_robot.hpp"
#include "paths.hpp"

namespace panoview::app {

namespace fs = std::filesystem;

namespace {

std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop = true; }

void add_link_options(CLI::App* c, net::LinkConfig& l, const char* dir) {
    const std::string d = dir;
    c->add_option("--link-delay-ms", l.delay_ms, "emulated one-way delay " + d)->capture_default_str();
    c->add_option("--link-jitter-ms", l.jitter_ms, "emulated delay jitter (SD) " + d)->capture_default_str();
    c->add_option("--link-loss", l.loss, "emulated datagram loss probability " + d)->capture_default_str();
    c->add_option("--link-bandwidth-mbps", l.bandwidth_mbps, "emulated bandwidth cap " + d + " (0 = none)")
        ->capture_default_str();
}


// What `panoview robot` drives: the simulated iCub (with its own headless GL context) or
// a replayed frame directory, behind the same interface.
struct Robot {
    std::unique_ptr<gl::HeadlessContext> gl_context;
    std::unique_ptr<robot::RobotSource> source;
    robot::RobotConfig config;
    std::optional<robot::WarmUpSweep> sweep() const {
        if (!source->has_head()) return std::nullopt;
        auto s = robot::WarmUpSweep::corners(source->commanded_limits(), config.warm_up_fraction);
        s.dwell_ns = config.warm_up_dwell_ns;
        return s;
    }
};

Robot make_robot(const RobotOptions& o, TimeNs start) {
    Robot r;
    r.config = robot::load_robot_config(o.config.empty() ? asset_dir() / "robots/icub.json" : o.config);
    if (o.source == "sim") {
        r.gl_context = std::make_unique<gl::HeadlessContext>();
        spdlog::info("robot: GL driver ({}): {}", r.gl_context->platform(), r.gl_context->info().summary());
        int photos = 0;
        const robot::Scene scene = o.scene.empty() ? robot::builtin_room(robot::default_photo_dir(), &photos)
                                                   : robot::load_scene(o.scene, o.scene_scale);
        spdlog::info("robot: scene {} ({} meshes, {} textures{})", scene.description, scene.meshes.size(),
                     scene.textures.size(), o.scene.empty() ? ", " + std::to_string(photos) + " photographs" : "");
        r.config.fps = o.fps;
        r.config.encoders.rate_hz = o.encoder_hz;
        if (!o.mechanics.empty()) r.config.mechanics = robot::MechanicsConfig::preset(o.mechanics);
        if (o.encoder_offset_ms != 0) r.config.encoders.stamp_offset_ns = TimeNs(o.encoder_offset_ms * 1e6);
        if (o.encoder_noise_deg >= 0) r.config.encoders.noise_deg = o.encoder_noise_deg;
        if (o.encoder_quantum_deg >= 0) r.config.encoders.quantum_deg = o.encoder_quantum_deg;
        r.config.encoders.validate("robot: encoders");
        r.source = std::make_unique<sim::SimulatedRobot>(r.config, scene, shader_dir(), start);
    } else if (o.source == "video") {
        robot::VideoSourceConfig v = o.video;
        v.cameras = {o.left_camera.empty() ? r.config.cameras[0] : io::load_camera_yaml(o.left_camera),
                     o.right_camera.empty() ? r.config.cameras[1] : io::load_camera_yaml(o.right_camera)};
        v.fps = o.fps;
        r.source = std::make_unique<robot::VideoSource>(v, start);
        r.config.cameras = v.cameras;
    } else if (o.source == "yarp") {
        robot::YarpRobotConfig y = o.yarp;
        y.cameras = {o.left_camera.empty() ? r.config.cameras[0] : io::load_camera_yaml(o.left_camera),
                     o.right_camera.empty() ? r.config.cameras[1] : io::load_camera_yaml(o.right_camera)};
        y.guard = r.config.guard;
        y.fps = o.fps;
        y.encoder_hz = o.encoder_hz;
        if (o.yarp_wire != 3 && o.yarp_wire != 4) throw Error("--yarp-wire", "must be 3 or 4 (the YARP major version)");
        y.wire = o.yarp_wire == 3 ? yarp::WireVersion::Yarp3 : yarp::WireVersion::Yarp4;
        if (o.yarp_carrier != "tcp" && o.yarp_carrier != "fast_tcp") throw Error("--yarp-carrier", "must be tcp or fast_tcp");
        y.carrier = o.yarp_carrier == "tcp" ? yarp::Carrier::Tcp : yarp::Carrier::FastTcp;
        y.read_mode = o.yarp_listen ? yarp::PortReader::Mode::Listen : yarp::PortReader::Mode::Reverse;
        y.position_direct = !o.yarp_moves;
        y.hold_eyes = !o.yarp_free_eyes;
        y.joints.head = o.yarp_head_v1 ? robot::IcubHeadVersion::V1 : robot::IcubHeadVersion::V2;
        y.stamp_offset_ns = TimeNs(o.yarp_stamp_offset_ms * 1e6);
        y.read_only = o.yarp_read_only;
        y.torso = !o.yarp_no_torso;
        r.config.name = y.robot;
        r.config.cameras = y.cameras;
        r.source = std::make_unique<robot::YarpRobot>(y, start);
    } else if (o.source == "frames") {
        r.source = std::make_unique<robot::ReplaySource>(o.frames, o.fps, o.encoder_hz, start);
        r.config.cameras = r.source->cameras();
    } else {
        throw Error("--source", "unknown source '" + o.source + "' (sim, yarp, frames or video)");
    }
    return r;
}

// Offline: run the robot in simulated time and write its frames as a frame directory.
void dump_robot(const RobotOptions& o) {
    Robot r = make_robot(o, 0);
    fs::create_directories(o.dump / "frames");
    std::vector<StampedFrame> frames;
    std::vector<robot::EncoderSample> states;
    TimeNs t = 0;
    if (o.warm_up) {
        const auto sweep = r.sweep();
        if (!sweep) throw Error("--warm-up", "this source has no head to sweep");
        frames = robot::run_warm_up(*r.source, *sweep, 0);
        t = frames.empty() ? 0 : frames.back().stamp.capture_time_ns;
        spdlog::info("robot: warm-up produced {} eye frames; {:.1f}% of the reachable field covered", frames.size(),
                     100 * robot::reachable_coverage(frames, r.config.cameras[0], r.source->limits()));
    }
    for (const TimeNs end = t + TimeNs(o.duration_s * 1e9); t < end; t += 10'000'000) r.source->advance_to(t, frames, states);
    std::vector<io::FrameRecord> recs;
    for (const auto& e : frames) {
        char name[64];
        std::snprintf(name, sizeof name, "frames/%s_%05llu.jpg", eye_name(e.stamp.eye), (unsigned long long)e.stamp.sequence);
        io::FrameRecord rec;
        rec.stamp = e.stamp;
        rec.image = o.dump / name;
        io::write_image(rec.image, *e.image);
        recs.push_back(rec);
    }
    io::write_frame_index(o.dump / "index.csv", recs);
    io::save_camera_yaml(o.dump / "left.yaml", r.config.cameras[0]);
    io::save_camera_yaml(o.dump / "right.yaml", r.config.cameras[1]);
    spdlog::info("robot: wrote {} eye frames to {} (panoview render --frames {})", frames.size(), o.dump.string(),
                 o.dump.string());
}

void run_robot(const RobotOptions& o) {
    if (!(o.fps > 0 && o.fps <= 240)) throw Error("--fps", "must be in (0, 240]");
    if (!(o.encoder_hz > 0 && o.encoder_hz <= 1000)) throw Error("--encoder-hz", "must be in (0, 1000]");
    if (!o.dump.empty()) return dump_robot(o);
    const auto [host, port] = net::parse_address(o.listen);
    const TimeNs start = monotonic_now_ns();
    Robot r = make_robot(o, start);

    net::RobotEndpoint::Config cfg;
    cfg.host = host;
    cfg.port = port;
    cfg.link = o.link;
    cfg.jpeg_quality = o.jpeg_quality;
    cfg.min_jpeg_quality = o.min_jpeg_quality;
    cfg.fec_ratio = o.fec;
    cfg.fec_max_ratio = o.fec_max;
    cfg.rate_control = o.rate_control;
    cfg.encoding = o.raw ? net::ImageEncoding::RawBgr : net::ImageEncoding::Jpeg;
    cfg.description.robot_name = r.source->name();
    cfg.description.limits = r.source->limits();
    cfg.description.cameras = r.source->cameras();
    cfg.description.frame_rate_hz = r.source->frame_rate_hz();
    cfg.description.encoder_rate_hz = r.source->encoder_rate_hz();
    net::RobotEndpoint endpoint(cfg);
    spdlog::info("robot: {} listening on {}:{} (TCP and UDP)", r.source->name(), host, endpoint.port());
    if (o.on_listening) o.on_listening(endpoint.port());

    // Commands arrive on the network thread; the main loop applies the newest one.
    std::mutex mu;
    std::optional<net::HeadCommand> pending;
    std::uint64_t commands = 0;
    bool warm_up_requested = o.warm_up;
    endpoint.on_head_command([&](const net::HeadCommand& c) {
        std::lock_guard<std::mutex> lk(mu);
        pending = c;
        ++commands;
    });
    endpoint.on_control([&](net::ControlCommand c) {
        spdlog::info("robot: control command {}", int(c));
        std::lock_guard<std::mutex> lk(mu);
        if (c == net::ControlCommand::WarmUp) warm_up_requested = true;
        if (c == net::ControlCommand::Recenter) pending = net::HeadCommand{-1, YprDeg{0, 0, 0}};
    });

    std::signal(SIGINT, on_signal);
    std::signal(SIGTERM, on_signal);
    std::vector<StampedFrame> frames;
    std::vector<robot::EncoderSample> states;
    std::optional<robot::WarmUpSweep> sweep;
    std::size_t waypoint = 0;
    TimeNs waypoint_until = 0;
    std::vector<StampedFrame> warm_frames;
    robot::CommandTracker tracker(r.source->commanded_limits());
    TimeNs next_report = start + 2'000'000'000;
    // Nothing the source or the link throws ends the loop: each error is logged (at most
    // once per kind every 2 s, with a count of the rest) and the loop goes on.
    LogLimiter errors(2'000'000'000);
    auto survive = [&](const std::string& where, auto&& step) {
        try {
            step();
        } catch (const std::exception& e) {
            std::uint64_t suppressed = 0;
            if (errors.admit(where, monotonic_now_ns(), &suppressed))
                spdlog::error("robot {}: {}{}", where, e.what(), suppressed ? fmt::format(" ({} more like it)", suppressed) : "");
        }
    };
    bool ever_connected = false;
    std::uint64_t produced[2] = {0, 0};
    while (!g_stop && (o.duration_s <= 0 || monotonic_now_ns() - start < TimeNs(o.duration_s * 1e9))) {
        const TimeNs now = monotonic_now_ns();
        ever_connected = ever_connected || endpoint.operator_connected();
        {
            std::lock_guard<std::mutex> lk(mu);
            if (warm_up_requested && !sweep && (sweep = r.sweep())) {
                spdlog::info("robot: warm-up sweep over {} waypoints", sweep->waypoints.size());
                waypoint = 0;
                waypoint_until = now + 1'600'000'000;
                warm_frames.clear();
            }
            warm_up_requested = false;
            if (sweep) {
                r.source->command(sweep->waypoints[waypoint], now);  // the operator waits
                if (now >= waypoint_until && ++waypoint < sweep->waypoints.size()) waypoint_until = now + 1'600'000'000;
                if (waypoint >= sweep->waypoints.size()) {
                    spdlog::info("robot: warm-up done, {:.1f}% of the reachable field covered; control to the operator",
                                 100 * robot::reachable_coverage(warm_frames, r.config.cameras[0], r.source->limits()));
                    sweep.reset();
                    endpoint.send_control(net::ControlCommand::WarmUpDone);
                }
            } else if (pending) {
                // Remembered for Δt1 (not the recentre, which carries no operator time).
                if (r.source->command(pending->target, now) && pending->operator_time_ns >= 0)
                    tracker.applied(pending->operator_time_ns, pending->target, now);
                pending.reset();
            }
        }
        frames.clear();
        states.clear();
        survive("source", [&] { r.source->advance_to(now, frames, states); });
        if (o.on_truth)
            if (const auto truth = r.source->true_head()) o.on_truth(now, *truth);
        for (const auto& f : frames) {
            ++produced[int(f.stamp.eye)];
            survive("frame", [&] { endpoint.send_frame(f); });
            if (sweep) warm_frames.push_back(f);
        }
        for (const auto& s : states)
            survive("head state", [&] {
                endpoint.send_head_state(s.time_ns, s.ypr);
                for (const auto& e : tracker.sample(s.time_ns, s.ypr))
                    endpoint.send_command_echo({e.operator_time_ns, e.applied_ns, e.reached_ns});
            });
        if (now >= next_report) {
            std::lock_guard<std::mutex> lk(mu);
            const std::string st = r.source->status();
            spdlog::info("robot: operator {}, {} head commands, {}+{} eye frames{}{}",
                         endpoint.operator_connected() ? "connected" : "not connected", commands, produced[0], produced[1],
                         st.empty() ? "" : "; " + st, endpoint.stats().format());
            next_report += 2'000'000'000;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    spdlog::info("robot: stopping{}", endpoint.stats().format());
    // The exit status tells the truth: a run that served nobody, or had nothing to serve.
    std::string why;
    if (!ever_connected) why = "no operator connected";
    if (produced[0] + produced[1] == 0) why += std::string(why.empty() ? "" : " and ") + "the source gave no frame";
    else if (produced[0] == 0 || produced[1] == 0)
        spdlog::warn("robot: the {} camera gave no frame in the whole run", produced[0] == 0 ? "left" : "right");
    if (!why.empty()) throw Error("robot", why + fmt::format(" in {:.0f} s", double(monotonic_now_ns() - start) * 1e-9));
}


// The headless display loop: at the HMD's refresh, splice what arrived, sample the
// scripted pose, render; every Nth refresh to PNG, every refresh to frames.csv.
void run_operator_display(const OperatorOptions& o, net::OperatorEndpoint& link) {
    if (!link.wait_connected(10'000'000'000)) throw Error("operator", "no robot within 10 s");
    const auto desc = *link.description();

    // The headset, opened once when it gives the profile, the pose or both.
    const bool hmd_from_device = o.hmd == "openhmd";
    std::unique_ptr<op::OpenHmdPose> headset;
    if (hmd_from_device || o.openhmd) {
        for (const auto& d : op::OpenHmdPose::list()) spdlog::info("operator: OpenHMD device {}: {} {}", d.index, d.vendor, d.product);
        headset = std::make_unique<op::OpenHmdPose>(o.openhmd_index);
    }
    HmdDescription hmd_desc;
    if (hmd_from_device) {
        // OpenHMD has no refresh rate: --refresh-hz, else the HMD's monitor (below), else 60 Hz.
        std::vector<std::string> doubts;
        hmd_desc = op::hmd_description_from_openhmd(headset->display(), o.refresh_hz > 0 ? o.refresh_hz : 60.0, &doubts);
        for (const auto& w : doubts) spdlog::warn("operator: {}", w);
        spdlog::info("operator: HMD profile from the device: {} ({}x{} per eye, eye-to-screen {:.4f} m, k {} {} {} {})",
                     hmd_desc.name, hmd_desc.eye_width_px, hmd_desc.eye_height_px, hmd_desc.eye_to_screen_m,
                     hmd_desc.distortion_k[0], hmd_desc.distortion_k[1], hmd_desc.distortion_k[2], hmd_desc.distortion_k[3]);
    } else {
        hmd_desc = io::load_hmd_description(hmd_profile_path(o.hmd));
        if (o.refresh_hz > 0) hmd_desc.refresh_hz = o.refresh_hz;
    }
    const std::string hmd_where = hmd_from_device ? "--hmd openhmd" : "hmd profile " + hmd_profile_path(o.hmd).string();
    HmdProfile hmd = make_hmd_profile(hmd_desc, hmd_where);
    // A window (full screen on the HMD's monitor, or a desk window), or headless.
    std::unique_ptr<gl::Window> window;
    std::unique_ptr<gl::HeadlessContext> headless;
    if (o.window) {
        gl::Window::Options wo;
        wo.width = hmd.panel_width_px();
        wo.height = hmd.panel_height_px();
        wo.monitor = o.monitor;
        wo.title = "panoview operator: " + desc.robot_name;
        try {
            window = std::make_unique<gl::Window>(wo);
            spdlog::info("operator: GL driver (window): {}", window->info().summary());
            spdlog::info("operator: keys: M mode, R recentre, W warm-up, F footprint, A age tint, S status, Esc quit");
        } catch (const Error& e) {
            if (!o.window_fallback) throw;
            spdlog::warn("operator: no window ({}); running headless", e.what());
        }
    }
    if (window && o.refresh_hz <= 0) {
        // Full screen on the HMD's monitor: the display loop runs at that monitor's rate.
        const int monitor_hz = window->monitor_refresh_hz();
        if (monitor_hz > 0 && std::abs(monitor_hz - hmd.refresh_hz) > 0.5) {
            if (!hmd_from_device)
                spdlog::warn("operator: the monitor refreshes at {} Hz, the profile {} says {} Hz; following the monitor",
                             monitor_hz, hmd.name, hmd.refresh_hz);
            hmd_desc.refresh_hz = monitor_hz;
            hmd = make_hmd_profile(hmd_desc, hmd_where);
        }
    }
    if (!window) {
        headless = std::make_unique<gl::HeadlessContext>();
        spdlog::info("operator: GL driver ({}): {}", headless->platform(), headless->info().summary());
    }
    renderer::RendererConfig rcfg;
    rcfg.shader_dir = shader_dir();
    rcfg.atlas = parse_atlas_size(o.atlas_size);
    rcfg.stereo_path = renderer::parse_stereo_path(o.stereo_path);
    renderer::PanoramaRenderer r(rcfg, desc.cameras, hmd);
    if (o.hot_reload) r.enable_hot_reload();
    const TimeNs start = monotonic_now_ns();
    std::unique_ptr<op::PoseSource> pose;
    op::DeskPose* desk = nullptr;
    if (o.desk) {
        if (!window) throw Error("--desk", "mouse and keyboard need a window (--window)");
        auto d = std::make_unique<op::DeskPose>();
        desk = d.get();
        pose = std::move(d);
    } else if (o.openhmd) {
        pose = std::move(headset);
    } else if (!o.track.empty())
        pose = std::make_unique<op::TrackPose>(o.track, start);
    else
        pose = std::make_unique<op::ScriptedMotion>(op::ScriptedMotion::parse_kind(o.motion), o.amplitude_deg, o.period_s, start);
    op::CompositorConfig ccfg;
    ccfg.mode = renderer::parse_view_mode(o.mode);
    ccfg.command_hz = o.command_hz;
    ccfg.refresh_hz = hmd.refresh_hz;
    ccfg.overlays = renderer::parse_overlays(o.overlays);
    ccfg.splice_budget_ms = o.splice_budget_ms;
    ccfg.predict_ms = parse_predict(o.predict);
    // An HMD's panel (a window) lights its middle half a refresh after the swap.
    ccfg.scanout_ms = window ? 500.0 / hmd.refresh_hz : 0.0;
    fs::create_directories(o.render_dir);
    std::ofstream csv(o.render_dir / "frames.csv"), eye_csv(o.render_dir / "eye_frames.csv");
    if (!csv || !eye_csv) throw Error("--render", "cannot write CSV files in " + o.render_dir.string());
    op::Compositor comp(r, &link, *pose, ccfg, &eye_csv, &csv);
    std::unique_ptr<io::RecordingWriter> recording;
    if (!o.record.empty()) {
        io::RecordingWriter::Options wo;
        wo.dir = o.record;
        wo.cameras = desc.cameras;
        wo.hmd = hmd_desc;
        nlohmann::json run;
        run["robot"] = {{"name", desc.robot_name},
                        {"limits_deg", {desc.limits.yaw_min, desc.limits.yaw_max, desc.limits.pitch_min,
                                        desc.limits.pitch_max, desc.limits.roll_min, desc.limits.roll_max}},
                        {"frame_rate_hz", desc.frame_rate_hz},
                        {"encoder_rate_hz", desc.encoder_rate_hz}};
        run["operator"] = {{"hmd", hmd.name},   {"mode", o.mode},           {"pose", pose->name()}, {"predict", o.predict},
                           {"command_hz", o.command_hz}, {"atlas", o.atlas_size}, {"link_delay_ms", o.link.delay_ms},
                           {"link_jitter_ms", o.link.jitter_ms}, {"link_loss", o.link.loss}};
        wo.meta_json = run.dump();
        recording = std::make_unique<io::RecordingWriter>(wo);
        comp.set_recorder(recording.get());
        spdlog::info("operator: recording to {}", o.record.string());
    }
    if (o.warm_up) comp.request_warm_up();  // the robot sweeps, then hands over
    if (o.on_spliced) comp.set_on_spliced(o.on_spliced);
    // Recording: copied back asynchronously and encoded on the recorder's thread.
    std::unique_ptr<op::ViewRecorder> recorder;
    if (o.record_every > 0) {
        op::ViewRecorder::Options ro;
        ro.video = o.video;
        ro.png_dir = o.render_dir;
        ro.fps = hmd.refresh_hz / o.record_every;
        ro.width = hmd.panel_width_px();
        ro.height = hmd.panel_height_px();
        recorder = std::make_unique<op::ViewRecorder>(ro);
    }
    std::uint64_t recording_skipped = 0;
    // A copied-back picture goes to the in-process viewer and, on its cadence, the recorder.
    auto hand_over = [&](std::uint64_t tag, Image img) {
        if (o.on_view && tag % std::uint64_t(std::max(1, o.view_every)) == 0) o.on_view(tag, img);
        if (recorder && tag % std::uint64_t(o.record_every) == 0) recorder->add(tag, std::move(img));
    };
    // A window of the panel's size (an HMD's, full screen) is drawn straight into; any
    // other size gets the picture scaled into it (a copy: 7.4 ms per DK2 frame on llvmpipe).
    // Chosen before the loop too, so the new target's warm-up is not in the first frame.
    auto window_fits = [&] {
        return window && window->width() == hmd.panel_width_px() && window->height() == hmd.panel_height_px();
    };
    if (window_fits()) r.set_render_target(renderer::RenderTarget::DefaultFramebuffer);
    const TimeNs period = TimeNs(1e9 / hmd.refresh_hz);
    std::uint64_t n = 0, missed = 0;
    spdlog::info("operator: display loop at {} Hz ({}), pose from {}, splice time box {:.1f} ms, prediction {}",
                 hmd.refresh_hz, hmd.name, pose->name(),
                 ccfg.splice_budget_ms < 0 ? 1000.0 / hmd.refresh_hz / 3 : ccfg.splice_budget_ms,
                 ccfg.predict_ms < 0 ? fmt::format("auto (the measured sample-to-present time + {:.1f} ms scan-out)",
                                                   ccfg.scanout_ms)
                                     : ccfg.predict_ms == 0 ? std::string("off")
                                                            : fmt::format("{:g} ms", ccfg.predict_ms));
    bool status = o.status;
    TimeNs next_status = start, rate_t0 = start;
    std::uint64_t rate_n0 = 0;
    double rate_hz = 0;
    for (TimeNs next = start; !g_stop && (o.duration_s <= 0 || monotonic_now_ns() - start < TimeNs(o.duration_s * 1e9)); ++n) {
        if (r.poll_hot_reload() == renderer::PanoramaRenderer::ReloadResult::Failed)
            spdlog::error("operator: {}", r.shader_error());
        if (window) {
            if (window->should_close()) break;
            const auto events = window->poll_events();
            if (desk) {
                const auto [dx, dy] = window->take_drag();
                desk->drag(dx, dy);
                for (int key : events) desk->key(key);
            }
            for (int key : events) {
                if (key == 'M') comp.set_mode(comp.mode() == renderer::ViewMode::Panoramic ? renderer::ViewMode::Direct
                                                                                          : renderer::ViewMode::Panoramic);
                if (key == 'R') comp.recentre();
                if (key == 'W') comp.request_warm_up();
                if (key == 'F') comp.toggle_overlay(renderer::kOverlayFootprint);
                if (key == 'A') comp.toggle_overlay(renderer::kOverlayAgeTint);
                if (key == 'S') {
                    status = !status;
                    if (!status) r.set_hud({});
                }
                if (key == 256 /* GLFW_KEY_ESCAPE */) g_stop = true;
            }
        }
        if (status && monotonic_now_ns() >= next_status) {
            const TimeNs now = monotonic_now_ns();
            rate_hz = double(n - rate_n0) / std::max(1e-9, double(now - rate_t0) * 1e-9);
            rate_t0 = now;
            rate_n0 = n;
            const auto st = link.stats();
            const auto* fr = st.channel("frames");
            op::StatusInputs in;
            in.mode = renderer::view_mode_name(comp.mode());
            in.warm_up = comp.in_warm_up();
            in.rate_hz = rate_hz;
            in.refresh_hz = hmd.refresh_hz;
            in.clock_offset_ms = ns_to_ms(link.clock_estimate().offset_ns);
            in.dropped_link = fr ? fr->dropped_total() : 0;
            in.dropped_waiting = comp.dropped_frames();
            in.latency = &comp.latency();
            in.shader_error = r.shader_error();
            for (int e = 0; e < 2; ++e) {
                const auto newest = r.newest(Eye(e));
                in.eye_age_ms[e] = newest ? ns_to_ms(now - newest->capture_time_ns) : -1;
            }
            r.set_hud(op::render_status_panel(op::status_lines(in)));
            next_status = now + 250'000'000;
        }
        const bool into_window = window_fits();
        r.set_render_target(into_window ? renderer::RenderTarget::DefaultFramebuffer : renderer::RenderTarget::Output);
        const op::DisplayFrame shown = comp.frame(monotonic_now_ns());
        if (o.on_frame) o.on_frame(shown);
        auto copy_back = [&] {  // for the recorder and viewer, never waited on
            if (!recorder && !o.on_view) return;
            while (auto done = r.poll_output_readback()) hand_over(done->tag, std::move(done->image));
            const bool record = recorder && n % std::uint64_t(o.record_every) == 0;
            const bool view = o.on_view && n % std::uint64_t(std::max(1, o.view_every)) == 0;
            if ((record || view) && !r.start_output_readback(n)) ++recording_skipped;
        };
        if (window && !into_window) window->draw(r.output());
        if (into_window) copy_back();  // from the back buffer, so before the swap
        if (window) window->swap();
        comp.presented();
        if (!into_window) copy_back();
        next += period;
        const TimeNs now = monotonic_now_ns();
        if (now > next) {
            missed += std::uint64_t((now - next) / period) + 1;
            next = now;  // late: start again from now rather than bursting to catch up
        } else {
            std::this_thread::sleep_for(std::chrono::nanoseconds(next - now));
        }
    }
    comp.finish();
    if (o.on_finish) o.on_finish(comp.latency());
    if (recording) {
        comp.set_recorder(nullptr);
        recording->flush();
        spdlog::info("operator: recorded {} frames to {}{}{}", recording->frames_written(), o.record.string(),
                     recording->frames_dropped() ? fmt::format(" ({} dropped: the disk was behind)", recording->frames_dropped()) : "",
                     recording->error().empty() ? "" : " until: " + recording->error());
        recording.reset();
    }
    for (auto& done : r.drain_output_readbacks()) hand_over(done.tag, std::move(done.image));
    if (recorder) {
        const std::uint64_t dropped = recorder->dropped();
        recorder.reset();  // writes what is queued
        if (dropped + recording_skipped)
            spdlog::warn("operator: recording kept up with all but {} pictures ({} copy slots busy, {} writer behind)",
                         dropped + recording_skipped, recording_skipped, dropped);
    }
    const double seconds = double(monotonic_now_ns() - start) * 1e-9;
    const auto& lat = comp.latency();
    auto p50 = [&](const char* k) {
        const auto it = lat.series().find(k);
        return it == lat.series().end() ? -1.0 : it->second.summary().p50;
    };
    spdlog::info("operator: {} display frames ({:.1f} Hz of {:.0f}), {} refreshes missed, {} frames spliced, "
                 "{} dropped waiting, {} commands sent; p50 dt1 {:.0f} ms, dt2 {:.0f} ms, dt3 {:.0f} ms, "
                 "content age {:.0f} ms, perceived {:.0f} ms{}",
                 n, double(n) / seconds, hmd.refresh_hz, missed, r.stats().frames_spliced, comp.dropped_frames(),
                 comp.commands_sent(), p50("dt1"), p50("dt2"), p50("dt3"), p50("content age left"),
                 p50(ccfg.mode == renderer::ViewMode::Direct ? "perceived direct" : "perceived panoramic"),
                 link.stats().format());
    spdlog::info("operator: latency summary (ms, operator clock):\n{}", lat.format_summary());
    // summary.json: the run's configuration and figures, for tests and the evaluation.
    nlohmann::json j = nlohmann::json::parse(lat.summary_json());
    j["display"] = {{"frames", n},
                    {"seconds", seconds},
                    {"rate_hz", double(n) / seconds},
                    {"refresh_hz", hmd.refresh_hz},
                    {"missed", missed},
                    {"hmd", hmd.name},
                    {"mode", o.mode},
                    {"frames_spliced", r.stats().frames_spliced},
                    {"frames_rejected", r.stats().frames_rejected},
                    {"dropped_waiting", comp.dropped_frames()},
                    {"commands_sent", comp.commands_sent()}};
    j["link"] = {{"operator_to_robot_delay_ms", o.link.delay_ms}, {"jitter_ms", o.link.jitter_ms}, {"loss", o.link.loss}};
    if (o.robot_link) j["link"]["robot_to_operator_delay_ms"] = o.robot_link->delay_ms;
    std::ofstream(o.render_dir / "summary.json") << j.dump(2) << '\n';
    if (r.stats().frames_spliced == 0) throw Error("operator", "connected to " + o.connect + " but no eye frame arrived to display");
}

void run_operator(const OperatorOptions& o) {
    const auto [host, port] = net::parse_address(o.connect);
    if (!(o.command_hz > 0 && o.command_hz <= 1000)) throw Error("--command-hz", "must be in (0, 1000]");
    net::OperatorEndpoint::Config cfg;
    cfg.host = host;
    cfg.port = port;
    cfg.link = o.link;
    net::OperatorEndpoint op(cfg);
    spdlog::info("operator: connecting to {}:{}", host, port);
    std::signal(SIGINT, on_signal);
    std::signal(SIGTERM, on_signal);
    if (!o.render_dir.empty()) return run_operator_display(o, op);

    std::vector<io::FrameRecord> dumped;
    if (!o.dump.empty()) fs::create_directories(o.dump / "frames");
    bool wrote_cameras = false, sent_warm_up = false;
    std::uint64_t received = 0, per_eye[2] = {0, 0};
    bool ever_connected = false;
    const TimeNs start = monotonic_now_ns(), period = TimeNs(1e9 / o.command_hz);
    TimeNs next_command = start, next_report = start + 2'000'000'000;
    op::ScriptedMotion sweep(op::ScriptedMotion::Kind::Horizontal, o.sweep_yaw_deg, 1.0 / o.sweep_hz, start);
    while (!g_stop && (o.duration_s <= 0 || monotonic_now_ns() - start < TimeNs(o.duration_s * 1e9))) {
        op.wait_for_frames(std::min<TimeNs>(period, 20'000'000));
        const TimeNs now = monotonic_now_ns();
        ever_connected = ever_connected || op.connected();
        if (op.connected()) {
            if (o.warm_up && !sent_warm_up) {
                op.send_control(net::ControlCommand::WarmUp);
                sent_warm_up = true;
            }
            if (!wrote_cameras && !o.dump.empty()) {
                const auto d = op.description();
                io::save_camera_yaml(o.dump / "left.yaml", d->cameras[0]);
                io::save_camera_yaml(o.dump / "right.yaml", d->cameras[1]);
                wrote_cameras = true;
            }
            if (now >= next_command) {
                op.send_head_command(sweep.sample(now));
                next_command += period;
            }
        }
        for (const StampedFrame& f : op.take_frames()) {
            ++received;
            ++per_eye[int(f.stamp.eye)];
            if (o.dump.empty()) continue;
            char name[64];
            std::snprintf(name, sizeof name, "frames/%s_%06llu.png", eye_name(f.stamp.eye),
                          (unsigned long long)f.stamp.sequence);
            io::FrameRecord r;
            r.stamp = f.stamp;
            r.image = o.dump / name;
            io::write_image(r.image, *f.image);
            dumped.push_back(r);
        }
        if (now >= next_report) {
            const auto c = op.clock_estimate();
            spdlog::info("operator: {}, {} frames; clock offset {:.3f} ms (rtt {:.3f} ms){}",
                         op.connected() ? "connected" : "not connected", received, ns_to_ms(c.offset_ns),
                         ns_to_ms(c.rtt_ns), op.stats().format());
            next_report += 2'000'000'000;
        }
    }
    if (!o.dump.empty()) {
        io::write_frame_index(o.dump / "index.csv", dumped);
        spdlog::info("operator: wrote {} frames to {} (panoview render --frames {})", dumped.size(), o.dump.string(),
                     o.dump.string());
    }
    spdlog::info("operator: stopping after {} frames ({} left, {} right){}", received, per_eye[0], per_eye[1], op.stats().format());
    // The exit status tells the truth: a run that never reached the robot, or got nothing.
    if (!ever_connected) throw Error("operator", "never connected to " + o.connect);
    if (received == 0) throw Error("operator", "connected to " + o.connect + " but received no frame");
}

}  // namespace

// Robot, emulated link and operator in one process: the simulated iCub served on
// loopback, the operator's display loop rendering it (headless, or in a window).

void run_sim(SimOptions s) {
    g_stop = false;  // a process may run several (panoview eval)
    s.robot.listen = "127.0.0.1:0";
    s.robot.duration_s = 0;  // until the operator is done
    std::promise<std::uint16_t> port;
    s.robot.on_listening = [&port](std::uint16_t p) { port.set_value(p); };
    std::exception_ptr robot_error;
    std::thread robot([&] {
        try {
            run_robot(s.robot);
        } catch (...) {
            robot_error = std::current_exception();
            try {
                port.set_value(0);
            } catch (...) {
            }
        }
    });
    const std::uint16_t p = port.get_future().get();
    if (p == 0) {
        robot.join();
        std::rethrow_exception(robot_error);
    }
    s.op.connect = "127.0.0.1:" + std::to_string(p);
    try {
        run_operator(s.op);
    } catch (...) {
        g_stop = true;
        robot.join();
        throw;
    }
    g_stop = true;
    robot.join();
    if (robot_error) std::rethrow_exception(robot_error);
}

void add_link_commands(CLI::App& app) {
    auto sim = std::make_shared<SimOptions>();
    sim->robot.link.delay_ms = sim->op.link.delay_ms = 100;  // paper-like: hundreds of ms round trip
    sim->robot.link.jitter_ms = sim->op.link.jitter_ms = 20;
    sim->op.render_dir = "out/sim";
    sim->op.video = "out/sim/hmd.avi";
    sim->op.duration_s = 20;
    sim->op.record_every = 5;
    sim->op.warm_up = true;
    CLI::App* sc = app.add_subcommand("sim", "Robot, emulated link and operator in one process (the simulated iCub)");
    sc->add_option("--duration", sim->op.duration_s, "seconds")->capture_default_str();
    sc->add_option("--out", sim->op.render_dir, "output directory (frames.csv, the video)")->capture_default_str();
    sc->add_option("--video", sim->op.video, "video file (MJPG .avi); empty: PNGs")->capture_default_str();
    sc->add_flag("--no-video", sim->no_video, "PNGs (view_NNNNNN.png in --out) instead of a video");
    sc->add_option("--record-every", sim->op.record_every, "record every Nth refresh")->capture_default_str();
    sc->add_option("--hmd", sim->op.hmd, "HMD profile")->capture_default_str();
    sc->add_option("--mode", sim->op.mode, "panoramic or direct")->capture_default_str();
    sc->add_option("--motion", sim->op.motion, "still, horizontal, vertical, freeform, step")->capture_default_str();
    sc->add_option("--amplitude", sim->op.amplitude_deg, "motion amplitude (degrees)")->capture_default_str();
    sc->add_option("--period", sim->op.period_s, "motion period (seconds)")->capture_default_str();
    sc->add_flag("--warm-up,!--no-warm-up", sim->op.warm_up, "the robot's warm-up sweep first")->capture_default_str();
    sc->add_flag("--window", sim->op.window, "present in a window (the default when $DISPLAY is set)");
    sc->add_flag("--headless", sim->headless, "no window even with a display");
    sc->add_flag("--hot-reload", sim->op.hot_reload, "watch shaders/ and swap edits in between frames");
    sc->add_option("--record", sim->op.record, "record the run into this directory (panoview replay reads it)");
    sc->add_option("--overlay", sim->op.overlays, "footprint, age, none (F and A toggle)")->delimiter(',')->capture_default_str();
    sc->add_option("--atlas-size", sim->op.atlas_size, "panorama atlas per eye, WIDTHxHEIGHT")->capture_default_str();
    add_stereo_path_option(sc, sim->op.stereo_path);
    add_predict_option(sc, sim->op.predict);
    sc->add_option("--splice-budget-ms", sim->op.splice_budget_ms,
                   "time box for splices per refresh (default a third of the refresh period)");
    sc->add_option("--fps", sim->robot.fps, "the simulated cameras' frame rate")->capture_default_str();
    sc->add_flag("--status,!--no-status", sim->op.status, "the status panel")->capture_default_str();
    sc->add_option("--link-delay-ms", sim->robot.link.delay_ms, "emulated one-way delay, each way")->capture_default_str();
    sc->add_option("--link-jitter-ms", sim->robot.link.jitter_ms, "emulated jitter (SD), each way")->capture_default_str();
    sc->add_option("--link-loss", sim->robot.link.loss, "emulated datagram loss, robot -> operator")->capture_default_str();
    sc->add_option("--fec", sim->robot.fec, "error correction: recovery datagrams per frame datagram, 0 (none) to 1")
        ->check(CLI::Range(0.0, 1.0))
        ->capture_default_str();
    sc->add_option("--fec-max", sim->robot.fec_max, "error correction rises with the loss reported, up to this (<= --fec: fixed)")
        ->check(CLI::Range(0.0, 1.0))
        ->capture_default_str();
    sc->add_option("--link-bandwidth-mbps", sim->robot.link.bandwidth_mbps, "emulated bandwidth cap, robot -> operator (0 = none)")
        ->capture_default_str();
    sc->add_flag("--rate-control,!--no-rate-control", sim->robot.rate_control,
                 "skip frames instead of queueing them when the link is slower than the cameras")
        ->capture_default_str();
    sc->add_option("--robot-config", sim->robot.config, "robot description JSON");
    sc->callback([sim] {
        SimOptions s = *sim;
        s.op.link.delay_ms = s.robot.link.delay_ms;
        s.op.link.jitter_ms = s.robot.link.jitter_ms;
        s.op.robot_link = s.robot.link;
        if (s.no_video) s.op.video.clear();
        // Windowed when there is a display, headless when there is none.
        const char* display = std::getenv("DISPLAY");
        if (s.headless) s.op.window = false;
        else if (!s.op.window && display && *display) s.op.window = s.op.window_fallback = true;
        if (!s.op.video.empty()) fs::create_directories(s.op.video.parent_path().empty() ? fs::path(".") : s.op.video.parent_path());
        run_sim(s);
    });

    auto r = std::make_shared<RobotOptions>();
    CLI::App* rc = app.add_subcommand("robot", "Run the robot side: listen, stream stereo frames and head state");
    rc->add_option("--listen", r->listen, "HOST:PORT to listen on (TCP and UDP)")->capture_default_str();
    rc->add_option("--source", r->source, "sim (the simulated iCub), yarp (a real iCub or iCub_SIM), frames (a frame directory) or video")
        ->capture_default_str();
    rc->add_option("--config", r->config, "robot description JSON (default assets/robots/icub.json)");
    rc->add_option("--scene", r->scene, "glTF or OBJ scene for the simulator (default: the built-in room)");
    rc->add_option("--scene-scale", r->scene_scale, "metres per scene unit")->capture_default_str();
    rc->add_option("--frames", r->frames, "frame directory for --source frames")->capture_default_str();
    rc->add_option("--video-left", r->video.left, "--source video: left VideoCapture URI (device index, file, image sequence)");
    rc->add_option("--video-right", r->video.right, "--source video: right VideoCapture URI");
    rc->add_flag("--side-by-side", r->video.side_by_side, "--source video: one stream, left and right halves");
    rc->add_option("--orientation", r->video.orientation_csv, "--source video: CSV time_ms,yaw_deg,pitch_deg,roll_deg");
    rc->add_option("--orientation-stream", r->video.orientation_stream,
                   "--source video: live orientation lines yaw,pitch,roll from a FIFO or - (stdin)");
    rc->add_flag("--live", r->video.live, "--source video: live cameras (stamp with the clock at grab)");
    rc->add_flag("--loop", r->video.loop, "--source video: restart files at their end");
    rc->add_option("--yarp-robot", r->yarp.robot, "--source yarp: the robot's port prefix (/icub, /icubSim)")->capture_default_str();
    rc->add_option("--yarp-name-server", r->yarp.name_server, "--source yarp: HOST:PORT (default: yarp.conf, else 127.0.0.1:10000)");
    rc->add_option("--yarp-local", r->yarp.local, "--source yarp: prefix of panoview's own port names")->capture_default_str();
    rc->add_option("--yarp-wire", r->yarp_wire, "--source yarp: 4 (YARP 4.x float tags) or 3 (YARP 3.x)")->capture_default_str();
    rc->add_option("--yarp-carrier", r->yarp_carrier, "--source yarp: tcp or fast_tcp for the cameras and state")->capture_default_str();
    rc->add_flag("--yarp-listen", r->yarp_listen, "--source yarp: register listening ports and wait for 'yarp connect' instead of connecting back");
    rc->add_flag("--yarp-position-moves", r->yarp_moves, "--source yarp: [ipos][poss] moves instead of streaming position direct");
    rc->add_option("--yarp-command-hz", r->yarp.command_hz, "--source yarp: head command rate")->capture_default_str();
    rc->add_option("--yarp-stamp-offset-ms", r->yarp_stamp_offset_ms, "--source yarp: added to camera envelope times")->capture_default_str();
    rc->add_option("--yarp-rpc", r->yarp.rpc_port, "--source yarp: the head's RPC port under the prefix (3.x: /head/rpc:i)")->capture_default_str();
    rc->add_flag("--yarp-free-eyes", r->yarp_free_eyes, "--source yarp: leave the eye joints where they are (stamps follow them)");
    rc->add_flag("--yarp-head-v1", r->yarp_head_v1, "--source yarp: the iCub head v1's kinematics (default v2)");
    rc->add_flag("--yarp-read-only", r->yarp_read_only,
                 "--source yarp: read the cameras and the state, never command the head (no RPC either): the first run on a real robot");
    rc->add_flag("--yarp-no-torso", r->yarp_no_torso, "--source yarp: do not read /ROBOT/torso/state:o (the torso is taken as still)");
    rc->add_option("--left-camera", r->left_camera, "calibration YAML of the left camera (default: the robot config's)");
    rc->add_option("--right-camera", r->right_camera, "calibration YAML of the right camera");
    rc->add_flag("--warm-up", r->warm_up, "run the warm-up sweep first (the operator can also ask for it)");
    rc->add_option("--dump", r->dump, "offline: write --duration seconds of frames (after the warm-up) to this directory");
    rc->add_option("--fps", r->fps, "frame rate")->capture_default_str();
    rc->add_option("--encoder-hz", r->encoder_hz, "head state rate")->capture_default_str();
    rc->add_option("--duration", r->duration_s, "seconds to run (0 = until interrupted)")->capture_default_str();
    rc->add_option("--jpeg-quality", r->jpeg_quality, "JPEG quality 1..100")->check(CLI::Range(1, 100))->capture_default_str();
    rc->add_option("--min-jpeg-quality", r->min_jpeg_quality,
                   "lowest JPEG quality while the link carries under half the frames (= --jpeg-quality: never lowered)")
        ->check(CLI::Range(1, 100))
        ->capture_default_str();
    rc->add_option("--fec", r->fec, "error correction: recovery datagrams per frame datagram, 0 (none) to 1")
        ->check(CLI::Range(0.0, 1.0))
        ->capture_default_str();
    rc->add_option("--fec-max", r->fec_max, "error correction rises with the loss reported, up to this (<= --fec: fixed)")
        ->check(CLI::Range(0.0, 1.0))
        ->capture_default_str();
    rc->add_flag("--rate-control,!--no-rate-control", r->rate_control,
                 "skip frames instead of queueing them when the link is slower than the cameras")
        ->capture_default_str();
    rc->add_flag("--raw", r->raw, "send raw BGR instead of JPEG");
    add_link_options(rc, r->link, "robot -> operator");
    rc->callback([r] { run_robot(*r); });

    auto o = std::make_shared<OperatorOptions>();
    CLI::App* oc = app.add_subcommand("operator", "Run the operator side: connect, receive frames, send head commands");
    oc->add_option("--connect", o->connect, "robot HOST:PORT")->capture_default_str();
    oc->add_option("--duration", o->duration_s, "seconds to run (0 = until interrupted)")->capture_default_str();
    oc->add_option("--command-hz", o->command_hz, "head command rate")->capture_default_str();
    oc->add_option("--sweep-yaw", o->sweep_yaw_deg, "command a yaw sine of this amplitude (degrees)")->capture_default_str();
    oc->add_option("--sweep-hz", o->sweep_hz, "frequency of that sine")->capture_default_str();
    oc->add_flag("--warm-up", o->warm_up, "ask the robot for its warm-up sweep at connect");
    oc->add_option("--dump", o->dump, "write received frames as a frame directory (for panoview render)");
    oc->add_option("--render", o->render_dir, "headless display loop: render at the HMD's refresh into this directory");
    oc->add_option("--hmd", o->hmd,
                   "--render: HMD profile: a name in assets/hmd, a JSON path, or openhmd (the headset's own, through OpenHMD)")
        ->capture_default_str();
    oc->add_option("--refresh-hz", o->refresh_hz,
                   "--render: display refresh (default: the profile's; full screen on a monitor: the monitor's)")
        ->check(CLI::Range(1.0, 1000.0));
    oc->add_option("--mode", o->mode, "--render: panoramic or direct")->capture_default_str();
    oc->add_option("--motion", o->motion, "--render: still, horizontal, vertical, freeform, step")->capture_default_str();
    oc->add_option("--amplitude", o->amplitude_deg, "--render: motion amplitude (degrees)")->capture_default_str();
    oc->add_option("--period", o->period_s, "--render: motion period (seconds)")->capture_default_str();
    oc->add_option("--track", o->track, "--render: HMD track CSV (time_ms,yaw,pitch,roll) instead of a motion");
    oc->add_option("--record-every", o->record_every, "--render: write every Nth refresh as PNG (0 = none)")->capture_default_str();
    oc->add_flag("--openhmd", o->openhmd, "--render: head pose from OpenHMD (a real headset, or its null device)");
    oc->add_option("--openhmd-device", o->openhmd_index, "--openhmd: device index (default: the first real headset)");
    oc->add_flag("--status,!--no-status", o->status, "--render: the status panel (S toggles)")->capture_default_str();
    oc->add_flag("--desk", o->desk, "--window: head pose from the mouse (drag) and arrow keys");
    oc->add_flag("--window", o->window, "--render: present in a window (needs a display; Xvfb works)");
    oc->add_option("--monitor", o->monitor, "--window: full screen on this monitor (the HMD's, in extended mode)");
    oc->add_option("--video", o->video, "--render: write the recorded refreshes as an MJPG .avi instead of PNGs");
    oc->add_flag("--hot-reload", o->hot_reload, "--render: watch shaders/ and swap edits in between frames");
    oc->add_option("--record", o->record, "--render: record the run into this directory (panoview replay reads it)");
    oc->add_option("--overlay", o->overlays, "--render: footprint, age, none (F and A toggle)")
        ->delimiter(',')
        ->capture_default_str();
    oc->add_option("--atlas-size", o->atlas_size, "--render: panorama atlas per eye, WIDTHxHEIGHT")->capture_default_str();
    add_stereo_path_option(oc, o->stereo_path, "--render: ");
    add_predict_option(oc, o->predict, "--render: ");
    oc->add_option("--splice-budget-ms", o->splice_budget_ms,
                   "--render: time box for splices per refresh (default a third of the refresh period)");
    add_link_options(oc, o->link, "operator -> robot");
    oc->callback([o] { run_operator(*o); });
}

}  // namespace panoview::app
