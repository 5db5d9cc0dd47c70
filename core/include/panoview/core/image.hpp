#pragma once
// A plain 8-bit image: the core's currency for pixels, free of any library's types.
// Channels are in memory order B, G, R(, A) as OpenCV and most camera drivers hand them over.
#include <algorithm>
#include <cstdint>
#include <memory>
#include <vector>

namespace panoview {

enum class PixelFormat { Bgr8, Bgra8, Rgba8 };

constexpr int bytes_per_pixel(PixelFormat f) { return f == PixelFormat::Bgr8 ? 3 : 4; }

struct Image {
    int width = 0;
    int height = 0;
    PixelFormat format = PixelFormat::Bgr8;
    std::vector<std::uint8_t> pixels;  ///< tightly packed rows, top row first

    Image() = default;
    Image(int w, int h, PixelFormat f)
        : width(w), height(h), format(f), pixels(static_cast<size_t>(w) * h * bytes_per_pixel(f)) {}
    size_t row_bytes() const { return static_cast<size_t>(width) * bytes_per_pixel(format); }
    bool empty() const { return width == 0 || height == 0; }
    std::uint8_t* row(int y) { return pixels.data() + y * row_bytes(); }
    const std::uint8_t* row(int y) const { return pixels.data() + y * row_bytes(); }
};

/// Reverses the row order in place (GL read-backs come bottom row first).
inline void flip_rows(Image& img) {
    std::vector<std::uint8_t> tmp(img.row_bytes());
    for (int y = 0; y < img.height / 2; ++y) {
        std::copy_n(img.row(y), tmp.size(), tmp.data());
        std::copy_n(img.row(img.height - 1 - y), tmp.size(), img.row(y));
        std::copy_n(tmp.data(), tmp.size(), img.row(img.height - 1 - y));
    }
}

}  // namespace panoview
