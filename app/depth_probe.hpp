#pragma once
// The evaluation's depth sources measured where its parallax table needs them
// (docs/evaluation.md): a photograph on a plane facing the left eye at each distance,
// rendered by the simulator (its true range) and matched by the robot side's stereo
// matcher; the ranges each gives along the eye's axis.
#include <array>
#include <vector>

#include "panoview/core/camera_model.hpp"

namespace panoview::app {

struct RangeProbe {
    double distance_m = 0;           ///< along the left eye's axis (0: infinitely far, not probed)
    double truth_m = 0;              ///< the simulator's range at the image centre (as sent: whole mm)
    std::vector<double> stereo_m;    ///< the stereo matcher's ranges around the centre (matched pixels only)
    std::size_t stereo_pixels = 0;   ///< pixels looked at (matched or not)
};

/// Needs no GL context of the caller's: it makes its own for the while.
std::vector<RangeProbe> probe_ranges(const std::array<CameraModel, 2>& cameras, const std::vector<double>& distances_m);

}  // namespace panoview::app
