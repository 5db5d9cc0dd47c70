#include "panoview/sim/simulated_robot.hpp"

#include <fmt/format.h>

#include "panoview/core/error.hpp"

namespace panoview::sim {

SimulatedRobot::SimulatedRobot(const SimConfig& cfg, const robot::Scene& scene, const std::filesystem::path& dir,
                               TimeNs start)
    : cfg_(cfg), head_(cfg.guard, cfg.mechanics, cfg.encoders, start), renderer_(scene, cfg.cameras, dir, cfg.distort, 2, cfg.true_depth),
      next_exposure_(start) {
    if (!(cfg_.fps > 0 && cfg_.fps <= 240)) throw Error("simulated robot", "frame rate must be in (0, 240]");
}

bool SimulatedRobot::command(const YprDeg& target, TimeNs now) { return head_.command(target, now); }

YprDeg SimulatedRobot::encoder_reading_at(TimeNs t) const {
    if (recent_samples_.empty()) return head_.actual_at(t);
    return interpolate_at(recent_samples_.begin(), recent_samples_.end(), t,
                          [](const robot::EncoderSample& s) { return s.time_ns; },
                          [](const robot::EncoderSample& s) { return s.ypr; });
}

void SimulatedRobot::advance_to(TimeNs now, std::vector<StampedFrame>& frames,
                                std::vector<robot::EncoderSample>& states) {
    const TimeNs period = TimeNs(1e9 / cfg_.fps);
    // A camera whose consumer fell behind drops frames rather than queueing them: when
    // more than one period late (rendering slower than real time), skip to the newest.
    if (now - next_exposure_ > period) {
        const TimeNs skip = (now - next_exposure_) / period;
        dropped_ += std::uint64_t(skip);
        next_exposure_ += skip * period;
    }
    while (next_exposure_ <= now) {
        const TimeNs t = next_exposure_;
        // Run the head a little past the exposure so the encoder samples around it exist.
        head_.advance_to(t + TimeNs(2e9 / cfg_.encoders.rate_hz) + 1'000'000);
        for (const auto& s : head_.take_encoder_samples()) {
            states.push_back(s);
            recent_samples_.push_back(s);
        }
        while (recent_samples_.size() > 256) recent_samples_.pop_front();
        const YprDeg actual = head_.actual_at(t);
        // The simulated cameras are synchronised: both eyes share the exposure time.
        for (int e = 0; e < 2; ++e) {
            StampedFrame f;
            f.stamp = {Eye(e), sequence_, t, encoder_reading_at(t)};
            if (cfg_.true_depth) {
                auto depth = std::make_shared<DepthImage>();
                f.image = std::make_shared<Image>(renderer_.render(e, actual, depth.get()));
                f.depth = std::move(depth);
            } else {
                f.image = std::make_shared<Image>(renderer_.render(e, actual));
            }
            frames.push_back(std::move(f));
        }
        ++sequence_;
        next_exposure_ += period;
    }
    head_.advance_to(std::max(now, head_.now_ns()));
    for (const auto& s : head_.take_encoder_samples()) {
        states.push_back(s);
        recent_samples_.push_back(s);
    }
}

std::string SimulatedRobot::status() const {
    const auto& g = head_.guard();
    const YprDeg a = head_.actual();
    std::string s = fmt::format("head at ({:.1f}, {:.1f}, {:.1f}), {} commands clamped", a.yaw, a.pitch, a.roll, g.clamped());
    for (const auto& [why, n] : g.rejections()) s += fmt::format(", {} refused ({})", n, why);
    if (g.watchdog_engaged()) s += ", watchdog engaged";
    if (dropped_) s += fmt::format(", {} exposures skipped (rendering behind)", dropped_);
    return s;
}

}  // namespace panoview::sim
