#include "panoview/robot/replay_source.hpp"

#include <algorithm>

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
    for (const auto& rec : io::read_frame_index(dir / "index.csv")) {
        StampedFrame f;
        f.stamp = rec.stamp;
        try {
            f.image = std::make_shared<Image>(io::read_image(rec.image));
        } catch (const Error& e) {
            throw Error((dir / "index.csv").string() + ":" + std::to_string(rec.line), e.what());
        }
        eyes_[int(rec.stamp.eye)].push_back(std::move(f));
    }
    for (auto& v : eyes_)
        std::stable_sort(v.begin(), v.end(),
                         [](const StampedFrame& a, const StampedFrame& b) { return a.stamp.capture_time_ns < b.stamp.capture_time_ns; });
    if (eyes_[0].empty() && eyes_[1].empty()) throw Error("replay " + dir.string(), "the index lists no frame");
    // The k-th frames of the two eyes make the k-th tick; each keeps its lead over the
    // earlier of the two (clamped to a period: a lone eye's gap is not a camera offset).
    const TimeNs period = TimeNs(1e9 / fps_);
    const std::size_t n = std::max(eyes_[0].size(), eyes_[1].size());
    for (std::size_t k = 0; k < n; ++k) {
        const bool both = k < eyes_[0].size() && k < eyes_[1].size();
        const TimeNs t0 = both ? std::min(eyes_[0][k].stamp.capture_time_ns, eyes_[1][k].stamp.capture_time_ns) : 0;
        for (int e = 0; e < 2; ++e)
            if (k < eyes_[e].size())
                offset_ns_[e].push_back(both ? std::min(period - 1, eyes_[e][k].stamp.capture_time_ns - t0) : 0);
    }
    head_ = (eyes_[0].empty() ? eyes_[1] : eyes_[0]).front().stamp.head;
}

void ReplaySource::advance_to(TimeNs now, std::vector<StampedFrame>& frames, std::vector<EncoderSample>& states) {
    const TimeNs period = TimeNs(1e9 / fps_), speriod = TimeNs(1e9 / encoder_hz_);
    while (next_frame_ <= now || next_state_ <= now) {
        if (next_frame_ <= next_state_) {
            for (int e = 0; e < 2; ++e) {
                if (eyes_[e].empty()) continue;
                const std::size_t k = next_ % eyes_[e].size();
                StampedFrame f = eyes_[e][k];
                f.stamp.capture_time_ns = next_frame_ + offset_ns_[e][k];
                f.stamp.sequence = sequence_;
                head_ = f.stamp.head;
                frames.push_back(std::move(f));
            }
            ++next_;
            ++sequence_;
            next_frame_ += period;
        } else {
            states.push_back({next_state_, head_});
            next_state_ += speriod;
        }
    }
}

}  // namespace panoview::robot
