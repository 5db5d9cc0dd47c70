#pragma once
// Image files through OpenCV's imgcodecs (PNG, JPEG, ...).
#include <filesystem>

#include "panoview/core/image.hpp"

namespace panoview::io {

/// Reads an 8-bit colour image as Bgr8. Throws panoview::Error naming the file.
Image read_image(const std::filesystem::path& file);
/// Writes PNG (or whatever the extension says); Rgba8/Bgra8/Bgr8 accepted.
void write_image(const std::filesystem::path& file, const Image& img);

}  // namespace panoview::io
