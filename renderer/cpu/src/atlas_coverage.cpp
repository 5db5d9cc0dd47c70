#include "panoview/renderer/cpu/atlas_coverage.hpp"

#include <algorithm>
#include <cmath>

#include "panoview/core/error.hpp"

namespace panoview::renderer {

AtlasCoverage::AtlasCoverage(const AtlasSize& atlas, int cells_x, int cells_y)
    : atlas_(atlas), nx_(cells_x), ny_(cells_y) {
    if (atlas.width <= 0 || atlas.height <= 0) throw Error("atlas coverage", "atlas size must be positive");
    if (cells_x < 1 || cells_y < 1) throw Error("atlas coverage", "needs at least one cell each way");
    cells_.assign(std::size_t(nx_) * ny_, 0);
}

void AtlasCoverage::clear() {
    std::fill(cells_.begin(), cells_.end(), 0);
    marked_ = 0;
    dirty_ = true;
}

void AtlasCoverage::mark_all() {
    std::fill(cells_.begin(), cells_.end(), 1);
    marked_ = cells_.size();
    dirty_ = true;
}

void AtlasCoverage::mark(const TexelRect& r) {
    if (r.w <= 0 || r.h <= 0) return;
    const int x0 = std::clamp(int(std::floor(double(r.x0) * nx_ / atlas_.width)), 0, nx_ - 1);
    const int x1 = std::clamp(int(std::floor(double(r.x0 + r.w - 1) * nx_ / atlas_.width)), 0, nx_ - 1);
    const int y0 = std::clamp(int(std::floor(double(r.y0) * ny_ / atlas_.height)), 0, ny_ - 1);
    const int y1 = std::clamp(int(std::floor(double(r.y0 + r.h - 1) * ny_ / atlas_.height)), 0, ny_ - 1);
    for (int y = y0; y <= y1; ++y)
        for (int x = x0; x <= x1; ++x) set(x, y);
}

void AtlasCoverage::set(int x, int y) {
    std::uint8_t& c = cells_[std::size_t(y) * nx_ + x];
    if (!c) ++marked_, dirty_ = true;
    c = 1;
}

void AtlasCoverage::mark_inside(const PlacedCamera& pc, double radius_m, double r2_limit, double inset_px,
                                const TexelRect& r) {
    if (r.w <= 0 || r.h <= 0 || !pc.camera) return;
    const CameraIntrinsics& K = pc.camera->intrinsics;
    // Cells wholly inside the rectangle (the rest cannot be wholly inside the image).
    const int x0 = int(std::ceil(double(r.x0) * nx_ / atlas_.width));
    const int x1 = int(std::floor(double(r.x0 + r.w) * nx_ / atlas_.width)) - 1;
    const int y0 = std::max(0, int(std::ceil(double(r.y0) * ny_ / atlas_.height)));
    const int y1 = std::min(ny_ - 1, int(std::floor(double(r.y0 + r.h) * ny_ / atlas_.height)) - 1);
    if (x1 < x0 || y1 < y0) return;
    // Camera pixels of the cell corners, two rows at a time, each worked out only when a
    // cell not yet marked needs it (once the atlas is covered, a splice costs little here).
    const int cols = x1 - x0 + 2;
    struct Row {
        std::vector<std::optional<Vec2>> px;
        std::vector<std::uint8_t> done;
        int y = -1;
    };
    Row above{std::vector<std::optional<Vec2>>(std::size_t(cols)), std::vector<std::uint8_t>(std::size_t(cols)), y0};
    Row below{above.px, above.done, y0 + 1};
    auto corner = [&](Row& row, int i) -> const std::optional<Vec2>& {
        if (!row.done[std::size_t(i)]) {
            const Vec2 texel(double(x0 + i) * atlas_.width / nx_, double(row.y) * atlas_.height / ny_);
            row.px[std::size_t(i)] = camera_pixel_for_direction(pc, atlas_direction_from_pixel(atlas_, texel), radius_m, r2_limit);
            row.done[std::size_t(i)] = 1;
        }
        return row.px[std::size_t(i)];
    };
    for (int y = y0; y <= y1; ++y) {
        for (int x = x0; x <= x1; ++x) {
            const int cx = ((x % nx_) + nx_) % nx_, i = x - x0;
            if (cells_[std::size_t(y) * nx_ + cx]) continue;
            const std::optional<Vec2>* c[4] = {&corner(above, i), &corner(above, i + 1), &corner(below, i), &corner(below, i + 1)};
            bool seen = true;
            for (const auto* p : c) seen = seen && p->has_value();
            if (!seen) continue;
            double spread = 0, least = 1e300;
            for (int a = 0; a < 4; ++a) {
                least = std::min(least, image_edge_distance(K, **c[a]));
                for (int b = a + 1; b < 4; ++b) spread = std::max(spread, (**c[a] - **c[b]).norm());
            }
            if (least >= inset_px + spread + 1.0) set(cx, y);
        }
        std::swap(above, below);
        below.y = y + 2;
        std::fill(below.done.begin(), below.done.end(), 0);
    }
}

std::uint32_t AtlasCoverage::count(int x0, int x1, int y0, int y1) const {
    const std::size_t w = std::size_t(nx_) + 1;
    if (dirty_) {  // sums_[(y + 1) * w + x + 1]: marks in columns 0..x, rows 0..y
        sums_.assign(w * (ny_ + 1), 0);
        for (int y = 0; y < ny_; ++y)
            for (int x = 0; x < nx_; ++x)
                sums_[(y + 1) * w + x + 1] = cells_[std::size_t(y) * nx_ + x] + sums_[y * w + x + 1] +
                                             sums_[(y + 1) * w + x] - sums_[y * w + x];
        dirty_ = false;
    }
    return sums_[(y1 + 1) * w + x1 + 1] - sums_[y0 * w + x1 + 1] - sums_[(y1 + 1) * w + x0] + sums_[y0 * w + x0];
}

bool AtlasCoverage::any(double u0, double u1, double v0, double v1) const {
    if (marked_ == 0) return false;
    if (!(u0 <= u1) || !(v0 <= v1)) return true;  // NaN or an inverted box: cannot rule it out
    return marked_in(u0, u1, v0, v1).first > 0;
}

bool AtlasCoverage::all(double u0, double u1, double v0, double v1) const {
    if (marked_ == 0 || !(u0 <= u1) || !(v0 <= v1)) return false;  // (NaN or inverted: cannot vouch for it)
    const auto [marked, cells] = marked_in(u0, u1, v0, v1);
    return marked == cells;
}

std::pair<std::uint64_t, std::uint64_t> AtlasCoverage::marked_in(double u0, double u1, double v0, double v1) const {
    // One cell of margin each way.
    const int y0 = std::clamp(int(std::floor(std::clamp(v0, 0.0, 1.0) * ny_)) - 1, 0, ny_ - 1);
    const int y1 = std::clamp(int(std::floor(std::clamp(v1, 0.0, 1.0) * ny_)) + 1, 0, ny_ - 1);
    int xa = 0, xb = nx_ - 1;  // columns, in unwrapped cell units
    if (u1 - u0 < 1.0) {
        xa = int(std::floor(u0 * nx_)) - 1;
        xb = int(std::floor(u1 * nx_)) + 1;
        if (xb - xa + 1 >= nx_) xa = 0, xb = nx_ - 1;
    }
    // The column range wrapped into [0, nx): one or two pieces.
    const int a = ((xa % nx_) + nx_) % nx_, b = a + (xb - xa);
    const std::uint64_t cells = std::uint64_t(xb - xa + 1) * std::uint64_t(y1 - y0 + 1);
    if (b < nx_) return {count(a, b, y0, y1), cells};
    return {std::uint64_t(count(a, nx_ - 1, y0, y1)) + count(0, b - nx_, y0, y1), cells};
}

}  // namespace panoview::renderer
