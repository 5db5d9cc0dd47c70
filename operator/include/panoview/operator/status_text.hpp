#pragma once
// The status overlay's text, rasterised on the CPU with OpenCV's Hershey fonts into a
// translucent RGBA panel that the renderer draws over each eye.
#include <string>
#include <vector>

#include "panoview/core/image.hpp"
#include "panoview/operator/latency.hpp"

namespace panoview::op {

/// What the status panel says; filled by the display loop from the compositor and link.
struct StatusInputs {
    std::string mode;               ///< "panoramic" or "direct"
    bool warm_up = false;
    double rate_hz = 0, refresh_hz = 0;
    double clock_offset_ms = 0;
    std::uint64_t dropped_link = 0, dropped_waiting = 0;
    const LatencyLog* latency = nullptr;
    std::string shader_error;       ///< shown in red when not empty
    /// Age of each eye's newest frame (ms, operator clock); -1: none yet. An eye whose
    /// newest frame is over a second old is named as missing.
    double eye_age_ms[2] = {0, 0};
};
/// Mode, rate and prediction; Δt1/Δt2/Δt3 and the perceived latency; frame age; drops; errors.
std::vector<std::string> status_lines(const StatusInputs& in);

Image render_status_panel(const std::vector<std::string>& lines, int width_px = 480);

}  // namespace panoview::op
