#pragma once
// A frame directory (the format `panoview render` reads) played back as a robot: each
// eye's frames in turn, the k-th of either eye at the k-th tick of the frame rate (plus
// that eye's own offset from the other's k-th frame, so unsynchronised cameras stay so),
// restamped as captured now. An eye with fewer frames cycles its own; an eye with none
// sends nothing. It has no head, so commands are accepted and ignored (counted).
#include <filesystem>
#include <array>

#include "panoview/robot/source.hpp"

namespace panoview::robot {

class ReplaySource : public RobotSource {
public:
    ReplaySource(const std::filesystem::path& dir, double fps, double encoder_hz, TimeNs start_ns);
    std::string name() const override { return "replay of " + dir_.string(); }
    std::array<CameraModel, 2> cameras() const override { return cameras_; }
    HeadLimits limits() const override { return HeadLimits::icub(); }
    double frame_rate_hz() const override { return fps_; }
    double encoder_rate_hz() const override { return encoder_hz_; }
    bool command(const YprDeg&, TimeNs) override {
        ++ignored_commands_;
        return true;
    }
    void advance_to(TimeNs now, std::vector<StampedFrame>& frames, std::vector<EncoderSample>& states) override;
    std::uint64_t ignored_commands() const { return ignored_commands_; }

private:
    std::filesystem::path dir_;
    double fps_, encoder_hz_;
    std::array<CameraModel, 2> cameras_;
    std::array<std::vector<StampedFrame>, 2> eyes_;  ///< each in capture order
    std::array<std::vector<TimeNs>, 2> offset_ns_;  ///< after the k-th tick
    std::size_t next_ = 0;
    TimeNs next_frame_, next_state_;
    std::uint64_t sequence_ = 0, ignored_commands_ = 0;
    YprDeg head_;
};

}  // namespace panoview::robot
