#pragma once
// The error-correction ratio, kept to the loss the link shows. A fixed tenth rebuilds every
// frame at 1-2 % datagram loss but loses most at 10 %. The operator reports, with each
// receiver report, the data fragments of the frames that ended and how many of them were
// lost (late ones are not: Reassembler::Counters); the robot smooths that share
// over a couple of seconds and sends `margin` times it in recovery blocks, within
// [min_ratio, max_ratio]. Twice the mean covers a group's spread: a group of 54 fragments
// at 10 % loss loses more than 10 of them (a ratio of 0.19) in about 2 % of frames.
// Pure (times passed in).
#include <cstdint>

#include "panoview/core/clock.hpp"

namespace panoview::net {

class FecController {
public:
    struct Config {
        double min_ratio = 0.1;   ///< --fec: never below (jitter alone makes a tenth pay: docs/network.md)
        double max_ratio = 0.5;   ///< --fec-max: never above
        double margin = 2.0;      ///< recovery blocks per missing fragment
        TimeNs smoothing_ns = 2'000'000'000;
    };
    FecController() : FecController(Config{}) {}
    explicit FecController(Config c);

    void on_report(TimeNs now, std::uint32_t fragments_ended, std::uint32_t fragments_missing);
    double ratio() const { return ratio_; }
    /// The smoothed share of fragments missing (0..1).
    double missing() const { return ended_ > 0 ? missing_ / ended_ : 0.0; }
    void reset();

private:
    Config cfg_;
    double ratio_ = 0.1;
    double ended_ = 0, missing_ = 0;  ///< exponentially decayed sums
    TimeNs last_ = -1;
};

}  // namespace panoview::net
