#pragma once
// A frame directory (the format `panoview render` reads) played back as a robot: each
// stereo instant in turn at the frame rate, restamped as captured now. It has no head,
// so commands are accepted and ignored (counted).
#include <filesystem>
#include <map>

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
    void advance_to(TimeNs now, std::vector<StereoFrame>& frames, std::vector<EncoderSample>& states) override;
    std::uint64_t ignored_commands() const { return ignored_commands_; }

private:
    std::filesystem::path dir_;
    double fps_, encoder_hz_;
    std::array<CameraModel, 2> cameras_;
    std::vector<StereoFrame> pairs_;
    std::size_t next_ = 0;
    TimeNs next_frame_, next_state_;
    std::uint64_t sequence_ = 0, ignored_commands_ = 0;
    YprDeg head_;
};

}  // namespace panoview::robot
