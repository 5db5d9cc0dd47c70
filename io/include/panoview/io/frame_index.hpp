#pragma once
// A directory of stamped frames: index.csv plus one image per frame and the cameras.
//
//   # comment lines and blank lines are ignored
//   eye,capture_time_ns,yaw_deg,pitch_deg,roll_deg,image
//   left,1000000000,0,0,0,frames/left_0000.png
//
// The header names the columns (any order, all six required). Paths are relative to the
// directory. Cameras: left.yaml and right.yaml beside index.csv (or given explicitly).
// Every problem is reported as "index.csv:LINE: what".
#include <filesystem>
#include <string>
#include <vector>

#include "panoview/core/head_limits.hpp"
#include "panoview/core/stamped_frame.hpp"

namespace panoview::io {

struct FrameRecord {
    FrameStamp stamp;
    std::filesystem::path image;  ///< absolute (resolved against the directory)
    int line = 0;                 ///< line in the index, for messages
};

/// Parses and validates the index; images are not opened here.
std::vector<FrameRecord> read_frame_index(const std::filesystem::path& index_csv,
                                          const HeadLimits& limits = {});

void write_frame_index(const std::filesystem::path& index_csv, const std::vector<FrameRecord>& records);

}  // namespace panoview::io
