#pragma once
// Joint limits of a robot head in degrees (an interface type: files, wire, config).
#include <algorithm>
#include <utility>

#include "panoview/core/orientation.hpp"

namespace panoview {

struct HeadLimits {
    double yaw_min = -180, yaw_max = 180;
    double pitch_min = -90, pitch_max = 90;
    double roll_min = -180, roll_max = 180;

    /// The iCub's neck as used in the paper: pitch (-30, 22), roll (-20, 20), yaw (-45, 45).
    static HeadLimits icub() { return {-45, 45, -30, 22, -20, 20}; }

    bool is_valid() const {
        for (double v : {yaw_min, yaw_max, pitch_min, pitch_max, roll_min, roll_max})
            if (!std::isfinite(v)) return false;
        return yaw_min <= yaw_max && pitch_min <= pitch_max && roll_min <= roll_max && yaw_min >= -180 &&
               yaw_max <= 180 && pitch_min >= -90 && pitch_max <= 90 && roll_min >= -180 && roll_max <= 180;
    }
    /// The range of axis i (YprDeg::axis: 0 yaw, 1 pitch, 2 roll).
    std::pair<double, double> axis_range(int i) const {
        return i == 0 ? std::pair{yaw_min, yaw_max} : i == 1 ? std::pair{pitch_min, pitch_max} : std::pair{roll_min, roll_max};
    }
    bool contains(const YprDeg& o) const {
        return o.is_finite() && o.yaw >= yaw_min && o.yaw <= yaw_max && o.pitch >= pitch_min &&
               o.pitch <= pitch_max && o.roll >= roll_min && o.roll <= roll_max;
    }
};

}  // namespace panoview
