#pragma once
// Options of panoview robot, operator and sim, shared with the commands that run them
// in-process (panoview eval).
#include <filesystem>
#include <functional>
#include <optional>
#include <stop_token>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "panoview/net/link_emulator.hpp"
#include "panoview/operator/compositor.hpp"
#include "panoview/robot/video_source.hpp"
#include "panoview/robot/yarp_robot.hpp"

namespace panoview::app {

namespace fs = std::filesystem;

struct RobotOptions {
    std::string listen = "127.0.0.1:7800";
    std::string source = "sim";
    fs::path config;  ///< robot description (default assets/robots/icub.json)
    fs::path frames = "assets/demo";
    fs::path scene;   ///< glTF/OBJ; default the built-in room
    double scene_scale = 1.0;
    double fps = 30;
    double encoder_hz = 100;
    double duration_s = 0;
    bool once = false;  ///< stop when the operator that connected leaves
    int jpeg_quality = 85;
    int min_jpeg_quality = 50;  ///< lowered to, at most, while the link carries under half the frames
    /// Recovery blocks per frame fragment (docs/network.md): a tenth costs a tenth more
    /// bandwidth and turns 1 % datagram loss from a third of the frames lost to almost none.
    double fec = 0.1;
    double fec_max = 0.5;  ///< the ratio follows the loss the operator reports, up to this
    bool rate_control = true;  ///< skip frames when the operator's reports show the link queueing
    bool raw = false;
    bool warm_up = false;
    fs::path dump;    ///< offline: write frames here instead of serving them
    robot::VideoSourceConfig video;
    robot::YarpRobotConfig yarp;
    int yarp_wire = 4;
    std::string yarp_carrier = "tcp";
    bool yarp_listen = false, yarp_moves = false, yarp_free_eyes = false, yarp_head_v1 = false;
    bool yarp_read_only = false, yarp_no_torso = false;
    double yarp_stamp_offset_ms = 0;
    fs::path left_camera, right_camera;
    std::function<void(std::uint16_t)> on_listening;  ///< told the bound port (panoview sim)
    /// In-process users (panoview eval): the simulated head's true orientation, each loop,
    /// with the time it is true at.
    std::function<void(TimeNs, const YprDeg&)> on_truth;
    std::string mechanics;  ///< "stock" or "direct"; empty: the robot config's
    double encoder_offset_ms = 0;  ///< simulator: encoder stamps this much off the truth
    /// Simulator: encoder noise (Gaussian SD) and quantisation step; < 0 keeps the robot
    /// configuration's.
    double encoder_noise_deg = -1;
    double encoder_quantum_deg = -1;
    /// Range images with the frames (docs/depth.md): off, stereo (the pair matched here),
    /// true (the simulator's own).
    std::string depth = "off";
    int depth_every = 1;  ///< --depth stereo: match every Nth pair
    net::LinkConfig link;
};

struct OperatorOptions {
    std::string connect = "127.0.0.1:7800";
    double duration_s = 10;
    /// End once this many eye frames arrived (without --render) or were spliced (with it);
    /// 0: run for the duration, which is otherwise the deadline.
    std::uint64_t until_frames = 0;
    double command_hz = 30;
    double sweep_yaw_deg = 0;
    double sweep_hz = 0.2;
    // Headless display loop (the compositor core): render what arrives, write it.
    fs::path render_dir;
    std::string hmd = "dk2";
    std::string mode = "panoramic";
    std::string motion = "freeform";
    double amplitude_deg = 30, period_s = 8;
    fs::path track;
    int record_every = 15;
    bool hot_reload = false;
    bool window = false;
    bool window_fallback = false;  ///< a window was not asked for: headless if none opens
    int monitor = -1;
    bool openhmd = false;
    int openhmd_index = -1;
    double refresh_hz = 0;  ///< 0: the profile's (an OpenHMD profile: the monitor's, else 60 Hz)
    bool desk = false;
    bool status = true;
    fs::path video;  ///< --render: also write a video (every Nth refresh) through OpenCV
    double splice_budget_ms = -1;
    std::string predict = "auto";  ///< parse_predict: auto, off, or milliseconds
    std::vector<std::string> overlays{"footprint"};
    fs::path record;  ///< --render: record the run here (docs/recording.md)
    std::string atlas_size = "4096x2048";
    std::string stereo_path = "auto";  ///< renderer::StereoPath
    std::string depth = "off";         ///< not off: the depth-aware panorama (whatever depth the robot sends)
    double sway_cm = 0;                ///< scripted motions: the head sways this far sideways (6-DoF)
    std::string xr = "none";            ///< "openxr": an OpenXR runtime drives the display (docs/openxr.md)
    std::string xr_layers = "projection";  ///< xr::LayerMode
    bool xr_validation = false;         ///< load the Khronos validation layer
    std::optional<net::LinkConfig> robot_link;  ///< panoview sim: the other direction, for the summary
    std::function<void(const op::DisplayFrame&)> on_frame;   ///< in-process users (panoview eval)
    /// In-process users (panoview eval): every view_every-th displayed picture (RGBA, top
    /// row first) with its display-loop index, copied back without stalling the loop;
    /// called on the display thread a refresh or two later, so keep it brief.
    std::function<void(std::uint64_t, const Image&)> on_view;
    int view_every = 1;
    std::function<void(const FrameStamp&)> on_spliced;
    std::function<void(const op::LatencyLog&)> on_finish;
    bool warm_up = false;
    fs::path dump;
    net::LinkConfig link;
};

struct SimOptions {
    RobotOptions robot;
    OperatorOptions op;
    bool headless = false;
    bool no_video = false;
};

/// panoview robot: serves until `stop` (or --duration); throws panoview::Error when it
/// served no operator or had no frame to serve.
void run_robot(const RobotOptions& o, std::stop_token stop);
/// panoview operator: the display loop (--render) or a plain receiver.
void run_operator(const OperatorOptions& o, std::stop_token stop);
/// Robot, emulated link and operator in one process (panoview sim).
void run_sim(SimOptions s, std::stop_token stop);

// Option groups, each declared once and shared by the commands that take them.
/// --link-delay-ms, --link-jitter-ms, --link-loss, --link-bandwidth-mbps; `dir` says which way.
void add_link_options(CLI::App* c, net::LinkConfig& l, const std::string& dir);
/// The robot's stream: --fps, --fec, --fec-max, --rate-control, --robot-config.
void add_stream_options(CLI::App* c, RobotOptions& r);
/// The display loop's: HMD, pose, mode, overlays, recording, prediction, window; help
/// texts prefixed by `prefix`.
void add_display_options(CLI::App* c, OperatorOptions& o, const std::string& prefix);

}  // namespace panoview::app
