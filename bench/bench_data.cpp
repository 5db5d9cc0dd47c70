#include "bench_data.hpp"

#include <cstdlib>
#include <fstream>
#include <iterator>
#include <memory>

#include "panoview/core/error.hpp"
#include "panoview/io/frame_index.hpp"
#include "panoview/net/jpeg_codec.hpp"

namespace panoview::bench {

namespace {
std::string env_or(const char* name, const char* fallback) {
    const char* v = std::getenv(name);
    return v && *v ? v : fallback;
}
}  // namespace

std::string asset_dir() { return env_or("PANOVIEW_ASSET_DIR", PANOVIEW_BENCH_ASSET_DIR); }
std::string shader_dir() { return env_or("PANOVIEW_SHADER_DIR", PANOVIEW_BENCH_SHADER_DIR); }
std::string profile_dir() { return env_or("PANOVIEW_BENCH_PROFILE_DIR", PANOVIEW_BENCH_PROFILE_DIR); }

Image read_jpeg(const std::string& path, PixelFormat format) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw Error("bench " + path, "cannot open the file");
    const std::vector<std::uint8_t> bytes{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
    net::JpegCodec codec;
    int w = 0, h = 0;
    try {
        codec.stream_size(bytes.data(), bytes.size(), w, h);
        return codec.decode(bytes.data(), bytes.size(), w, h, format);
    } catch (const Error& e) {
        throw Error("bench " + path, e.what());
    }
}

std::vector<StampedFrame> demo_frames() {
    std::vector<StampedFrame> frames;
    for (const auto& rec : io::read_frame_index(asset_dir() + "/demo/index.csv")) {
        StampedFrame f;
        f.stamp = rec.stamp;
        f.image = std::make_shared<Image>(read_jpeg(rec.image.string(), PixelFormat::Rgba8));
        frames.push_back(f);
    }
    return frames;
}

}  // namespace panoview::bench
