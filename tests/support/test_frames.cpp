#include "test_frames.hpp"

#include <cmath>
#include <cstring>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

namespace panoview::test {

CameraModel icub_camera(int eye, bool with_distortion) {
    CameraModel c;
    c.intrinsics = CameraIntrinsics::ideal(640, 480, 60.0);
    if (with_distortion) {
        c.intrinsics.k1 = -0.12;
        c.intrinsics.k2 = 0.04;
        c.intrinsics.p1 = 0.0005;
        c.intrinsics.p2 = -0.0003;
    }
    c.extrinsics.t_head_eye_m = Vec3(0.054, eye == 0 ? 0.034 : -0.034, 0.082);
    return c;
}

Image smooth_texture(int w, int h, unsigned seed) {
    cv::RNG rng(seed);
    cv::Mat noise(h, w, CV_32FC3);
    rng.fill(noise, cv::RNG::UNIFORM, 0.0, 1.0);
    cv::GaussianBlur(noise, noise, cv::Size(0, 0), 4.0);
    cv::normalize(noise, noise, 0, 1, cv::NORM_MINMAX);
    cv::Mat out;
    noise.convertTo(out, CV_8UC3, 235, 10);
    Image img(w, h, PixelFormat::Bgr8);
    for (int y = 0; y < h; ++y) std::memcpy(img.row(y), out.ptr(y), img.row_bytes());
    return img;
}

Image marker_frame(int w, int h, const Vec2& c, double sigma, std::uint8_t value) {
    Image img(w, h, PixelFormat::Bgr8);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const double r2 = (x - c.x()) * (x - c.x()) + (y - c.y()) * (y - c.y());
            const auto v = static_cast<std::uint8_t>(std::lround(value * std::exp(-r2 / (2 * sigma * sigma))));
            std::uint8_t* p = img.row(y) + 3 * x;
            p[0] = p[1] = p[2] = v;
        }
    return img;
}

std::optional<Vec2> centroid(const Image& img, int c, int threshold, int x0, int y0, int x1, int y1) {
    if (x1 < 0) x1 = img.width;
    if (y1 < 0) y1 = img.height;
    const int bpp = bytes_per_pixel(img.format);
    double sx = 0, sy = 0, sw = 0;
    for (int y = std::max(0, y0); y < std::min(img.height, y1); ++y)
        for (int x = std::max(0, x0); x < std::min(img.width, x1); ++x) {
            const int v = img.row(y)[x * bpp + c];
            if (v <= threshold) continue;
            const double w = v - threshold;
            sx += w * x;
            sy += w * y;
            sw += w;
        }
    if (sw <= 0) return std::nullopt;
    return Vec2(sx / sw, sy / sw);
}

std::vector<EyePair> pairs_by_sequence(const std::vector<StampedFrame>& frames) {
    std::vector<EyePair> out;
    std::vector<std::array<const StampedFrame*, 2>> seen;
    std::vector<std::uint64_t> seqs;
    for (const auto& f : frames) {
        std::size_t i = 0;
        while (i < seqs.size() && seqs[i] != f.stamp.sequence) ++i;
        if (i == seqs.size()) {
            seqs.push_back(f.stamp.sequence);
            seen.push_back({nullptr, nullptr});
        }
        seen[i][int(f.stamp.eye)] = &f;
    }
    for (const auto& s : seen)
        if (s[0] && s[1]) out.push_back({{*s[0], *s[1]}});
    return out;
}

}  // namespace panoview::test
