// panoview operator: the operator's end of a link. With --render, the display loop
// (op::DisplayLoop) over a headless context or a window; without, a receiver that counts
// (and can dump) frames and commands a yaw sweep.
#include <spdlog/spdlog.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "link_options.hpp"
#include "panoview/core/error.hpp"
#include "panoview/gl/gl.hpp"
#include "panoview/gl/window.hpp"
#include "panoview/io/camera_yaml.hpp"
#include "panoview/io/frame_index.hpp"
#include "panoview/io/hmd_profile_json.hpp"
#include "panoview/io/image_io.hpp"
#include "panoview/io/recording.hpp"
#include "panoview/net/endpoints.hpp"
#include "panoview/operator/compositor.hpp"
#include "panoview/operator/display_loop.hpp"
#include "panoview/operator/openhmd_pose.hpp"
#include "panoview/operator/xr_display.hpp"
#include "panoview/xr/session.hpp"
#include "panoview/renderer/panorama_renderer.hpp"
#include "paths.hpp"

namespace panoview::app {

namespace {

// The display loop's wiring: the HMD profile (a file, or the headset's own), a window or a
// headless context, the renderer, the pose source, the compositor, the recording; then
// op::DisplayLoop runs it. Writes frames.csv, eye_frames.csv and summary.json.
void run_operator_display(const OperatorOptions& o, net::OperatorEndpoint& link, std::stop_token stop) {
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
    const bool use_xr = o.xr == "openxr";
    if (use_xr && (o.desk || o.openhmd || hmd_from_device))
        throw Error("--xr", "the OpenXR runtime gives the head pose and the views: no --desk, --openhmd or --hmd openhmd");
    // A window (full screen on the HMD's monitor, or a desk window), or headless.
    std::unique_ptr<gl::Window> window;
    std::unique_ptr<gl::HeadlessContext> headless;
    if (o.window && use_xr) {
        // Desktop runtimes (SteamVR) bind to a window's GLX context; the window mirrors
        // what goes to the headset, without vsync (the runtime paces the loop).
        gl::Window::Options wo;
        wo.width = 960;
        wo.height = 540;
        wo.vsync = false;
        wo.title = "panoview operator (OpenXR mirror): " + desc.robot_name;
        window = std::make_unique<gl::Window>(wo);
        spdlog::info("operator: GL driver (window, OpenXR over GLX): {}", window->info().summary());
    } else if (o.window) {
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
    // An OpenXR session on that context: the runtime's views replace the HMD profile (a
    // provisional one until the first frame locates them), its pose the pose source.
    std::unique_ptr<xr::Session> xr_session;
    xr::LayerMode xr_layers = xr::parse_layer_mode(o.xr_layers);
    if (use_xr) {
        xr::SessionOptions so;
        so.want_equirect = xr_layers == xr::LayerMode::Equirect;
        so.validation = o.xr_validation;
        xr_session = window ? std::make_unique<xr::Session>(*window, so) : std::make_unique<xr::Session>(*headless, so);
        xr_layers = xr::usable_layers(*xr_session, xr_layers);
        hmd = xr::provisional_profile(*xr_session);
    }
    renderer::RendererConfig rcfg;
    rcfg.shader_dir = shader_dir();
    rcfg.atlas = parse_atlas_size(o.atlas_size);
    rcfg.stereo_path = renderer::parse_stereo_path(o.stereo_path);
    rcfg.depth = parse_depth_mode(o.depth) != DepthMode::Off;
    renderer::PanoramaRenderer r(rcfg, desc.cameras, hmd);
    if (o.hot_reload) r.enable_hot_reload();
    const TimeNs start = monotonic_now_ns();
    std::unique_ptr<op::PoseSource> pose;
    op::DeskPose* desk = nullptr;
    op::XrHeadPose* xr_pose = nullptr;
    if (use_xr) {
        auto x = std::make_unique<op::XrHeadPose>(*xr_session);
        xr_pose = x.get();
        pose = std::move(x);
    } else if (o.desk) {
        if (!window) throw Error("--desk", "mouse and keyboard need a window (--window)");
        auto d = std::make_unique<op::DeskPose>();
        desk = d.get();
        pose = std::move(d);
    } else if (o.openhmd) {
        pose = std::move(headset);
    } else if (!o.track.empty())
        pose = std::make_unique<op::TrackPose>(o.track, start);
    else {
        auto m = std::make_unique<op::ScriptedMotion>(op::ScriptedMotion::parse_kind(o.motion), o.amplitude_deg, o.period_s, start);
        m->set_sway(o.sway_cm / 100.0);
        pose = std::move(m);
    }
    if (o.sway_cm != 0 && (use_xr || o.desk || o.openhmd || !o.track.empty()))
        throw Error("--sway", "sways the scripted motions only");
    op::CompositorConfig ccfg;
    ccfg.mode = renderer::parse_view_mode(o.mode);
    ccfg.command_hz = o.command_hz;
    ccfg.refresh_hz = hmd.refresh_hz;
    ccfg.overlays = renderer::parse_overlays(o.overlays);
    ccfg.splice_budget_ms = o.splice_budget_ms;
    ccfg.predict_ms = parse_predict(o.predict);
    // An HMD's panel (a window) lights its middle half a refresh after the swap.
    ccfg.scanout_ms = window ? 500.0 / hmd.refresh_hz : 0.0;
    if (use_xr) {
        ccfg.predict_ms = 0;  // the runtime locates the pose for the predicted display time
        ccfg.scanout_ms = 0;
        ccfg.render_view = xr_layers == xr::LayerMode::Projection;
    }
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
    op::DisplayLoopConfig dcfg;
    dcfg.refresh_hz = hmd.refresh_hz;
    dcfg.duration_ns = TimeNs(o.duration_s * 1e9);
    dcfg.until_spliced = o.until_frames;
    dcfg.status = o.status;
    dcfg.record_every = o.record_every;
    dcfg.png_dir = o.render_dir;
    dcfg.video = o.video;
    dcfg.panel_width_px = hmd.panel_width_px();
    dcfg.panel_height_px = hmd.panel_height_px();
    dcfg.on_frame = o.on_frame;
    dcfg.on_view = o.on_view;
    dcfg.view_every = o.view_every;
    std::unique_ptr<op::XrDisplay> xr_display;
    dcfg.window_mirrors = use_xr;
    if (use_xr)
        dcfg.on_recentre = [&xr_display] {
            if (xr_display) xr_display->request_recentre();
        };
    if (use_xr && xr_layers == xr::LayerMode::Equirect) {
        // Nothing is rendered to record: the runtime draws the view.
        if (dcfg.record_every > 0) spdlog::info("operator: --xr-layers equirect renders no view: nothing recorded");
        dcfg.record_every = 0;
        dcfg.video.clear();
        dcfg.on_status = [&xr_display](const Image& panel) {
            if (xr_display) xr_display->set_status(panel);
        };
    }
    op::DisplayLoop loop(r, comp, &link, window.get(), desk, dcfg);
    spdlog::info("operator: display loop at {} Hz ({}), pose from {}, splice time box {:.1f} ms, prediction {}",
                 hmd.refresh_hz, hmd.name, pose->name(),
                 ccfg.splice_budget_ms < 0 ? 1000.0 / hmd.refresh_hz / 3 : ccfg.splice_budget_ms,
                 ccfg.predict_ms < 0 ? fmt::format("auto (the measured sample-to-present time + {:.1f} ms scan-out)",
                                                   ccfg.scanout_ms)
                                     : ccfg.predict_ms == 0 ? std::string("off")
                                                            : fmt::format("{:g} ms", ccfg.predict_ms));
    op::DisplaySummary shown;
    std::optional<op::XrSummary> xr_summary;
    if (use_xr) {
        op::XrDisplayConfig xc;
        xc.layers = xr_layers;
        xc.duration_ns = dcfg.duration_ns;
        xc.until_spliced = o.until_frames;
        xr_display = std::make_unique<op::XrDisplay>(r, comp, loop, *xr_pose, *xr_session, xc);
        const TimeNs t0 = monotonic_now_ns();
        xr_summary = xr_display->run(stop);
        shown.frames = xr_summary->frames_submitted;
        shown.seconds = double(monotonic_now_ns() - t0) * 1e-9;
    } else {
        shown = loop.run(stop);
    }
    if (o.on_finish) o.on_finish(comp.latency());
    if (recording) {
        comp.set_recorder(nullptr);
        recording->flush();
        spdlog::info("operator: recorded {} frames to {}{}{}", recording->frames_written(), o.record.string(),
                     recording->frames_dropped() ? fmt::format(" ({} dropped: the disk was behind)", recording->frames_dropped()) : "",
                     recording->error().empty() ? "" : " until: " + recording->error());
        recording.reset();
    }
    loop.log_summary(shown);
    // summary.json: the run's configuration and figures, for tests and the evaluation.
    nlohmann::json j = nlohmann::json::parse(loop.summary_json(shown, hmd.name, o.mode));
    j["link"] = {{"operator_to_robot_delay_ms", o.link.delay_ms}, {"jitter_ms", o.link.jitter_ms}, {"loss", o.link.loss}};
    if (o.robot_link) j["link"]["robot_to_operator_delay_ms"] = o.robot_link->delay_ms;
    if (xr_summary) {
        j["xr"] = nlohmann::json::parse(xr_summary->json());
        j["xr"]["runtime"] = xr_session->runtime_name();
        j["xr"]["system"] = xr_session->system_name();
    }
    std::ofstream(o.render_dir / "summary.json") << j.dump(2) << '\n';
    if (xr_summary && xr_summary->lost) throw Error("operator", "the OpenXR session ended early: " + xr_summary->end);
    if (r.stats().frames_spliced == 0) throw Error("operator", "connected to " + o.connect + " but no eye frame arrived to display");
}

}  // namespace

void run_operator(const OperatorOptions& o, std::stop_token stop) {
    const auto [host, port] = net::parse_address(o.connect);
    if (!(o.command_hz > 0 && o.command_hz <= 1000)) throw Error("--command-hz", "must be in (0, 1000]");
    net::OperatorEndpoint::Config cfg;
    cfg.host = host;
    cfg.port = port;
    cfg.link = o.link;
    net::OperatorEndpoint op(cfg);
    spdlog::info("operator: connecting to {}:{}", host, port);
    if (!o.render_dir.empty()) return run_operator_display(o, op, stop);

    std::vector<io::FrameRecord> dumped;
    if (!o.dump.empty()) fs::create_directories(o.dump / "frames");
    bool wrote_cameras = false, sent_warm_up = false;
    std::uint64_t received = 0, per_eye[2] = {0, 0};
    bool ever_connected = false;
    const TimeNs start = monotonic_now_ns(), period = TimeNs(1e9 / o.command_hz);
    TimeNs next_command = start, next_report = start + 2'000'000'000;
    op::ScriptedMotion sweep(op::ScriptedMotion::Kind::Horizontal, o.sweep_yaw_deg, 1.0 / o.sweep_hz, start);
    while (!stop.stop_requested() && (o.duration_s <= 0 || monotonic_now_ns() - start < TimeNs(o.duration_s * 1e9))) {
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
        if (o.until_frames > 0 && received >= o.until_frames) {
            spdlog::info("operator: {} frames received, as asked (--until-frames)", received);
            break;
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


void add_display_options(CLI::App* c, OperatorOptions& o, const std::string& p) {
    c->add_option("--duration", o.duration_s, "seconds to run (0 = until interrupted; with --until-frames, the deadline)")
        ->capture_default_str();
    c->add_option("--until-frames", o.until_frames,
                  "end once this many eye frames arrived (the display loop: were spliced); 0: run for --duration")
        ->capture_default_str();
    c->add_flag("--warm-up,!--no-warm-up", o.warm_up, "ask the robot for its warm-up sweep at connect")->capture_default_str();
    c->add_option("--hmd", o.hmd,
                  p + "HMD profile: a name in assets/hmd, a JSON path, or openhmd (the headset's own, through OpenHMD)")
        ->capture_default_str();
    c->add_option("--refresh-hz", o.refresh_hz,
                  p + "display refresh (default: the profile's; full screen on a monitor: the monitor's)")
        ->check(CLI::Range(1.0, 1000.0));
    c->add_option("--mode", o.mode, p + "panoramic or direct")->capture_default_str();
    c->add_option("--motion", o.motion, p + "still, horizontal, vertical, freeform, step")->capture_default_str();
    c->add_option("--sway", o.sway_cm, p + "the scripted head also sways this many cm sideways (a seated operator, 6-DoF)")
        ->check(CLI::Range(0.0, 30.0))
        ->capture_default_str();
    c->add_option("--amplitude", o.amplitude_deg, p + "motion amplitude (degrees)")->capture_default_str();
    c->add_option("--period", o.period_s, p + "motion period (seconds)")->capture_default_str();
    c->add_option("--track", o.track, p + "HMD track CSV (time_ms,yaw,pitch,roll) instead of a motion");
    c->add_option("--record-every", o.record_every, p + "write every Nth refresh (PNGs, or --video; 0 = none)")
        ->capture_default_str();
    c->add_flag("--openhmd", o.openhmd, p + "head pose from OpenHMD (a real headset, or its null device)");
    c->add_option("--openhmd-device", o.openhmd_index, "--openhmd: device index (default: the first real headset)");
    c->add_flag("--status,!--no-status", o.status, p + "the status panel (S toggles)")->capture_default_str();
    c->add_flag("--desk", o.desk, "--window: head pose from the mouse (drag) and arrow keys");
    c->add_flag("--window", o.window, p + "present in a window (needs a display; Xvfb works)");
    c->add_option("--monitor", o.monitor, "--window: full screen on this monitor (the HMD's, in extended mode)");
    c->add_option("--video", o.video, p + "write the recorded refreshes as an MJPG .avi instead of PNGs")->capture_default_str();
    c->add_flag("--hot-reload", o.hot_reload, p + "watch shaders/ and swap edits in between frames");
    c->add_option("--record", o.record, p + "record the run into this directory (panoview replay reads it)");
    c->add_option("--overlay", o.overlays, p + "footprint, age, none (F and A toggle)")->delimiter(',')->capture_default_str();
    c->add_option("--atlas-size", o.atlas_size, p + "panorama atlas per eye, WIDTHxHEIGHT")->capture_default_str();
    add_stereo_path_option(c, o.stereo_path, p);
    add_predict_option(c, o.predict, p);
    c->add_option("--xr", o.xr, p + "none, or openxr: an OpenXR runtime paces the display, gives the head pose and shows the "
                                    "picture (docs/openxr.md)")
        ->check(CLI::IsMember({"none", "openxr"}))
        ->capture_default_str();
    c->add_option("--xr-layers", o.xr_layers,
                  "--xr openxr: projection (panoview renders each eye's view) or equirect (the runtime re-projects the "
                  "atlases)")
        ->check(CLI::IsMember({"projection", "equirect"}))
        ->capture_default_str();
    c->add_flag("--xr-validation", o.xr_validation, "--xr openxr: load the Khronos OpenXR validation layer");
    c->add_option("--splice-budget-ms", o.splice_budget_ms,
                  p + "time box for splices per refresh (default a third of the refresh period)");
}

void add_operator_command(CLI::App& app, std::stop_token stop) {
    auto o = std::make_shared<OperatorOptions>();
    CLI::App* oc = app.add_subcommand("operator", "Run the operator side: connect, receive frames, send head commands");
    oc->add_option("--connect", o->connect, "robot HOST:PORT")->capture_default_str();
    oc->add_option("--command-hz", o->command_hz, "head command rate")->capture_default_str();
    oc->add_option("--sweep-yaw", o->sweep_yaw_deg, "without --render: command a yaw sine of this amplitude (degrees)")
        ->capture_default_str();
    oc->add_option("--sweep-hz", o->sweep_hz, "frequency of that sine")->capture_default_str();
    oc->add_option("--dump", o->dump, "write received frames as a frame directory (for panoview render)");
    oc->add_option("--render", o->render_dir, "the display loop: render at the HMD's refresh, files into this directory");
    add_display_options(oc, *o, "--render: ");
    oc->add_option("--depth", o->depth,
                   "--render: off (the panorama's sphere), or stereo / true: the depth-aware panorama, with the range "
                   "images the robot sends")
        ->check(CLI::IsMember({"off", "stereo", "true"}))
        ->capture_default_str();
    add_link_options(oc, o->link, "operator -> robot");
    oc->callback([o, stop] { run_operator(*o, stop); });
}

}  // namespace panoview::app
