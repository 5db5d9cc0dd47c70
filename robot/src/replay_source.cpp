#include "panoview/robot/replay_source.hpp"

#include "panoview/core/error.hpp"
#include "panoview/io/camera_yaml.hpp"
#include "panoview/io/frame_index.hpp"
#include "panoview/io/image_io.hpp"

namespace panoview::robot {

ReplaySource::ReplaySource(const std::filesystem::path& dir, double fps, double encoder_hz, TimeNs start)
    : dir_(dir), fps_(fps), encoder_hz_(encoder_hz), next_frame_(start), next_state_(start) {
    if (!(fps > 0 && fps <= 240)) throw Error("replay", "frame rate must be in (0, 240]");
    if (!(encoder_hz > 0 && encoder_hz <= 1000)) throw Error("replay", "encoder rate must be in (0, 1000]");
    cameras_ = {io::load_camera_yaml(dir / "left.yaml"), io::load_camera_yaml(dir / "right.yaml")};
    std::map<TimeNs, StereoFrame> by_time;
    std::map<TimeNs, int> eyes_seen;
    for (const auto& rec : io::read_frame_index(dir / "index.csv")) {
        StampedFrame f;
        f.stamp = rec.stamp;
        try {
            f.image = std::make_shared<Image>(io::read_image(rec.image));
        } catch (const Error& e) {
            throw Error((dir / "index.csv").string() + ":" + std::to_string(rec.line), e.what());
        }
        by_time[rec.stamp.capture_time_ns].eyes[int(rec.stamp.eye)] = f;
        eyes_seen[rec.stamp.capture_time_ns] |= 1 << int(rec.stamp.eye);
    }
    for (auto& [t, f] : by_time)
        if (eyes_seen[t] == 3) pairs_.push_back(std::move(f));  // stereo instants only
    if (pairs_.empty()) throw Error("replay " + dir.string(), "no stereo instant (both eyes at one time) in the index");
    head_ = pairs_.front().eyes[0].stamp.head;
}

void ReplaySource::advance_to(TimeNs now, std::vector<StereoFrame>& frames, std::vector<EncoderSample>& states) {
    const TimeNs period = TimeNs(1e9 / fps_), speriod = TimeNs(1e9 / encoder_hz_);
    while (next_frame_ <= now || next_state_ <= now) {
        if (next_frame_ <= next_state_) {
            StereoFrame f = pairs_[next_++ % pairs_.size()];
            for (auto& e : f.eyes) {
                e.stamp.capture_time_ns = next_frame_;
                e.stamp.sequence = sequence_;
            }
            head_ = f.eyes[0].stamp.head;
            ++sequence_;
            frames.push_back(std::move(f));
            next_frame_ += period;
        } else {
            states.push_back({next_state_, head_});
            next_state_ += speriod;
        }
    }
}

}  // namespace panoview::robot
