#include "panoview/net/quality_control.hpp"

#include <algorithm>

namespace panoview::net {

QualityController::QualityController(Config c) : cfg_(c) {
    cfg_.max_quality = std::clamp(cfg_.max_quality, 1, 100);
    cfg_.min_quality = std::clamp(cfg_.min_quality, 1, cfg_.max_quality);
    cfg_.step = std::max(1, cfg_.step);
    quality_ = cfg_.max_quality;
}

void QualityController::on_frame(TimeNs now, bool sent) {
    if (window_from_ < 0 || now < window_from_) window_from_ = now;
    // A window is judged when the first frame after it is offered (that frame opens the next).
    if (now - window_from_ >= cfg_.window_ns && offered_ > 0) {
        const double went = double(sent_) / double(offered_);
        if (went < cfg_.lower_below)
            quality_ = std::max(cfg_.min_quality, quality_ - cfg_.step * (went < cfg_.lower_below / 2 ? 2 : 1));
        else if (went > cfg_.raise_above)
            quality_ = std::min(cfg_.max_quality, quality_ + cfg_.step);
        window_from_ = now;
        offered_ = sent_ = 0;
    }
    ++offered_;
    if (sent) ++sent_;
}

void QualityController::reset() { *this = QualityController(cfg_); }

}  // namespace panoview::net
