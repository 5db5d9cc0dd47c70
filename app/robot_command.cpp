// panoview robot: a robot::RobotSource (the simulated iCub, a real one over YARP, a camera
// rig or a frame directory) made from the options and served by serve::RobotServer.
#include <spdlog/spdlog.h>

#include "link_options.hpp"
#include "panoview/core/error.hpp"
#include "panoview/gl/gl.hpp"
#include "panoview/io/camera_yaml.hpp"
#include "panoview/robot/frame_dump.hpp"
#include "panoview/robot/replay_source.hpp"
#include "panoview/robot/video_source.hpp"
#include "panoview/robot/yarp_robot.hpp"
#include "panoview/serve/robot_server.hpp"
#include "panoview/sim/simulated_robot.hpp"
#include "paths.hpp"

namespace panoview::app {

namespace {

// What `panoview robot` drives: the simulated iCub (with its own headless GL context) or
// a replayed frame directory, behind the same interface.
struct Robot {
    std::unique_ptr<gl::HeadlessContext> gl_context;
    std::unique_ptr<robot::RobotSource> source;
    robot::RobotConfig config;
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
        r.config.true_depth = parse_depth_mode(o.depth) == DepthMode::True;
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
    if (o.source != "sim" && parse_depth_mode(o.depth) == DepthMode::True)
        throw Error("--depth", "true depth is the simulator's (--source sim); a camera pair gives --depth stereo");
    return r;
}


// Offline: run the robot in simulated time and write its frames as a frame directory.
void dump_robot(const RobotOptions& o) {
    Robot r = make_robot(o, 0);
    std::optional<robot::WarmUpSweep> sweep;
    if (o.warm_up && !(sweep = serve::make_sweep(*r.source, r.config)))
        throw Error("--warm-up", "this source has no head to sweep");
    const auto res = robot::dump_frames(*r.source, sweep, TimeNs(o.duration_s * 1e9), o.dump);
    if (res.warm_up_coverage >= 0)
        spdlog::info("robot: warm-up produced {} eye frames; {:.1f}% of the reachable field covered", res.warm_up_frames,
                     100 * res.warm_up_coverage);
    spdlog::info("robot: wrote {} eye frames to {} (panoview render --frames {})", res.frames, o.dump.string(),
                 o.dump.string());
}

}  // namespace

void run_robot(const RobotOptions& o, std::stop_token stop) {
    if (!(o.fps > 0 && o.fps <= 240)) throw Error("--fps", "must be in (0, 240]");
    if (!(o.encoder_hz > 0 && o.encoder_hz <= 1000)) throw Error("--encoder-hz", "must be in (0, 1000]");
    if (!o.dump.empty()) return dump_robot(o);
    const auto [host, port] = net::parse_address(o.listen);
    Robot r = make_robot(o, monotonic_now_ns());
    serve::RobotServerConfig cfg;
    cfg.endpoint.host = host;
    cfg.endpoint.port = port;
    cfg.endpoint.link = o.link;
    cfg.endpoint.jpeg_quality = o.jpeg_quality;
    cfg.endpoint.min_jpeg_quality = o.min_jpeg_quality;
    cfg.endpoint.fec_ratio = o.fec;
    cfg.endpoint.fec_max_ratio = o.fec_max;
    cfg.endpoint.rate_control = o.rate_control;
    cfg.endpoint.encoding = o.raw ? net::ImageEncoding::RawBgr : net::ImageEncoding::Jpeg;
    cfg.duration_ns = TimeNs(o.duration_s * 1e9);
    cfg.once = o.once;
    cfg.warm_up = o.warm_up;
    cfg.sweep = serve::make_sweep(*r.source, r.config);
    cfg.on_listening = o.on_listening;
    cfg.on_truth = o.on_truth;
    if (parse_depth_mode(o.depth) == DepthMode::Stereo) {
        if (o.depth_every < 1) throw Error("--depth-every", "must be at least 1");
        robot::StereoDepthConfig sd;
        sd.every = o.depth_every;
        cfg.stereo_depth = sd;
    }
    serve::RobotServer server(*r.source, cfg);
    const auto summary = server.run(stop);
    // The exit status tells the truth: a run that served nobody, or had nothing to serve.
    if (const std::string why = summary.failure(); !why.empty()) throw Error("robot", why);
}

void add_link_options(CLI::App* c, net::LinkConfig& l, const std::string& dir) {
    c->add_option("--link-delay-ms", l.delay_ms, "emulated one-way delay " + dir)->capture_default_str();
    c->add_option("--link-jitter-ms", l.jitter_ms, "emulated delay jitter (SD) " + dir)->capture_default_str();
    c->add_option("--link-loss", l.loss, "emulated datagram loss probability " + dir)->capture_default_str();
    c->add_option("--link-bandwidth-mbps", l.bandwidth_mbps, "emulated bandwidth cap " + dir + " (0 = none)")
        ->capture_default_str();
}

void add_stream_options(CLI::App* c, RobotOptions& r) {
    c->add_option("--fps", r.fps, "the cameras' frame rate")->capture_default_str();
    c->add_option("--fec", r.fec, "error correction: recovery datagrams per frame datagram, 0 (none) to 1")
        ->check(CLI::Range(0.0, 1.0))
        ->capture_default_str();
    c->add_option("--fec-max", r.fec_max, "error correction rises with the loss reported, up to this (<= --fec: fixed)")
        ->check(CLI::Range(0.0, 1.0))
        ->capture_default_str();
    c->add_flag("--rate-control,!--no-rate-control", r.rate_control,
                "skip frames instead of queueing them when the link is slower than the cameras")
        ->capture_default_str();
    c->add_option("--robot-config,--config", r.config, "robot description JSON (default assets/robots/icub.json)");
    c->add_option("--depth", r.depth,
                  "range images with the frames: off, stereo (each stereo pair matched here) or true (the simulator's)")
        ->check(CLI::IsMember({"off", "stereo", "true"}))
        ->capture_default_str();
    c->add_option("--depth-every", r.depth_every, "--depth stereo: match every Nth pair (the frames between keep the last)")
        ->capture_default_str();
}

void add_robot_command(CLI::App& app, std::stop_token stop) {
    auto r = std::make_shared<RobotOptions>();
    CLI::App* rc = app.add_subcommand("robot", "Run the robot side: listen, stream stereo frames and head state");
    rc->add_option("--listen", r->listen, "HOST:PORT to listen on (TCP and UDP)")->capture_default_str();
    rc->add_option("--source", r->source, "sim (the simulated iCub), yarp (a real iCub or iCub_SIM), frames (a frame directory) or video")
        ->capture_default_str();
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
    rc->add_option("--encoder-hz", r->encoder_hz, "head state rate")->capture_default_str();
    rc->add_option("--duration", r->duration_s, "seconds to run (0 = until interrupted)")->capture_default_str();
    rc->add_flag("--once", r->once, "serve one operator: stop when it leaves (--duration is then the deadline)");
    rc->add_option("--jpeg-quality", r->jpeg_quality, "JPEG quality 1..100")->check(CLI::Range(1, 100))->capture_default_str();
    rc->add_option("--min-jpeg-quality", r->min_jpeg_quality,
                   "lowest JPEG quality while the link carries under half the frames (= --jpeg-quality: never lowered)")
        ->check(CLI::Range(1, 100))
        ->capture_default_str();
    rc->add_flag("--raw", r->raw, "send raw BGR instead of JPEG");
    add_stream_options(rc, *r);
    add_link_options(rc, r->link, "robot -> operator");
    rc->callback([r, stop] { run_robot(*r, stop); });
}

}  // namespace panoview::app
