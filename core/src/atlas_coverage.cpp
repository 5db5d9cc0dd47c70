#include "panoview/core/atlas_coverage.hpp"

#include <algorithm>
#include <cmath>

#include "panoview/core/error.hpp"

namespace panoview {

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
        for (int x = x0; x <= x1; ++x) {
            std::uint8_t& c = cells_[std::size_t(y) * nx_ + x];
            if (!c) ++marked_, dirty_ = true;
            c = 1;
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
    if (b < nx_) return count(a, b, y0, y1) > 0;
    return count(a, nx_ - 1, y0, y1) > 0 || count(0, b - nx_, y0, y1) > 0;
}

}  // namespace panoview
