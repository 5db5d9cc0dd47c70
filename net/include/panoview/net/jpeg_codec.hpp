#pragma once
// JPEG through libjpeg-turbo's TurboJPEG API. One codec per thread (TurboJPEG handles
// are not shared across threads).
#include <cstdint>
#include <filesystem>
#include <vector>

#include "panoview/core/image.hpp"

namespace panoview::net {

class JpegCodec {
public:
    JpegCodec();
    ~JpegCodec();
    JpegCodec(const JpegCodec&) = delete;
    JpegCodec& operator=(const JpegCodec&) = delete;

    /// Bgr8/Bgra8/Rgba8 image -> JPEG (4:2:0) at quality 1..100. Throws panoview::Error.
    void encode(const Image& img, int quality, std::vector<std::uint8_t>& out);
    /// JPEG -> an image of `format` (Bgr8, Bgra8 or Rgba8). The stream's own size must equal
    /// the declared width x height (a packet that lies about its size is refused before any
    /// allocation). Throws panoview::Error.
    Image decode(const std::uint8_t* data, std::size_t size, int expect_width, int expect_height,
                 PixelFormat format = PixelFormat::Bgr8);
    /// The width and height a JPEG stream declares, from its header alone (for files,
    /// whose size nothing else states). Throws panoview::Error if it is not a JPEG stream.
    void stream_size(const std::uint8_t* data, std::size_t size, int& width, int& height);
    /// A JPEG file as an image of `format`: of the size given, or (0 x 0) of the size the
    /// stream declares, up to kMaxFileSide a side (a damaged header must not allocate
    /// gigabytes). Errors name the file. Throws panoview::Error.
    Image read_file(const std::filesystem::path& file, PixelFormat format, int expect_width = 0, int expect_height = 0);
    static constexpr int kMaxFileSide = 16384;

private:
    void* compressor_;
    void* decompressor_;
};

}  // namespace panoview::net
