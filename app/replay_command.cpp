// panoview replay / export: a recording fed through the operator again, and the
// reconstruction it builds written out for ordinary tools (docs/recording.md).
#include <spdlog/spdlog.h>

#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include <algorithm>
#include <fstream>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "panoview/core/error.hpp"
#include "panoview/gl/gl.hpp"
#include "panoview/io/hmd_profile_json.hpp"
#include "panoview/io/image_io.hpp"
#include "panoview/io/panorama_export.hpp"
#include "panoview/io/recording.hpp"
#include "panoview/operator/openhmd_pose.hpp"
#include "panoview/io/camera_yaml.hpp"
#include "panoview/operator/display_loop.hpp"
#include "panoview/operator/replay.hpp"
#include "panoview/operator/xr_display.hpp"
#include "panoview/xr/session.hpp"
#include "panoview/operator/view_recorder.hpp"
#include "panoview/robot/import.hpp"
#include "paths.hpp"

namespace panoview::app {

namespace fs = std::filesystem;

namespace {

struct ReplayCliOptions {
    fs::path recording;
    fs::path out = "out/replay";
    bool fast = false;
    std::string hmd;  ///< empty: the recording's own profile, else DK2
    std::string mode;  ///< empty: as recorded
    std::string motion;
    double amplitude_deg = 30, period_s = 8;
    fs::path track;
    bool openhmd = false;
    int record_every = 1;
    fs::path video, atlas_video;
    fs::path export_dir;
    std::string atlas_size = "4096x2048";
    std::string stereo_path = "auto";
    std::vector<std::string> overlays{"footprint"};
    double seconds = 0;
    bool new_schedule = false;
    std::string xr = "none";             ///< "openxr": watch the recording in a headset
    std::string xr_layers = "projection";
};

void write_export(renderer::PanoramaRenderer& r, const fs::path& dir) {
    std::array<io::AtlasExport, 2> eyes;
    TimeNs newest = 0;
    for (Eye e : {Eye::Left, Eye::Right}) {
        eyes[int(e)] = {r.read_atlas(e), r.read_atlas_stamps(e)};
        if (const auto s = r.newest(e)) newest = std::max(newest, s->capture_time_ns);
    }
    const auto res = io::export_panorama(dir, eyes, newest, r.config().sphere_radius_m);
    spdlog::info("export: {} (coverage left {:.1f}%, right {:.1f}%): atlases, ages, JSON side files, "
                 "panorama_360_TB.jpg (top-bottom stereo) and panorama_360_left.jpg",
                 dir.string(), 100 * res.coverage[0], 100 * res.coverage[1]);
}

// The recording watched in a headset through an OpenXR runtime: its frames arrive as they
// were captured (today's clock, same spacing), the operator looks around freely, and the
// runtime paces and shows it as the live path does (op::XrDisplay). summary.json in --out.
void run_replay_xr(const ReplayCliOptions& o, const io::Recording& rec) {
    gl::HeadlessContext ctx;
    spdlog::info("replay: GL driver ({}): {}", ctx.platform(), ctx.info().summary());
    xr::LayerMode layers = xr::parse_layer_mode(o.xr_layers);
    xr::SessionOptions so;
    so.want_equirect = layers == xr::LayerMode::Equirect;
    xr::Session session(ctx, so);
    layers = xr::usable_layers(session, layers);
    const HmdProfile hmd = xr::provisional_profile(session);
    renderer::RendererConfig rcfg;
    rcfg.shader_dir = shader_dir();
    rcfg.atlas = parse_atlas_size(o.atlas_size);
    rcfg.stereo_path = renderer::parse_stereo_path(o.stereo_path);
    renderer::PanoramaRenderer r(rcfg, rec.cameras, hmd);
    op::XrHeadPose pose(session);
    op::CompositorConfig ccfg;
    ccfg.mode = o.mode.empty() ? renderer::ViewMode::Panoramic : renderer::parse_view_mode(o.mode);
    ccfg.overlays = renderer::parse_overlays(o.overlays);
    ccfg.render_view = layers == xr::LayerMode::Projection;
    op::Compositor comp(r, nullptr, pose, ccfg);
    std::unique_ptr<op::XrDisplay> xd;
    op::DisplayLoopConfig dcfg;
    if (layers == xr::LayerMode::Equirect)
        dcfg.on_status = [&xd](const Image& panel) {
            if (xd) xd->set_status(panel);
        };
    op::DisplayLoop display(r, comp, nullptr, nullptr, nullptr, dcfg);
    op::XrDisplayConfig xc;
    xc.layers = layers;
    // In capture order (a recording's index is in arrival order, the eyes interleaved).
    std::vector<io::FrameRecord> frames = rec.frames;
    std::stable_sort(frames.begin(), frames.end(), [](const io::FrameRecord& a, const io::FrameRecord& b) {
        return a.stamp.capture_time_ns < b.stamp.capture_time_ns;
    });
    const TimeNs t0 = frames.empty() ? 0 : frames.front().stamp.capture_time_ns;
    const TimeNs length = frames.empty() ? 0 : frames.back().stamp.capture_time_ns - t0;
    const TimeNs until = o.seconds > 0 ? std::min<TimeNs>(length, TimeNs(o.seconds * 1e9)) : length;
    // From the first frame the runtime asks for (a runtime can take seconds to start): the
    // recording at its pace, then a second to look at its last frame.
    std::stop_source done;
    std::size_t next = 0;
    std::uint64_t unreadable = 0;
    TimeNs start = -1;
    xc.on_submitted = [&](const op::XrFrameInfo&) {
        const TimeNs now = monotonic_now_ns();
        if (start < 0) start = now;
        for (; next < frames.size() && frames[next].stamp.capture_time_ns - t0 <= std::min(now - start, until); ++next) {
            try {
                StampedFrame f = io::Recording::load_frame(frames[next]);
                f.stamp.capture_time_ns += start - t0;
                comp.push(f);
            } catch (const Error& e) {
                ++unreadable;
                spdlog::warn("replay: {}", e.what());
            }
        }
        if (now - start > until + 1'000'000'000) done.request_stop();
    };
    xd = std::make_unique<op::XrDisplay>(r, comp, display, pose, session, xc);
    const op::XrSummary xs = xd->run(done.get_token());
    spdlog::info("replay: {} of {} frames in the headset, {} spliced, {} unreadable", next, rec.frames.size(),
                 r.stats().frames_spliced, unreadable);
    fs::create_directories(o.out);
    nlohmann::json j{{"frames_fed", next}, {"frames_spliced", r.stats().frames_spliced}, {"frames_unreadable", unreadable}};
    j["xr"] = nlohmann::json::parse(xs.json());
    j["xr"]["runtime"] = session.runtime_name();
    std::ofstream(o.out / "summary.json") << j.dump(2) << '\n';
    if (xs.lost) throw Error("replay", "the OpenXR session ended early: " + xs.end);
}

void run_replay(const ReplayCliOptions& o) {
    const io::Recording rec = io::Recording::load(o.recording);
    spdlog::info("replay: {}: {} frames, {} display frames, {} head states{}", o.recording.string(), rec.frames.size(),
                 rec.hmd_poses.size(), rec.head_states.size(),
                 rec.problems.empty() ? "" : fmt::format(", {} problems (the good part plays)", rec.problems.size()));
    for (std::size_t i = 0; i < rec.problems.size() && i < 20; ++i) spdlog::warn("replay: {}", rec.problems[i]);
    if (o.xr == "openxr") return run_replay_xr(o, rec);

    const HmdProfile hmd = !o.hmd.empty() ? io::load_hmd_profile(hmd_profile_path(o.hmd))
                           : rec.hmd      ? *rec.hmd
                                          : io::load_hmd_profile(hmd_profile_path("dk2"));
    gl::HeadlessContext ctx;
    spdlog::info("replay: GL driver ({}): {}", ctx.platform(), ctx.info().summary());
    renderer::RendererConfig rcfg;
    rcfg.shader_dir = shader_dir();
    rcfg.atlas = parse_atlas_size(o.atlas_size);
    rcfg.stereo_path = renderer::parse_stereo_path(o.stereo_path);
    renderer::PanoramaRenderer r(rcfg, rec.cameras, hmd);

    std::unique_ptr<op::PoseSource> pose;
    const TimeNs t0 = rec.hmd_poses.empty() ? (rec.frames.empty() ? 0 : rec.frames.front().stamp.capture_time_ns)
                                            : rec.hmd_poses.front().time_ns;
    if (o.openhmd)
        pose = std::make_unique<op::OpenHmdPose>(-1);
    else if (!o.track.empty())
        pose = std::make_unique<op::TrackPose>(o.track, t0);
    else if (!o.motion.empty())
        pose = std::make_unique<op::ScriptedMotion>(op::ScriptedMotion::parse_kind(o.motion), o.amplitude_deg, o.period_s, t0);

    op::ReplayOptions ro;
    ro.realtime = !o.fast;
    ro.keep_schedule = !o.new_schedule && !pose;
    ro.keep_mode = o.mode.empty();
    if (!o.mode.empty()) ro.mode = renderer::parse_view_mode(o.mode);
    ro.overlays = renderer::parse_overlays(o.overlays);
    ro.pose = pose.get();
    ro.refresh_hz = hmd.refresh_hz;
    ro.max_seconds = o.seconds;

    fs::create_directories(o.out);
    // The same writer as the live display loop's, so pictures of the same state are the
    // same files; offline it waits for the disk instead of dropping.
    std::unique_ptr<op::ViewRecorder> pictures;
    const double fps = hmd.refresh_hz / std::max(1, o.record_every);
    if (o.record_every > 0) {
        op::ViewRecorder::Options vo;
        vo.video = o.video;
        vo.png_dir = o.out;
        vo.fps = fps;
        vo.width = hmd.panel_width_px();
        vo.height = hmd.panel_height_px();
        vo.wait_when_full = true;
        pictures = std::make_unique<op::ViewRecorder>(vo);
    }
    std::unique_ptr<cv::VideoWriter> atlas_video;
    const cv::Size atlas_frame(1024, 512);
    if (!o.atlas_video.empty()) {
        atlas_video = std::make_unique<cv::VideoWriter>(o.atlas_video.string(), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'),
                                                        fps, atlas_frame);
        if (!atlas_video->isOpened()) throw Error("--atlas-video", "cannot write " + o.atlas_video.string());
    }
    std::uint64_t n = 0;
    ro.on_frame = [&](const op::DisplayFrame& d) {
        // Pictures are read back synchronously: a replay is not a live display.
        if (o.record_every > 0 && n++ % std::uint64_t(o.record_every) == 0) {
            pictures->add(d.index, r.read_output());
            if (atlas_video) {
                const Image a = r.read_atlas(Eye::Left);
                cv::Mat rgba(a.height, a.width, CV_8UC4, const_cast<std::uint8_t*>(a.pixels.data())), bgr, small;
                cv::cvtColor(rgba, bgr, cv::COLOR_RGBA2BGR);
                cv::resize(bgr, small, atlas_frame, 0, 0, cv::INTER_AREA);
                atlas_video->write(small);
            }
        }
    };
    const auto t_start = std::chrono::steady_clock::now();
    const op::ReplayResult res = op::replay(rec, r, ro);
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
    for (std::size_t i = rec.problems.size(); i < res.problems.size() && i < rec.problems.size() + 20; ++i)
        spdlog::warn("replay: {}", res.problems[i]);
    spdlog::info("replay: {} display frames, {} frames spliced, {} unreadable, in {:.1f} s ({}); view from {}",
                 res.display_frames, res.frames_spliced, res.frames_unreadable, s,
                 o.fast ? "as fast as possible" : "recorded timing",
                 pose ? pose->name() : (rec.hmd_poses.empty() ? "the robot's head" : "the recorded HMD"));
    if (pictures) {
        pictures.reset();  // everything written
    }
    if (!o.export_dir.empty()) write_export(r, o.export_dir);
}

}  // namespace

void add_replay_commands(CLI::App& app) {
    auto o = std::make_shared<ReplayCliOptions>();
    CLI::App* c = app.add_subcommand("replay", "Feed a recording through the operator again (headless)");
    c->add_option("recording", o->recording, "recording directory (panoview operator/sim --record DIR)")->required();
    c->add_option("--out", o->out, "directory for the pictures (view_NNNNNN.png, numbered by display frame)")
        ->capture_default_str();
    c->add_flag("--fast", o->fast, "as fast as possible instead of at the recorded timing (same pictures)");
    c->add_option("--hmd", o->hmd, "HMD profile (default: the recording's own, else dk2)");
    c->add_option("--mode", o->mode, "panoramic or direct for every frame (default: as recorded)");
    c->add_option("--motion", o->motion, "new HMD orientations: still, horizontal, vertical, freeform");
    c->add_option("--amplitude", o->amplitude_deg, "--motion amplitude (degrees)")->capture_default_str();
    c->add_option("--period", o->period_s, "--motion period (seconds)")->capture_default_str();
    c->add_option("--track", o->track, "new HMD orientations from a CSV track (time_ms from the recording's start)");
    c->add_flag("--openhmd", o->openhmd, "new HMD orientations from a live headset (OpenHMD)");
    c->add_flag("--arrival-schedule", o->new_schedule,
                "splice frames when they arrived rather than when the live run spliced them");
    c->add_option("--record-every", o->record_every, "write every Nth display frame (0 = none)")->capture_default_str();
    c->add_option("--video", o->video, "write the pictures as an MJPG .avi instead of PNGs");
    c->add_option("--atlas-video", o->atlas_video, "also a video of the left atlas growing (MJPG .avi, 1024x512)");
    c->add_option("--export", o->export_dir, "at the end, export the reconstruction here (see panoview export)");
    c->add_option("--atlas-size", o->atlas_size, "panorama atlas per eye, WIDTHxHEIGHT")->capture_default_str();
    add_stereo_path_option(c, o->stereo_path);
    c->add_option("--overlay", o->overlays, "footprint, age, none")->delimiter(',')->capture_default_str();
    c->add_option("--seconds", o->seconds, "only the first N seconds of the recording (0 = all)")->capture_default_str();
    c->add_option("--xr", o->xr, "none, or openxr: watch it in a headset, frames at their recorded pace (docs/openxr.md)")
        ->check(CLI::IsMember({"none", "openxr"}))
        ->capture_default_str();
    c->add_option("--xr-layers", o->xr_layers, "--xr openxr: projection or equirect")
        ->check(CLI::IsMember({"projection", "equirect"}))
        ->capture_default_str();
    c->callback([o] { run_replay(*o); });

    // panoview import yarp|video: what robots already record, as a recording.
    CLI::App* im = app.add_subcommand("import", "Turn yarpdatadumper dumps or a video with an orientation CSV into a recording");
    im->require_subcommand(1);
    auto y = std::make_shared<robot::YarpImportOptions>();
    auto ycams = std::make_shared<std::array<fs::path, 2>>();
    auto yoff = std::make_shared<double>(0);
    CLI::App* yc = im->add_subcommand("yarp", "yarpdatadumper directories of /icub/cam/left, /icub/cam/right and /icub/head/state:o");
    yc->add_option("--left", y->left, "dump of the left camera")->required();
    yc->add_option("--right", y->right, "dump of the right camera (optional)");
    yc->add_option("--head", y->head, "dump of the head state")->required();
    yc->add_option("--out", y->out, "recording directory to write")->required();
    yc->add_option("--left-camera", (*ycams)[0], "left calibration YAML (default: the iCub's in assets/robots)");
    yc->add_option("--right-camera", (*ycams)[1], "right calibration YAML");
    auto ygap = std::make_shared<double>(200);
    yc->add_option("--max-gap-ms", *ygap, "skip images farther than this from any head state")->capture_default_str();
    yc->add_option("--stamp-offset-ms", *yoff, "added to image stamps (camera vs encoder latency)")->capture_default_str();
    yc->callback([y, ycams, yoff, ygap] {
        robot::YarpImportOptions o = *y;
        for (int e = 0; e < 2; ++e)
            o.cameras[e] = io::load_camera_yaml((*ycams)[e].empty() ? asset_dir() / "robots" / (e ? "icub_right.yaml" : "icub_left.yaml")
                                                                     : (*ycams)[e]);
        o.stamp_offset_ns = TimeNs(*yoff * 1e6);
        o.max_gap_ns = TimeNs(*ygap * 1e6);
        const auto rep = robot::import_yarp_dump(o);
        for (const auto& p : rep.problems) spdlog::warn("import: {}", p);
        spdlog::info("import: {} -> {}", rep.summary(), o.out.string());
    });
    auto v = std::make_shared<robot::VideoImportOptions>();
    auto vcams = std::make_shared<std::array<fs::path, 2>>();
    CLI::App* vc = im->add_subcommand("video", "a video file (or two) with a CSV of timed orientations");
    vc->add_option("--video-left", v->video.left, "left (or side-by-side) video file or image sequence")->required();
    vc->add_option("--video-right", v->video.right, "right video file");
    vc->add_flag("--side-by-side", v->video.side_by_side, "one stream, left and right halves");
    vc->add_option("--orientation", v->video.orientation_csv, "CSV time_ms,yaw_deg,pitch_deg,roll_deg")->required();
    vc->add_option("--fps", v->video.fps, "the video's frame rate")->capture_default_str();
    vc->add_option("--left-camera", (*vcams)[0], "left calibration YAML")->required();
    vc->add_option("--right-camera", (*vcams)[1], "right calibration YAML (default: the left one)");
    vc->add_option("--out", v->out, "recording directory to write")->required();
    vc->callback([v, vcams] {
        robot::VideoImportOptions o = *v;
        o.video.cameras[0] = io::load_camera_yaml((*vcams)[0]);
        o.video.cameras[1] = (*vcams)[1].empty() ? o.video.cameras[0] : io::load_camera_yaml((*vcams)[1]);
        const auto rep = robot::import_video(o);
        spdlog::info("import: {} left and {} right frames from the video -> {}", rep.matched[0], rep.matched[1],
                     o.out.string());
    });

    auto e = std::make_shared<ReplayCliOptions>();
    CLI::App* x = app.add_subcommand("export", "Export a recording's reconstruction: atlas PNGs with JSON side files, "
                                               "ages, and a top-bottom stereo 360 panorama");
    x->add_option("recording", e->recording, "recording directory")->required();
    x->add_option("--out", e->export_dir, "output directory")->required();
    x->add_option("--atlas-size", e->atlas_size, "panorama atlas per eye, WIDTHxHEIGHT")->capture_default_str();
    x->callback([e] {
        ReplayCliOptions r = *e;
        r.fast = true;
        r.record_every = 0;
        r.out = r.export_dir;
        run_replay(r);
    });
}

}  // namespace panoview::app
