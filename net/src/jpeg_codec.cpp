#include "panoview/net/jpeg_codec.hpp"

#include <turbojpeg.h>

#include <fstream>
#include <iterator>
#include <string>

#include "panoview/core/error.hpp"

namespace panoview::net {

namespace {
int tj_format(PixelFormat f) {
    switch (f) {
        case PixelFormat::Bgr8: return TJPF_BGR;
        case PixelFormat::Bgra8: return TJPF_BGRA;
        case PixelFormat::Rgba8: return TJPF_RGBA;
    }
    return TJPF_BGR;
}
}  // namespace

JpegCodec::JpegCodec() : compressor_(tjInitCompress()), decompressor_(tjInitDecompress()) {
    if (!compressor_ || !decompressor_) throw Error("jpeg", "cannot initialise libjpeg-turbo");
}

JpegCodec::~JpegCodec() {
    if (compressor_) tjDestroy(compressor_);
    if (decompressor_) tjDestroy(decompressor_);
}

void JpegCodec::encode(const Image& img, int quality, std::vector<std::uint8_t>& out) {
    if (img.empty()) throw Error("jpeg encode", "empty image");
    if (quality < 1 || quality > 100) throw Error("jpeg encode", "quality must be 1..100");
    const unsigned long cap = tjBufSize(img.width, img.height, TJSAMP_420);
    out.resize(cap);
    unsigned char* buf = out.data();
    unsigned long size = cap;
    // TJFLAG_NOREALLOC: write into our buffer, sized by tjBufSize for the worst case.
    if (tjCompress2(compressor_, img.pixels.data(), img.width, 0, img.height, tj_format(img.format), &buf, &size,
                    TJSAMP_420, quality, TJFLAG_NOREALLOC | TJFLAG_FASTDCT) != 0)
        throw Error("jpeg encode", tjGetErrorStr2(compressor_));
    out.resize(size);
}

void JpegCodec::stream_size(const std::uint8_t* data, std::size_t size, int& w, int& h) {
    int subsamp = 0, colorspace = 0;
    if (tjDecompressHeader3(decompressor_, data, static_cast<unsigned long>(size), &w, &h, &subsamp, &colorspace) != 0)
        throw Error("jpeg decode", std::string("not a JPEG stream: ") + tjGetErrorStr2(decompressor_));
}

Image JpegCodec::decode(const std::uint8_t* data, std::size_t size, int expect_w, int expect_h, PixelFormat format) {
    int w = 0, h = 0;
    stream_size(data, size, w, h);
    if (w != expect_w || h != expect_h)
        throw Error("jpeg decode", "stream is " + std::to_string(w) + "x" + std::to_string(h) + " but the packet says " +
                                       std::to_string(expect_w) + "x" + std::to_string(expect_h));
    Image img(w, h, format);
    if (tjDecompress2(decompressor_, data, static_cast<unsigned long>(size), img.pixels.data(), w, 0, h, tj_format(format),
                      TJFLAG_FASTDCT) != 0) {
        // Warnings (e.g. a truncated tail) still produce an image; errors do not.
        if (tjGetErrorCode(decompressor_) == TJERR_FATAL)
            throw Error("jpeg decode", std::string("corrupt JPEG: ") + tjGetErrorStr2(decompressor_));
    }
    return img;
}

Image JpegCodec::read_file(const std::filesystem::path& file, PixelFormat format, int expect_w, int expect_h) {
    const std::string where = "image " + file.string();
    std::ifstream in(file, std::ios::binary);
    if (!in) throw Error(where, "cannot open the file");
    const std::vector<std::uint8_t> bytes{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
    if (in.bad()) throw Error(where, "cannot read");
    try {
        if (expect_w <= 0 || expect_h <= 0) {
            stream_size(bytes.data(), bytes.size(), expect_w, expect_h);
            if (expect_w <= 0 || expect_h <= 0 || expect_w > kMaxFileSide || expect_h > kMaxFileSide)
                throw Error("jpeg decode", "stream declares " + std::to_string(expect_w) + "x" + std::to_string(expect_h) +
                                               " (at most " + std::to_string(kMaxFileSide) + " a side)");
        }
        return decode(bytes.data(), bytes.size(), expect_w, expect_h, format);
    } catch (const Error& e) {
        throw Error(where, e.what());
    }
}

}  // namespace panoview::net
