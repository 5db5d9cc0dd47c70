#include "panoview/renderer/cpu/depth_span_map.hpp"

#include <algorithm>
#include <array>
#include <cmath>

namespace panoview::renderer {

DepthSpanMap::DepthSpanMap(const AtlasSize& atlas, double sphere_w, int cx, int cy)
    : atlas_(atlas), nx_(std::max(1, cx)), ny_(std::max(1, cy)), sphere_w_(float(sphere_w)) {
    clear();
}

void DepthSpanMap::clear() {
    // Empty (lo > hi): the cell holds the sphere's inverse range alone.
    lo_.assign(std::size_t(nx_) * std::size_t(ny_), 1e30f);
    hi_.assign(lo_.size(), -1e30f);
}

void DepthSpanMap::mark_frame(const PlacedCamera& pc, const DepthImage& d, double near_m) {
    const CameraIntrinsics& K = pc.camera->intrinsics;
    const int f = depth_downscale(d, K.width, K.height);
    if (f == 0) return;
    constexpr int kBlock = 8;
    if (rays_w_ != d.width || rays_h_ != d.height || rays_f_ != f || rays_k_ != &K) {
        rays_.clear();
        for (int by = 0; by < d.height; by += kBlock)
            for (int bx = 0; bx < d.width; bx += kBlock) {
                const double x0 = bx * f - 0.5, y0 = by * f - 0.5, x1 = std::min(bx + kBlock, d.width) * f - 0.5,
                             y1 = std::min(by + kBlock, d.height) * f - 0.5;
                for (const Vec2& px : {Vec2(x0, y0), Vec2(x1, y0), Vec2(x0, y1), Vec2(x1, y1), Vec2((x0 + x1) / 2, (y0 + y1) / 2)})
                    rays_.push_back(unproject_pixel(K, px).normalized());
            }
        rays_w_ = d.width, rays_h_ = d.height, rays_f_ = f, rays_k_ = &K;
    }
    std::size_t block = 0;
    for (int by = 0; by < d.height; by += kBlock)
        for (int bx = 0; bx < d.width; bx += kBlock) {
            double rmin = 1e9, rmax = 0;
            bool unknown = false;
            for (int y = by; y < std::min(by + kBlock, d.height); ++y)
                for (int x = bx; x < std::min(bx + kBlock, d.width); ++x) {
                    const double r = d.at(x, y) * 1e-3;
                    if (r < near_m) {
                        unknown = true;  // the splice keeps the prior there
                        continue;
                    }
                    rmin = std::min(rmin, r);
                    rmax = std::max(rmax, r);
                }
            const Vec3* rays = &rays_[5 * block++];
            if (rmax == 0) continue;  // nothing known: the splice kept the prior surfaces
            // The block's corners and centre, at its nearest and farthest range: each lands in
            // a cell (the neighbours too) that now may hold any of its span, as the atlas
            // keeps it: the inverse distance from the sphere centre.
            float lo = 1e30f, hi = -1e30f;
            std::array<Vec3, 10> points;
            for (int k = 0; k < 5; ++k)
                for (int j = 0; j < 2; ++j) {
                    const Vec3 P = pc.centre_rel_m + (j ? rmax : rmin) * (pc.R_world_cam * rays[k]);
                    points[std::size_t(2 * k + j)] = P;
                    lo = std::min(lo, float(1.0 / P.norm()));
                    hi = std::max(hi, float(1.0 / P.norm()));
                }
            for (const Vec3& P : points) {
                // (No growth here: span() looks a cell further each way.)
                const Vec2 a = atlas_pixel_from_direction(atlas_, P);
                const int cx = int(std::floor(a.x() / atlas_.width * nx_)), cy = int(std::floor(a.y() / atlas_.height * ny_));
                const std::size_t i = std::size_t(std::clamp(cy, 0, ny_ - 1)) * std::size_t(nx_) + std::size_t((cx % nx_ + nx_) % nx_);
                // Marks only grow (a newer frame's surface does not replace an older one's
                // here: the atlas may still hold it next to it); a block with unknown pixels
                // leaves the prior beside its own, the sphere's where the cell held nothing yet.
                const bool empty = lo_[i] > hi_[i];
                const float l = unknown && empty ? std::min(lo, sphere_w_) : lo;
                const float h = unknown && empty ? std::max(hi, sphere_w_) : hi;
                lo_[i] = std::min(lo_[i], l);
                hi_[i] = std::max(hi_[i], h);
            }
        }
}

void DepthSpanMap::mark_sphere(const TexelRect& r) {
    const int x0 = int(std::floor(double(r.x0) / atlas_.width * nx_)), x1 = int(std::floor(double(r.x0 + r.w - 1) / atlas_.width * nx_));
    const int y0 = int(std::floor(double(r.y0) / atlas_.height * ny_)), y1 = int(std::floor(double(r.y0 + r.h - 1) / atlas_.height * ny_));
    for (int y = std::max(y0, 0); y <= std::min(y1, ny_ - 1); ++y)
        for (int x = std::max(x0, 0); x <= std::min(x1, nx_ - 1); ++x) {
            const std::size_t i = std::size_t(y) * std::size_t(nx_) + std::size_t(x);
            if (lo_[i] > hi_[i]) lo_[i] = hi_[i] = sphere_w_;  // (a marked cell keeps its surfaces: the splice keeps them)
        }
}

std::pair<float, float> DepthSpanMap::span(double u0, double u1, double v0, double v1) const {
    int x0 = int(std::floor(u0 * nx_)) - 1, x1 = int(std::floor(u1 * nx_)) + 1;
    const int y0 = std::clamp(int(std::floor(v0 * ny_)) - 1, 0, ny_ - 1), y1 = std::clamp(int(std::floor(v1 * ny_)) + 1, 0, ny_ - 1);
    if (x1 - x0 + 1 >= nx_) x0 = 0, x1 = nx_ - 1;
    float lo = 1e30f, hi = -1e30f;
    for (int y = y0; y <= y1; ++y)
        for (int x = x0; x <= x1; ++x) {
            const std::size_t i = std::size_t(y) * std::size_t(nx_) + std::size_t(((x % nx_) + nx_) % nx_);
            // (A cell nothing was spliced into holds no colour: its depth is not looked at.)
            lo = std::min(lo, lo_[i]);
            hi = std::max(hi, hi_[i]);
        }
    return {lo, hi};
}

}  // namespace panoview::renderer
