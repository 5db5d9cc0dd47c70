#include "panoview/renderer/cpu/direct_lens_grid.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "panoview/core/error.hpp"

namespace panoview::renderer {
namespace {

// A pixel this close to the image border (camera px) counts as neither inside nor
// outside: the shader decides it in floats, so such cells stay exact.
constexpr double kBorderEps = 0.01;

struct Ray {
    Vec3 view;                 // the eye ray in the view (REP-103, not normalised)
    std::optional<Vec2> cam;   // the camera pixel, where seen
};

}  // namespace

std::optional<Vec2> direct_camera_pixel(const HmdProfile& hmd, Eye eye, const Vec2& panel_px, int channel,
                                        const Mat3& R_world_view, const PlacedCamera& pc, double r2_limit) {
    const Vec2 t = lens_tangent(hmd, eye, panel_px, channel);
    return camera_pixel_for_direction(pc, R_world_view * Vec3(1.0, -t.x(), t.y()), 0.0, r2_limit);
}

DirectLensGrid make_direct_lens_grid(const HmdProfile& hmd, Eye eye, int cell_px, const Mat3& R_world_view,
                                     const PlacedCamera& pc, double r2_limit, const AtlasSize& atlas,
                                     double max_error_px, double max_error_texels) {
    if (cell_px < 4) throw Error("direct lens grid", "cell size must be at least 4 pixels");
    if (hmd.eye_width_px <= 0 || hmd.eye_height_px <= 0) throw Error("direct lens grid", "eye viewport is empty");
    if (!pc.camera) throw Error("direct lens grid", "no camera placed");
    const CameraIntrinsics& K = pc.camera->intrinsics;
    const int w = hmd.eye_width_px, h = hmd.eye_height_px;
    DirectLensGrid g;
    g.cell_px = cell_px;
    g.cols = (w + cell_px - 1) / cell_px;
    g.rows = (h + cell_px - 1) / cell_px;
    const int stride = g.stride(), nv = stride * (g.rows + 1);
    auto x_of = [&](int i) { return std::min(i * cell_px, w); };
    auto y_of = [&](int j) { return std::min(j * cell_px, h); };
    // Without chromatic aberration the pass looks up once, along the green ray.
    const bool chromatic = hmd.has_aberration();
    const std::array<int, 3> channel = chromatic ? std::array<int, 3>{0, 1, 2} : std::array<int, 3>{1, 1, 1};
    const int channels = chromatic ? 3 : 1;
    // One lens evaluation per pixel: a channel's tangent is the green one scaled by its
    // aberration factor (lens_tangent's model). The camera placed in the eye's frame, so
    // that eye rays project without a rotation to the world first (radius 0: directions).
    const double ab_g = hmd.aberration[1];
    const std::array<double, 3> ab_ratio{hmd.aberration[channel[0]] / ab_g, 1.0, hmd.aberration[channel[2]] / ab_g};
    PlacedCamera pc_eye = pc;
    pc_eye.R_world_cam = R_world_view.transpose() * pc.R_world_cam;
    auto rays_of = [&](const Vec2& panel, std::array<Ray, 3>& out) {
        const Vec2 tg = lens_tangent(hmd, eye, panel, 1);
        for (int c = 0; c < channels; ++c) {
            const Vec2 t = tg * ab_ratio[c];
            const Vec3 eye_ray(1.0, -t.x(), t.y());
            out[c] = {R_world_view * eye_ray, camera_pixel_for_direction(pc_eye, eye_ray, 0.0, r2_limit)};
        }
        for (int c = channels; c < 3; ++c) out[c] = out[0];
    };
    const AtlasSize unit{1, 1};

    // The vertices.
    std::vector<std::array<Ray, 3>> vr(static_cast<std::size_t>(nv));
    g.vertices.resize(std::size_t(nv));
    for (int j = 0; j <= g.rows; ++j)
        for (int i = 0; i <= g.cols; ++i) {
            const std::size_t k = std::size_t(j * stride + i);
            const Vec2 p(x_of(i), y_of(j));
            rays_of(p, vr[k]);
            g.vertices[k].panel_px[0] = float(p.x());
            g.vertices[k].panel_px[1] = float(p.y());
        }

    constexpr float kInf = std::numeric_limits<float>::infinity();
    for (int j = 0; j < g.rows; ++j)
        for (int i = 0; i < g.cols; ++i) {
            const int X0 = x_of(i), X1 = x_of(i + 1), Y0 = y_of(j), Y1 = y_of(j + 1);
            const std::size_t k00 = std::size_t(j * stride + i), k10 = k00 + 1, k01 = k00 + std::size_t(stride),
                              k11 = k01 + 1;
            const std::array<Ray, 3>* corner[4] = {&vr[k00], &vr[k10], &vr[k01], &vr[k11]};
            // Camera coordinates interpolate only between corners the camera sees.
            bool all_seen = true;
            for (const auto* v : corner)
                for (int c = 0; c < channels; ++c) all_seen = all_seen && (*v)[c].cam.has_value();
            bool all_in = true, all_out = true;
            double err_cam = all_seen ? 0.0 : kInf, err_view = 0;
            float clear_in = kInf, clear_out = kInf;
            std::array<Ray, 3> rays;
            for (int y = Y0; y < Y1; ++y)
                for (int x = X0; x < X1; ++x) {
                    const Vec2 p(x + 0.5, y + 0.5);
                    const double s = (p.x() - X0) / (X1 - X0), t = (p.y() - Y0) / (Y1 - Y0);
                    // The two triangles the pass draws, (c00, c10, c11) and (c00, c11, c01).
                    const std::array<double, 4> wt = s >= t ? std::array<double, 4>{1 - s, s - t, 0, t}
                                                            : std::array<double, 4>{1 - t, 0, t - s, s};
                    rays_of(p, rays);
                    for (int c = 0; c < channels; ++c) {
                        const Ray& r = rays[c];
                        const double e = r.cam ? image_edge_distance(K, *r.cam) : -1e9;
                        if (c == 1 || channels == 1) {  // the outline follows the green ray
                            if (r.cam) clear_in = std::min(clear_in, float(e)), clear_out = std::min(clear_out, float(-e));
                        }
                        all_in = all_in && r.cam && e > kDirectEdgeRampPx + kBorderEps;
                        all_out = all_out && !(r.cam && e > -kBorderEps);
                        if (!(err_cam <= max_error_px)) continue;  // already too far (or unseen) for camera coordinates
                        if (!r.cam) {
                            err_cam = kInf;
                            continue;
                        }
                        Vec2 interp = Vec2::Zero();
                        for (int q = 0; q < 4; ++q) interp += wt[q] * *(*corner[q])[c].cam;
                        err_cam = std::max(err_cam, (interp - *r.cam).norm());
                    }
                }
            // The unseen grid's coordinates, checked where LensGrid checks the same
            // interpolation for the panoramic pass: the cell's centre and edge midpoints.
            std::array<Vec2, 4> view_uv;
            for (int q = 0; q < 4; ++q) view_uv[q] = atlas_pixel_from_direction(unit, (*corner[q])[1].view);
            constexpr double kCheck[5][2] = {{0.5, 0.5}, {0.5, 0.0}, {0.5, 1.0}, {0.0, 0.5}, {1.0, 0.5}};
            for (const auto& [s, t] : kCheck) {
                rays_of(Vec2(X0 + s * (X1 - X0), Y0 + t * (Y1 - Y0)), rays);
                const Vec2 exact = atlas_pixel_from_direction(unit, rays[1].view);
                const std::array<double, 4> wt = s >= t ? std::array<double, 4>{1 - s, s - t, 0, t}
                                                        : std::array<double, 4>{1 - t, 0, t - s, s};
                Vec2 interp = Vec2::Zero();
                for (int q = 0; q < 4; ++q) {
                    Vec2 uv = view_uv[q];
                    uv.x() -= std::round(uv.x() - view_uv[0].x());  // the short way across the seam
                    interp += wt[q] * uv;
                }
                double du = interp.x() - exact.x();
                du -= std::round(du);
                const double lat = (0.5 - exact.y()) * kPi;
                err_view = std::max(err_view, std::hypot(du * atlas.width * std::cos(lat), (interp.y() - exact.y()) * atlas.height));
            }
            const bool cam_ok = err_cam <= max_error_px, view_ok = err_view <= max_error_texels;
            const std::uint32_t cell = std::uint32_t(k00);
            // What each kind interpolates: inside cells camera coordinates, outside cells
            // view coordinates (and camera ones too where the outline makes them border
            // cells), border cells both.
            const bool inside = all_in && cam_ok, outside = !inside && all_out && view_ok;
            const bool border = !inside && !outside && cam_ok && view_ok;
            if (inside) {
                g.inside.push_back(cell);
                g.inside_clearance_px.push_back(clear_in);
            } else if (outside) {
                g.outside.push_back(cell);
                g.outside_clearance_px.push_back(clear_out);
                g.outside_interpolates.push_back(cam_ok);
            } else if (border) {
                g.border.push_back(cell);
            } else {
                g.exact.push_back(cell);
            }
            if (inside || border) g.max_error_px = std::max(g.max_error_px, err_cam);
            if (outside || border) g.max_error_texels = std::max(g.max_error_texels, err_view);
        }

    // Camera coordinates in the vertices, view coordinates beside the outline's camera pixel.
    g.camera.assign(4 * std::size_t(nv), 0.0f);
    for (std::size_t k = 0; k < std::size_t(nv); ++k) {
        LensGridVertex& v = g.vertices[k];
        float* uv[3] = {v.uv_r, v.uv_g, v.uv_b};
        for (int c = 0; c < 3; ++c) {
            const std::optional<Vec2>& cam = vr[k][c].cam;
            uv[c][0] = cam ? float((cam->x() + 0.5) / K.width) : 0.0f;
            uv[c][1] = cam ? float((cam->y() + 0.5) / K.height) : 0.0f;
        }
        if (const auto& cam = vr[k][1].cam) {
            g.camera[4 * k] = float(cam->x());
            g.camera[4 * k + 1] = float(cam->y());
        }
        const Vec2 view = atlas_pixel_from_direction(unit, vr[k][1].view);
        g.camera[4 * k + 2] = float(view.x());
        g.camera[4 * k + 3] = float(view.y());
    }
    return g;
}

}  // namespace panoview::renderer
