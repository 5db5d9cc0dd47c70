#pragma once
// The status overlay's text, rasterised on the CPU with OpenCV's Hershey fonts into a
// translucent RGBA panel that the renderer draws over each eye.
#include <string>
#include <vector>

#include "panoview/core/image.hpp"

namespace panoview::op {

Image render_status_panel(const std::vector<std::string>& lines, int width_px = 480);

}  // namespace panoview::op
