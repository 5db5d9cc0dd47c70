#pragma once
// The distribution of one quantity over a run: count, mean and maximum of every value,
// median and 95th percentile of the newest `window` (bounded memory), and the median of
// the most recent few (for live displays). Used by the link statistics and the latency log.
#include <cstddef>
#include <cstdint>
#include <deque>

namespace panoview {

class Series {
public:
    explicit Series(std::size_t window = 20000) : window_(window ? window : 1) {}
    void add(double v);  ///< non-finite values are ignored
    struct Summary {
        std::uint64_t count = 0;
        double mean = 0, p50 = -1, p95 = -1, max = -1;
    };
    Summary summary() const;
    /// Median of the newest `n` values; -1 if none.
    double recent_median(std::size_t n = 64) const;

private:
    std::size_t window_;
    std::deque<double> values_;
    std::uint64_t count_ = 0;
    double sum_ = 0, max_ = -1;
};

}  // namespace panoview
