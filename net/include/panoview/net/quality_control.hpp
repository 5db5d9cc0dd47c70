#pragma once
// The JPEG quality, traded for frames when the link is slow. Rate control
// (net/rate_control.hpp) keeps the link from queueing by skipping frames; into a link that
// carries a fifth of the cameras' frames the operator then sees a new view five times a
// second. Smaller frames go more often: when fewer than half the frames offered over a
// second were sent, the quality steps down (twice as fast below a quarter), never below a
// floor; when nearly all go, it steps back up towards what was asked. As a video call
// lowers its bitrate before its frame rate. Pure (times passed in), so it is tested without
// a network or an encoder.
#include "panoview/core/clock.hpp"

namespace panoview::net {

class QualityController {
public:
    struct Config {
        int max_quality = 85;       ///< what was asked (--jpeg-quality)
        int min_quality = 50;       ///< never below (--min-jpeg-quality; at most max_quality)
        int step = 5;
        double lower_below = 0.5;   ///< of the frames offered in a window, fewer sent: lower
        double raise_above = 0.9;   ///< more sent: raise
        TimeNs window_ns = 1'000'000'000;
    };
    QualityController() : QualityController(Config{}) {}
    explicit QualityController(Config c);

    /// A frame was offered at `now`: `sent`, or skipped for the link's rate.
    void on_frame(TimeNs now, bool sent);
    int quality() const { return quality_; }
    void reset();

private:
    Config cfg_;
    int quality_ = 85;
    TimeNs window_from_ = -1;
    int offered_ = 0, sent_ = 0;
};

}  // namespace panoview::net
