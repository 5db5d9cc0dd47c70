#pragma once
// Offline: a source run in simulated time, its frames written as a frame directory
// (docs/frames.md) that `panoview render` reads.
#include <filesystem>
#include <optional>

#include "panoview/robot/source.hpp"

namespace panoview::robot {

struct FrameDumpResult {
    std::size_t frames = 0;          ///< written, the warm-up's included
    std::size_t warm_up_frames = 0;  ///< of them, the warm-up's
    double warm_up_coverage = -1;  ///< of the reachable field by the warm-up's frames; < 0: none
};

/// The sweep first (when given), then `duration_ns` more in 10 ms steps; writes
/// dir/frames/*.jpg, dir/index.csv, dir/left.yaml and dir/right.yaml.
FrameDumpResult dump_frames(RobotSource& src, const std::optional<WarmUpSweep>& sweep, TimeNs duration_ns,
                            const std::filesystem::path& dir);

}  // namespace panoview::robot
