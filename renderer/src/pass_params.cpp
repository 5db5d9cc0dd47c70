#include "panoview/renderer/pass_params.hpp"

#include <algorithm>
#include <cstring>

namespace panoview::renderer {

double calibrated_r2_limit(const CameraIntrinsics& K) {
    double r2 = 0;
    const int n = 64;
    for (int i = 0; i <= n; ++i) {
        const double t = double(i) / n;
        for (const Vec2& px : {Vec2(t * K.width - 0.5, -0.5), Vec2(t * K.width - 0.5, K.height - 0.5),
                               Vec2(-0.5, t * K.height - 0.5), Vec2(K.width - 0.5, t * K.height - 0.5)}) {
            const Vec3 ray = unproject_pixel(K, px);
            r2 = std::max(r2, (ray.x() * ray.x() + ray.y() * ray.y()) / (ray.z() * ray.z()));
        }
    }
    return r2 * 1.21;  // 10% in radius
}

void store_mat3(const Mat3& m, float out[16]) {
    std::memset(out, 0, 16 * sizeof(float));
    for (int c = 0; c < 3; ++c)
        for (int r = 0; r < 3; ++r) out[c * 4 + r] = static_cast<float>(m(r, c));
    out[15] = 1.0f;
}

void store_stamp(TimeNs t, std::uint32_t out[4]) {
    const auto u = static_cast<std::uint64_t>(std::max<TimeNs>(t, 0));
    out[0] = static_cast<std::uint32_t>(u & 0xffffffffu);
    out[1] = static_cast<std::uint32_t>(u >> 32);
    out[2] = out[3] = 0;
}

LensBlock make_lens_block(const HmdProfile& h, Eye eye) {
    LensBlock b{};
    const Vec2& c = h.lens[int(eye)].centre_m;
    b.centre_scale[0] = float(c.x());
    b.centre_scale[1] = float(c.y());
    b.centre_scale[2] = float(h.viewport_width_m / h.eye_width_px);
    b.centre_scale[3] = float(h.viewport_height_m / h.eye_height_px);
    for (int i = 0; i < 4; ++i) b.k[i] = float(h.distortion_k[i]);
    for (int i = 0; i < 3; ++i) b.aberration[i] = float(h.aberration[i]);
    b.aberration[3] = float(h.warp_scale_m);
    b.screen[0] = float(h.eye_to_screen_m);
    return b;
}

CameraBlock make_camera_block(const PlacedCamera& pc, double radius, double feather_px, double r2_limit,
                              bool has_frame) {
    CameraBlock b{};
    const CameraIntrinsics& K = pc.camera->intrinsics;
    store_mat3(pc.R_world_cam.transpose(), b.R_cam_world);
    b.centre[0] = float(pc.centre_rel_m.x());
    b.centre[1] = float(pc.centre_rel_m.y());
    b.centre[2] = float(pc.centre_rel_m.z());
    b.centre[3] = float(std::max(radius, 0.0));
    b.focal_centre[0] = float(K.fx);
    b.focal_centre[1] = float(K.fy);
    b.focal_centre[2] = float(K.cx);
    b.focal_centre[3] = float(K.cy);
    b.k[0] = float(K.k1);
    b.k[1] = float(K.k2);
    b.k[2] = float(K.p1);
    b.k[3] = float(K.p2);
    b.k3_size[0] = float(K.k3);
    b.k3_size[1] = float(K.width);
    b.k3_size[2] = float(K.height);
    b.k3_size[3] = float(feather_px);
    b.limits[0] = float(r2_limit);
    b.limits[1] = has_frame ? 1.0f : 0.0f;
    return b;
}

}  // namespace panoview::renderer
