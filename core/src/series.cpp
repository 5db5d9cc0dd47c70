#include "panoview/core/series.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

namespace panoview {

void Series::add(double v) {
    if (!std::isfinite(v)) return;
    values_.push_back(v);
    if (values_.size() > window_) values_.pop_front();
    ++count_;
    sum_ += v;
    max_ = count_ == 1 ? v : std::max(max_, v);
}

Series::Summary Series::summary() const {
    Summary s;
    s.count = count_;
    if (!count_) return s;
    s.mean = sum_ / double(count_);
    s.max = max_;
    std::vector<double> v(values_.begin(), values_.end());
    auto pct = [&](double q) {
        const std::size_t k = std::min(v.size() - 1, std::size_t(q * double(v.size() - 1) + 0.5));
        std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(k), v.end());
        return v[k];
    };
    s.p50 = pct(0.5);
    s.p95 = pct(0.95);
    return s;
}

double Series::recent_median(std::size_t n) const {
    if (values_.empty()) return -1;
    const std::size_t k = std::min(n, values_.size());
    std::vector<double> v(values_.end() - std::ptrdiff_t(k), values_.end());
    std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(k / 2), v.end());
    return v[k / 2];
}

}  // namespace panoview
