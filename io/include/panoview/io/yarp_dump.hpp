#pragma once
// yarpdatadumper directories, as the iCub community records (one per port): info.log
// ("Type: Image;" or "Type: Bottle;", the stamp kind, connection events) and data.log,
// one line per message: "<envelope seq> <time s> <payload>" — for images
// "<file> [<pixel code>]", for bottles the values as text. Read leniently: a malformed
// line, a duplicated stamp, a gap in the sequence or in time and a missing image file are
// each reported ("data.log:LINE: what") and the rest is kept.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace panoview::io {

struct DumpEntry {
    std::uint64_t seq = 0;
    double time_s = 0;                 ///< the first time on the line (the envelope's when present)
    std::int64_t time_ns = 0;          ///< the same, exactly (parsed from the digits, not the double)
    std::vector<double> values;        ///< bottles: the numbers
    std::filesystem::path image;       ///< images: absolute path
    std::string pixel_code;            ///< images: e.g. "rgb"
    int line = 0;
};

struct DumpLog {
    std::filesystem::path dir;
    bool images = false;               ///< Type: Image (any image subtype)
    std::vector<DumpEntry> entries;    ///< file order; duplicates of a stamp dropped
    std::vector<std::string> problems;
    std::uint64_t gaps = 0, duplicates = 0, malformed = 0, missing = 0;
};

/// Throws panoview::Error only when the directory or its data.log cannot be read.
DumpLog read_yarp_dump(const std::filesystem::path& dir);

}  // namespace panoview::io
