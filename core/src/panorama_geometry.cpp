#include "panoview/core/panorama_geometry.hpp"

#include <algorithm>
#include <cmath>

namespace panoview {

Vec2 atlas_pixel_from_direction(const AtlasSize& a, const Vec3& dir) {
    const Vec2 ll = lon_lat_from_direction(dir);
    return {a.width * (0.5 - ll.x() / (2 * kPi)), a.height * (0.5 - ll.y() / kPi)};
}

Vec3 atlas_direction_from_pixel(const AtlasSize& a, const Vec2& px) {
    const double lon = (0.5 - px.x() / a.width) * 2 * kPi;
    const double lat = (0.5 - px.y() / a.height) * kPi;
    return direction_from_lon_lat(lon, lat);
}

Vec3 sphere_direction(const Vec3& o, const Vec3& ray, double radius) {
    const Vec3 d = ray.normalized();
    if (!(radius > 0)) return d;
    // |o + s d| = radius, s > 0; o lies inside the sphere, so the larger root is the one.
    const double b = o.dot(d);
    const double c = o.squaredNorm() - radius * radius;
    const double disc = std::max(0.0, b * b - c);
    const double s = -b + std::sqrt(disc);
    return (o + s * d).normalized();
}

PlacedCamera place_camera(const CameraModel& cam, const YprDeg& head) {
    const Mat3 R_world_head = rotation_from_ypr(head);
    const Mat3 R_head_eye = rotation_from_ypr(cam.extrinsics.R_head_eye_deg);
    PlacedCamera pc;
    pc.camera = &cam;
    pc.R_world_cam = R_world_head * R_head_eye * T_cv_rep().transpose();
    pc.centre_rel_m = R_world_head * cam.extrinsics.t_head_eye_m - cam.extrinsics.t_head_eye_m;
    return pc;
}

std::optional<Vec2> camera_pixel_for_direction(const PlacedCamera& pc, const Vec3& dir, double radius,
                                               double r2_limit) {
    const Vec3 p_world = radius > 0 ? Vec3(radius * dir.normalized() - pc.centre_rel_m) : Vec3(dir);
    const Vec3 p = pc.R_world_cam.transpose() * p_world;
    if (p.z() > 1e-12 && (p.x() * p.x() + p.y() * p.y()) > r2_limit * p.z() * p.z()) return std::nullopt;
    return project_point(pc.camera->intrinsics, p);
}

Vec3 direction_for_camera_pixel(const PlacedCamera& pc, const Vec2& px, double radius) {
    const Vec3 ray = pc.R_world_cam * unproject_pixel(pc.camera->intrinsics, px);
    return sphere_direction(pc.centre_rel_m, ray, radius);
}

Footprint atlas_footprint(const AtlasSize& a, const PlacedCamera& pc, double radius, int pad, double near_radius) {
    const CameraIntrinsics& K = pc.camera->intrinsics;
    // Sample the image border densely: the footprint's extremes in lat and lon lie on
    // it unless a pole is inside the image, which is tested separately.
    constexpr int kPerEdge = 48;
    std::array<Vec2, 4 * kPerEdge> border;
    const double W = K.width - 0.5, H = K.height - 0.5;
    for (int i = 0; i < kPerEdge; ++i) {
        const double t = double(i) / kPerEdge;
        border[4 * i + 0] = {-0.5 + t * (W + 0.5), -0.5};
        border[4 * i + 1] = {W, -0.5 + t * (H + 0.5)};
        border[4 * i + 2] = {W - t * (W + 0.5), H};
        border[4 * i + 3] = {-0.5, H - t * (H + 0.5)};
    }
    const Vec3 centre_dir = direction_for_camera_pixel(pc, {K.cx, K.cy}, radius);
    const double lon0 = lon_lat_from_direction(centre_dir).x();
    double lat_min = 1e9, lat_max = -1e9, dlon_min = 1e9, dlon_max = -1e9;
    // With depth, a surface may lie anywhere from near_radius to infinitely far: parallax
    // moves its texels by up to the camera's offset seen from near_radius, so the nearest,
    // the sphere and infinity bound it.
    const bool with_near = near_radius > 0 && (radius <= 0 || near_radius < radius);
    const double radii[3] = {radius, near_radius, 0.0};
    const int n_radii = with_near ? 3 : 1;
    for (int k = 0; k < n_radii; ++k)
        for (const Vec2& px : border) {
            const Vec2 ll = lon_lat_from_direction(direction_for_camera_pixel(pc, px, radii[k]));
            lat_min = std::min(lat_min, ll.y());
            lat_max = std::max(lat_max, ll.y());
            double d = ll.x() - lon0;  // longitude relative to the centre, unwrapped
            d = std::remainder(d, 2 * kPi);
            dlon_min = std::min(dlon_min, d);
            dlon_max = std::max(dlon_max, d);
        }
    auto inside_image = [&](const Vec3& dir) {
        for (int k = 0; k < n_radii; ++k) {
            const auto px = camera_pixel_for_direction(pc, dir, radii[k]);
            if (px && px->x() >= -0.5 && px->y() >= -0.5 && px->x() <= W && px->y() <= H) return true;
        }
        return false;
    };
    const bool north = inside_image(Vec3::UnitZ());
    const bool south = inside_image(-Vec3::UnitZ());

    auto row_of = [&](double lat) { return (0.5 - lat / kPi) * a.height; };
    int y0 = static_cast<int>(std::floor(row_of(north ? kPi / 2 : lat_max))) - pad;
    int y1 = static_cast<int>(std::ceil(row_of(south ? -kPi / 2 : lat_min))) + pad;
    y0 = std::clamp(y0, 0, a.height);
    y1 = std::clamp(y1, 0, a.height);
    Footprint fp;
    auto add = [&fp](TexelRect r) { fp.rects[fp.count++] = r; };
    if (y1 <= y0) return fp;

    if (north || south || dlon_max - dlon_min >= 2 * kPi - 1e-9) {
        add({0, y0, a.width, y1 - y0});
        return fp;
    }

    // Columns grow as longitude falls: the left edge belongs to the largest longitude.
    auto col_of = [&](double lon) { return (0.5 - lon / (2 * kPi)) * a.width; };
    int x0 = static_cast<int>(std::floor(col_of(lon0 + dlon_max))) - pad;
    int x1 = static_cast<int>(std::ceil(col_of(lon0 + dlon_min))) + pad;
    if (x1 - x0 >= a.width) {
        add({0, y0, a.width, y1 - y0});
        return fp;
    }
    // Wrap into [0, width) and split at the seam.
    const int shift = static_cast<int>(std::floor(double(x0) / a.width)) * a.width;
    x0 -= shift;
    x1 -= shift;
    if (x1 <= a.width) {
        add({x0, y0, x1 - x0, y1 - y0});
    } else {
        add({x0, y0, a.width - x0, y1 - y0});
        add({0, y0, x1 - a.width, y1 - y0});
    }
    return fp;
}

TexelRect bounding_rect(const std::vector<TexelRect>& rects) {
    if (rects.empty()) return {};
    int x0 = rects.front().x0, y0 = rects.front().y0, x1 = x0, y1 = y0;
    for (const TexelRect& r : rects) {
        x0 = std::min(x0, r.x0);
        y0 = std::min(y0, r.y0);
        x1 = std::max(x1, r.x0 + r.w);
        y1 = std::max(y1, r.y0 + r.h);
    }
    return {x0, y0, x1 - x0, y1 - y0};
}

}  // namespace panoview
