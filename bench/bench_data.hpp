#pragma once
// Where the benchmarks find their inputs, and the demo frames they splice. The paths are
// the build's unless PANOVIEW_ASSET_DIR, PANOVIEW_SHADER_DIR or PANOVIEW_BENCH_PROFILE_DIR
// say otherwise (a bundle run elsewhere: scripts/gpu-bundle.sh). JPEG files are decoded
// by the network's codec (libjpeg-turbo), as the compositor decodes frames off the link,
// not by OpenCV's imgcodecs: that module pulls in GDAL and ~170 MB of libraries, which is
// what kept the benchmarks from travelling to a bare GPU machine.
#include <string>
#include <vector>

#include "panoview/core/image.hpp"
#include "panoview/core/stamped_frame.hpp"

namespace panoview::bench {

std::string asset_dir();
std::string shader_dir();
std::string profile_dir();

/// The demo's stamped eye frames (assets/demo/index.csv), in the index's order, as RGBA:
/// the format the operator decodes frames off the link to.
std::vector<StampedFrame> demo_frames();

}  // namespace panoview::bench
