#pragma once
// A time-stamped orientation track: CSV "time_ms,yaw_deg,pitch_deg,roll_deg" (a header
// line starting "time" and # comments allowed), times strictly increasing, linearly
// interpolated and held at its ends. Used for camera rigs' orientation files and for
// recorded HMD tracks.
#include <filesystem>
#include <utility>
#include <vector>

#include "panoview/core/clock.hpp"
#include "panoview/core/orientation.hpp"

namespace panoview::io {

class OrientationTrack {
public:
    /// Throws panoview::Error naming the file and line.
    static OrientationTrack load(const std::filesystem::path& csv);
    YprDeg at(TimeNs t) const;  ///< t: ns from the track's time origin
    bool empty() const { return samples_.empty(); }
    std::size_t size() const { return samples_.size(); }

private:
    std::vector<std::pair<TimeNs, YprDeg>> samples_;
};

}  // namespace panoview::io
