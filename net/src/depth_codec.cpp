#include "panoview/net/depth_codec.hpp"

#include <zlib.h>

#include <string>

#include "panoview/core/error.hpp"

namespace panoview::net {

void encode_depth(const DepthImage& d, std::vector<std::uint8_t>& out) {
    if (d.empty() || d.range_mm.size() != std::size_t(d.width) * std::size_t(d.height))
        throw Error("depth codec", "range image has no pixels or its size disagrees with its values");
    std::vector<std::uint8_t> raw(2 * d.range_mm.size());
    for (std::size_t i = 0; i < d.range_mm.size(); ++i) {
        raw[2 * i] = std::uint8_t(d.range_mm[i] >> 8);
        raw[2 * i + 1] = std::uint8_t(d.range_mm[i]);
    }
    uLongf size = compressBound(uLong(raw.size()));
    out.resize(size);
    // Level 1: the robot side deflates every frame; higher levels gain little on ranges.
    if (compress2(out.data(), &size, raw.data(), uLong(raw.size()), 1) != Z_OK)
        throw Error("depth codec", "zlib could not deflate the range image");
    out.resize(size);
}

DepthImage decode_depth(const std::uint8_t* p, std::size_t n, int width, int height) {
    if (width <= 0 || height <= 0 || width > DepthImage::kMaxSide || height > DepthImage::kMaxSide)
        throw Error("depth codec", "range image of " + std::to_string(width) + "x" + std::to_string(height) + " pixels");
    DepthImage d(width, height);
    std::vector<std::uint8_t> raw(2 * d.range_mm.size());
    uLongf size = uLongf(raw.size());
    // The expected size bounds the output: a "zip bomb" cannot make it allocate more.
    const int rc = uncompress(raw.data(), &size, p, uLong(n));
    if (rc == Z_BUF_ERROR) throw Error("depth codec", "range image inflates to more than its " + std::to_string(width) + "x" + std::to_string(height) + " values (or is cut short)");
    if (rc != Z_OK) throw Error("depth codec", "range image is not zlib data");
    if (size != raw.size())
        throw Error("depth codec", "range image inflates to " + std::to_string(size / 2) + " values, not " +
                                       std::to_string(d.range_mm.size()));
    for (std::size_t i = 0; i < d.range_mm.size(); ++i) d.range_mm[i] = std::uint16_t((raw[2 * i] << 8) | raw[2 * i + 1]);
    return d;
}

}  // namespace panoview::net
