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
//
// Recordings (docs/recording.md) add optional columns: sequence, send_ns, receive_ns,
// decoded_ns (operator clock) and display_index (the display frame that spliced it,
// -1 if none). Readers that do not know them ignore them.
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
    FrameTimes times;             ///< recordings: network stage times (-1 where absent)
    std::int64_t display_index = -1;  ///< recordings: the display frame that spliced it
};

/// Parses and validates the index; images are not opened here. Without `problems` the
/// first bad line throws; with it, each bad line is reported there ("FILE:LINE: what")
/// and skipped, so the good part of a damaged file stays usable. A bad header always throws.
std::vector<FrameRecord> read_frame_index(const std::filesystem::path& index_csv, const HeadLimits& limits = {},
                                          std::vector<std::string>* problems = nullptr);

/// `extended`: also the recording columns.
void write_frame_index(const std::filesystem::path& index_csv, const std::vector<FrameRecord>& records,
                       bool extended = false);
/// One line in the same format (for writers that append as they go).
std::string frame_index_header(bool extended);
std::string frame_index_line(const FrameRecord& r, const std::filesystem::path& dir, bool extended);

}  // namespace panoview::io
