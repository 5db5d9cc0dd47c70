// panoview render: splice a directory of stamped frames and write the HMD view and atlases.
#include <spdlog/spdlog.h>

#include <chrono>
#include <sstream>

#include "commands.hpp"
#include "panoview/core/error.hpp"
#include "panoview/gl/gl.hpp"
#include "panoview/io/camera_yaml.hpp"
#include "panoview/io/frame_index.hpp"
#include "panoview/io/hmd_profile_json.hpp"
#include "panoview/io/image_io.hpp"
#include "panoview/operator/openhmd_pose.hpp"
#include "panoview/renderer/panorama_renderer.hpp"
#include "paths.hpp"

namespace panoview::app {

namespace fs = std::filesystem;

namespace {

struct RenderOptions {
    fs::path frames_dir;
    fs::path index, left_camera, right_camera;
    std::string hmd = "dk2";
    double yaw = 0, pitch = 0, roll = 0;
    std::string mode = "panoramic";
    fs::path out = "panoview-out/hmd.png";
    fs::path atlas_dir;
    std::string atlas_size = "4096x2048";
    std::string stereo_path = "auto";
    double radius = 3.0;
    std::vector<std::string> overlays;
    std::string backend = "spirv";
    long long display_time_ns = -1;
    bool gl_debug = false;
};

void run_render(const RenderOptions& o) {
    const fs::path index = o.index.empty() ? o.frames_dir / "index.csv" : o.index;
    const fs::path lcam = o.left_camera.empty() ? o.frames_dir / "left.yaml" : o.left_camera;
    const fs::path rcam = o.right_camera.empty() ? o.frames_dir / "right.yaml" : o.right_camera;
    const std::array<CameraModel, 2> cameras{io::load_camera_yaml(lcam), io::load_camera_yaml(rcam)};
    const HmdProfile hmd = io::load_hmd_profile(hmd_profile_path(o.hmd));
    const auto records = io::read_frame_index(index);
    const YprDeg view{o.yaw, o.pitch, o.roll};
    if (!view.is_finite()) throw Error("render", "HMD orientation must be finite");

    gl::HeadlessContext::Options copts;
    if (o.gl_debug) copts.debug = true;
    gl::HeadlessContext ctx(copts);
    spdlog::info("GL driver ({}): {}", ctx.platform(), ctx.info().summary());

    renderer::RendererConfig cfg;
    cfg.atlas = parse_atlas_size(o.atlas_size);
    cfg.sphere_radius_m = o.radius;
    cfg.shader_dir = shader_dir();
    cfg.shader_backend = renderer::parse_shader_backend(o.backend);
    cfg.stereo_path = renderer::parse_stereo_path(o.stereo_path);
    renderer::PanoramaRenderer r(cfg, cameras, hmd);

    TimeNs newest = 0;
    const auto t0 = std::chrono::steady_clock::now();
    for (const auto& rec : records) {
        StampedFrame f;
        f.stamp = rec.stamp;
        try {
            f.image = std::make_shared<Image>(io::read_image(rec.image));
            r.splice(f);
        } catch (const Error& e) {
            throw Error(index.string() + ":" + std::to_string(rec.line), e.what());
        }
        newest = std::max(newest, rec.stamp.capture_time_ns);
    }
    renderer::ViewParams vp;
    vp.hmd = view;
    vp.mode = renderer::parse_view_mode(o.mode);
    vp.display_time_ns = o.display_time_ns >= 0 ? o.display_time_ns : newest;
    vp.overlays = renderer::parse_overlays(o.overlays);
    r.render(vp);
    gl::finish();
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    spdlog::info("spliced {} frames into {}x{} atlases and rendered {} {}x{} ({}) in {:.0f} ms",
                 r.stats().frames_spliced, cfg.atlas.width, cfg.atlas.height, hmd.name, hmd.panel_width_px(),
                 hmd.panel_height_px(), renderer::view_mode_name(vp.mode), ms);

    io::write_image(o.out, r.read_output());
    spdlog::info("wrote {}", o.out.string());
    const fs::path adir = o.atlas_dir.empty() ? o.out.parent_path() : o.atlas_dir;
    for (Eye e : {Eye::Left, Eye::Right}) {
        const fs::path p = adir / (std::string("atlas_") + eye_name(e) + ".png");
        io::write_image(p, r.read_atlas(e));
        spdlog::info("wrote {}", p.string());
    }
}

}  // namespace

void add_render_command(CLI::App& app) {
    auto o = std::make_shared<RenderOptions>();
    CLI::App* c = app.add_subcommand("render", "Splice a directory of stamped frames; write the HMD view and atlases");
    c->add_option("--frames", o->frames_dir, "directory with index.csv, left.yaml, right.yaml")->required();
    c->add_option("--index", o->index, "frame index CSV (default FRAMES/index.csv)");
    c->add_option("--left-camera", o->left_camera, "left camera YAML (default FRAMES/left.yaml)");
    c->add_option("--right-camera", o->right_camera, "right camera YAML (default FRAMES/right.yaml)");
    c->add_option("--hmd", o->hmd, "HMD profile: a name in assets/hmd or a JSON path")->capture_default_str();
    c->add_option("--yaw", o->yaw, "HMD yaw, degrees (positive turns left)")->capture_default_str();
    c->add_option("--pitch", o->pitch, "HMD pitch, degrees (positive looks up)")->capture_default_str();
    c->add_option("--roll", o->roll, "HMD roll, degrees")->capture_default_str();
    c->add_option("--mode", o->mode, "panoramic or direct")->capture_default_str();
    c->add_option("--out", o->out, "HMD image (PNG)")->capture_default_str();
    c->add_option("--atlas-dir", o->atlas_dir, "where atlas_left.png/atlas_right.png go (default: beside --out)");
    c->add_option("--atlas-size", o->atlas_size, "atlas WIDTHxHEIGHT")->capture_default_str();
    add_stereo_path_option(c, o->stereo_path);
    c->add_option("--radius", o->radius, "panorama sphere radius in metres (0 = infinitely far)")->capture_default_str();
    c->add_option("--overlay", o->overlays, "footprint, age (repeatable)")->delimiter(',');
    c->add_option("--shader-backend", o->backend, "spirv or glsl")->capture_default_str();
    c->add_option("--display-time-ns", o->display_time_ns, "display time for the age tint (default: newest frame)");
    c->add_flag("--gl-debug", o->gl_debug, "GL debug context, messages to the log");
    c->callback([o] { run_render(*o); });
}

double parse_predict(const std::string& v) {
    if (v == "auto") return -1;
    if (v == "off") return 0;
    std::size_t used = 0;
    double ms = -1;
    try {
        ms = std::stod(v, &used);
    } catch (const std::exception&) {
        used = 0;
    }
    if (used != v.size() || !(ms >= 0 && ms <= 200))
        throw Error("prediction", "expected auto, off or milliseconds from 0 to 200, got '" + v + "'");
    return ms;
}

namespace {
// A CLI11 check from a parser that throws panoview::Error: the error's message is the check's.
template <typename Parse>
CLI::Validator error_check(Parse parse, const std::string& expected) {
    return CLI::Validator(
        [parse](const std::string& v) {
            try {
                parse(v);
                return std::string();
            } catch (const Error& e) {
                return std::string(e.what());
            }
        },
        expected);
}
}  // namespace

void add_predict_option(CLI::App* c, std::string& predict, const std::string& prefix) {
    c->add_option("--predict", predict,
                  prefix + "render the view for when it is seen: auto (the measured sample-to-present time, plus "
                           "half a refresh in a window), off, or milliseconds")
        ->check(error_check(parse_predict, "auto|off|MS"))
        ->capture_default_str();
}

void add_stereo_path_option(CLI::App* c, std::string& path, const std::string& prefix) {
    c->add_option("--stereo-path", path,
                  prefix + "how the stereo pass finds atlas coordinates: auto (the lens grid on a software "
                           "rasteriser, each pixel's rays on a GPU), grid, per-pixel")
        ->check(error_check(renderer::parse_stereo_path, "auto|grid|per-pixel"))
        ->capture_default_str();
}

void add_info_command(CLI::App& app) {
    struct InfoOptions {
        bool openhmd = false;
        int openhmd_index = -1;
        double refresh_hz = 60;
        fs::path save_hmd;
    };
    auto o = std::make_shared<InfoOptions>();
    CLI::App* c = app.add_subcommand("info", "Print the headless GL driver and the data paths");
    c->add_flag("--openhmd", o->openhmd, "also list OpenHMD's devices and the HMD profile the chosen one reports");
    c->add_option("--openhmd-device", o->openhmd_index, "--openhmd: device index (default: the first real headset)");
    c->add_option("--refresh-hz", o->refresh_hz, "--openhmd: the refresh rate to write (OpenHMD does not report one)")
        ->capture_default_str();
    c->add_option("--save-hmd", o->save_hmd, "--openhmd: write that profile as an HMD profile JSON file (docs/hmd-profiles.md)");
    c->callback([o] {
        if (o->openhmd) {
            for (const auto& d : op::OpenHmdPose::list()) spdlog::info("OpenHMD device {}: {} {} ({})", d.index, d.vendor, d.product, d.path);
            const op::OpenHmdPose headset(o->openhmd_index);
            std::vector<std::string> doubts;
            const HmdDescription desc = op::hmd_description_from_openhmd(headset.display(), o->refresh_hz, &doubts);
            for (const auto& w : doubts) spdlog::warn("{}", w);
            spdlog::info("HMD profile of {}:\n{}", headset.name(), io::hmd_description_json(desc));
            if (!o->save_hmd.empty()) {
                io::save_hmd_description(o->save_hmd, desc);
                spdlog::info("wrote {}", o->save_hmd.string());
            }
        } else if (!o->save_hmd.empty()) {
            throw Error("--save-hmd", "needs --openhmd (the profile comes from the device)");
        }
        gl::HeadlessContext ctx;
        spdlog::info("GL driver ({}): {}", ctx.platform(), ctx.info().summary());
        spdlog::info("max compute invocations per group: {}", ctx.info().max_compute_work_group_invocations);
        spdlog::info("stereo pass (--stereo-path auto): {}",
                     renderer::stereo_path_name(renderer::resolve_stereo_path(renderer::StereoPath::Auto, ctx.info().software)));
        spdlog::info("shaders: {}", shader_dir().string());
        spdlog::info("assets: {}", asset_dir().string());
    });
}

}  // namespace panoview::app
