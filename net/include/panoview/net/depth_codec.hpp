#pragma once
// A range image on the wire (docs/protocol.md): its millimetres as big-endian 16-bit values,
// deflated (zlib). Lossless, so the operator splices the range the robot side measured;
// smooth surfaces and unknown regions compress several times.
#include <cstdint>
#include <vector>

#include "panoview/core/depth.hpp"

namespace panoview::net {

/// Deflates `d` into `out` (cleared first).
void encode_depth(const DepthImage& d, std::vector<std::uint8_t>& out);
/// Inflates `n` bytes into a width x height range image; throws panoview::Error naming what
/// was wrong (sizes out of bounds, bytes that are not zlib data, or too few or too many values).
DepthImage decode_depth(const std::uint8_t* p, std::size_t n, int width, int height);

}  // namespace panoview::net
