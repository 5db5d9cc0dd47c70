#pragma once
// The simulated iCub: a SimulatedHead (guard, mechanics, encoders) and two eye cameras
// rendering a 3D scene at the head's actual orientation at each exposure, stamped with the
// encoders' reading interpolated at that time (so encoder noise, quantisation and stamp
// offsets show up as the misalignment the paper saw). Needs a current GL context.
#include <memory>

#include "panoview/robot/source.hpp"
#include "panoview/sim/scene_renderer.hpp"

namespace panoview::sim {

using SimConfig = robot::RobotConfig;

class SimulatedRobot : public robot::RobotSource {
public:
    SimulatedRobot(const SimConfig& cfg, const robot::Scene& scene, const std::filesystem::path& shader_dir,
                   TimeNs start_ns);
    std::string name() const override { return cfg_.name; }
    std::array<CameraModel, 2> cameras() const override { return cfg_.cameras; }
    HeadLimits limits() const override { return cfg_.guard.limits; }
    HeadLimits commanded_limits() const override { return head().guard().safe_limits(); }
    double frame_rate_hz() const override { return cfg_.fps; }
    double encoder_rate_hz() const override { return cfg_.encoders.rate_hz; }
    bool command(const YprDeg& target, TimeNs now) override;
    void advance_to(TimeNs now, std::vector<StampedFrame>& frames,
                    std::vector<robot::EncoderSample>& states) override;
    bool has_head() const override { return true; }
    std::string status() const override;
    std::optional<robot::EncoderSample> true_head() const override {
        return robot::EncoderSample{head_.now_ns(), head_.actual()};
    }
    const robot::SimulatedHead& head() const { return head_; }
    /// Exposures skipped because rendering fell behind real time.
    std::uint64_t dropped_frames() const { return dropped_; }

private:
    YprDeg encoder_reading_at(TimeNs t) const;
    SimConfig cfg_;
    robot::SimulatedHead head_;
    SceneRenderer renderer_;
    TimeNs next_exposure_;
    std::uint64_t sequence_ = 0, dropped_ = 0;
    std::deque<robot::EncoderSample> recent_samples_;  ///< for stamping frames
};

}  // namespace panoview::sim
