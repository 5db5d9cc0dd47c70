#include "panoview/net/fec_control.hpp"

#include <algorithm>
#include <cmath>

namespace panoview::net {

FecController::FecController(Config c) : cfg_(c) {
    cfg_.min_ratio = std::max(0.0, cfg_.min_ratio);
    cfg_.max_ratio = std::max(cfg_.min_ratio, cfg_.max_ratio);
    ratio_ = cfg_.min_ratio;
}

void FecController::on_report(TimeNs now, std::uint32_t fragments_ended, std::uint32_t fragments_missing) {
    // Decayed sums: a report weighs by the fragments it counts, and older ones fade.
    const double dt = last_ < 0 ? 0.0 : double(std::max<TimeNs>(0, now - last_));
    last_ = now;
    const double keep = std::exp(-dt / double(cfg_.smoothing_ns));
    ended_ = ended_ * keep + double(fragments_ended);
    missing_ = missing_ * keep + double(std::min(fragments_missing, fragments_ended));
    // Judged only over enough fragments to mean something (a third of a second of pairs:
    // the first report alone read 17 % at 10 % loss).
    if (ended_ < 500) return;
    ratio_ = std::clamp(cfg_.margin * missing(), cfg_.min_ratio, cfg_.max_ratio);
}

void FecController::reset() { *this = FecController(cfg_); }

}  // namespace panoview::net
