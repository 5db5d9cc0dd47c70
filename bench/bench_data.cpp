#include "bench_data.hpp"

#include <cstdlib>
#include <memory>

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

std::vector<StampedFrame> demo_frames() {
    std::vector<StampedFrame> frames;
    net::JpegCodec codec;
    for (const auto& rec : io::read_frame_index(asset_dir() + "/demo/index.csv")) {
        StampedFrame f;
        f.stamp = rec.stamp;
        f.image = std::make_shared<Image>(codec.read_file(rec.image, PixelFormat::Rgba8));
        frames.push_back(f);
    }
    return frames;
}

}  // namespace panoview::bench
