#include "panoview/io/orientation_track.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include "panoview/core/error.hpp"

namespace panoview::io {

OrientationTrack OrientationTrack::load(const std::filesystem::path& csv) {
    const std::string file = csv.string();
    std::ifstream in(csv);
    if (!in) throw Error("orientation track " + file, "cannot open");
    OrientationTrack tr;
    std::string line;
    for (int n = 1; std::getline(in, line); ++n) {
        if (line.empty() || line[0] == '#' || line.rfind("time", 0) == 0) continue;
        std::istringstream ss(line);
        double t, y, p, r;
        char c1, c2, c3;
        if (!(ss >> t >> c1 >> y >> c2 >> p >> c3 >> r) || c1 != ',' || c2 != ',' || c3 != ',')
            throw Error(file + ":" + std::to_string(n), "expected time_ms,yaw_deg,pitch_deg,roll_deg");
        if (!std::isfinite(t) || !YprDeg{y, p, r}.is_finite()) throw Error(file + ":" + std::to_string(n), "NaN or inf");
        const TimeNs tn = TimeNs(t * 1e6);
        if (!tr.samples_.empty() && tn <= tr.samples_.back().first)
            throw Error(file + ":" + std::to_string(n), "times must increase");
        tr.samples_.emplace_back(tn, YprDeg{y, p, r});
    }
    if (tr.samples_.empty()) throw Error("orientation track " + file, "has no samples");
    return tr;
}

YprDeg OrientationTrack::at(TimeNs t) const {
    if (samples_.empty()) return {};
    if (t <= samples_.front().first) return samples_.front().second;
    if (t >= samples_.back().first) return samples_.back().second;
    const auto it = std::lower_bound(samples_.begin(), samples_.end(), t, [](const auto& a, TimeNs x) { return a.first < x; });
    const auto& b = *it;
    const auto& a = *(it - 1);
    const double f = double(t - a.first) / double(b.first - a.first);
    return {a.second.yaw + f * (b.second.yaw - a.second.yaw), a.second.pitch + f * (b.second.pitch - a.second.pitch),
            a.second.roll + f * (b.second.roll - a.second.roll)};
}

}  // namespace panoview::io
