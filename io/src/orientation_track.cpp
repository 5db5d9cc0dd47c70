#include "panoview/io/orientation_track.hpp"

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
    return interpolate_at(samples_.begin(), samples_.end(), t, [](const auto& s) { return s.first; },
                          [](const auto& s) { return s.second; });
}

}  // namespace panoview::io
