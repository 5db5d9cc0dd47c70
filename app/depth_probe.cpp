#include "depth_probe.hpp"

#include "panoview/core/error.hpp"
#include "panoview/gl/gl.hpp"
#include "panoview/io/image_io.hpp"
#include "panoview/robot/scene.hpp"
#include "panoview/robot/stereo_depth.hpp"
#include "panoview/sim/scene_renderer.hpp"
#include "paths.hpp"

namespace panoview::app {

std::vector<RangeProbe> probe_ranges(const std::array<CameraModel, 2>& cams, const std::vector<double>& distances) {
    gl::HeadlessContext ctx;
    const auto photo_path = robot::default_photo_dir() / "graf1.png";
    Image photo;
    try {
        photo = io::read_image(photo_path);
    } catch (const Error& e) {
        throw Error("eval depth probe", std::string(e.what()) + " (install Debian's opencv-doc for the sample photographs)");
    }
    robot::StereoDepth stereo(cams);
    std::vector<RangeProbe> out;
    const Vec3 eye = cams[0].extrinsics.t_head_eye_m;
    for (double d : distances) {
        RangeProbe p;
        p.distance_m = d;
        if (d > 0) {
            // A plane across the whole view, textured (stereo needs texture to match).
            robot::Scene scene;
            const int tex = scene.add_texture(photo);
            scene.add_quad(eye + Vec3(d, 1.2 * d, 0.9 * d), Vec3(0, -2.4 * d, 0), Vec3(0, 0, -1.8 * d), tex, 2, 2);
            sim::SceneRenderer r(scene, cams, shader_dir(), true, 2, true);
            DepthImage truth;
            const Image left = r.render(0, {}, &truth);
            const Image right = r.render(1, {}, nullptr);
            const auto est = stereo.compute(left, right);
            const int cx = truth.width / 2, cy = truth.height / 2;
            p.truth_m = truth.at(cx, cy) * 1e-3;
            for (int y = cy - 10; y <= cy + 10; ++y)
                for (int x = cx - 10; x <= cx + 10; ++x) {
                    ++p.stereo_pixels;
                    if (const std::uint16_t mm = est[0].at(x, y)) p.stereo_m.push_back(mm * 1e-3);
                }
        }
        out.push_back(std::move(p));
    }
    return out;
}

}  // namespace panoview::app
