#include "image_compare.hpp"

#include <cmath>
#include <cstdlib>
#include <limits>
#include <sstream>

#include "panoview/io/image_io.hpp"

namespace panoview::test {

namespace fs = std::filesystem;

Image to_rgba(const Image& img) {
    if (img.format == PixelFormat::Rgba8) return img;
    Image out(img.width, img.height, PixelFormat::Rgba8);
    const int bpp = bytes_per_pixel(img.format);
    for (size_t i = 0, n = size_t(img.width) * img.height; i < n; ++i) {
        const std::uint8_t* s = img.pixels.data() + i * bpp;
        std::uint8_t* d = out.pixels.data() + i * 4;
        d[0] = s[2];
        d[1] = s[1];
        d[2] = s[0];
        d[3] = bpp == 4 ? s[3] : 255;
    }
    return out;
}

ImageDiff compare_rgb(const Image& a0, const Image& b0, const Image* mask) {
    ImageDiff d;
    if (a0.width != b0.width || a0.height != b0.height) {
        d.size_mismatch = true;
        d.max_abs = 255;
        d.mean = 255;
        return d;
    }
    const Image a = to_rgba(a0), b = to_rgba(b0);
    double sum = 0, sq = 0;
    size_t n = 0;
    const int mbpp = mask ? bytes_per_pixel(mask->format) : 0;
    for (size_t i = 0, np = size_t(a.width) * a.height; i < np; ++i) {
        if (mask && mask->pixels[i * mbpp] == 0) continue;
        for (int c = 0; c < 3; ++c) {
            const int diff = std::abs(int(a.pixels[i * 4 + c]) - int(b.pixels[i * 4 + c]));
            d.max_abs = std::max(d.max_abs, diff);
            sum += diff;
            sq += double(diff) * diff;
            ++n;
        }
    }
    d.mean = n ? sum / n : 0;
    const double mse = n ? sq / n : 0;
    d.psnr_db = mse > 0 ? 10.0 * std::log10(255.0 * 255.0 / mse) : std::numeric_limits<double>::infinity();
    return d;
}

double psnr_db(const Image& a, const Image& b, const Image* mask) { return compare_rgb(a, b, mask).psnr_db; }

fs::path test_output_dir(const std::string& sub) {
    fs::path p = fs::path(PANOVIEW_TEST_OUTPUT_DIR) / sub;
    fs::create_directories(p);
    return p;
}

::testing::AssertionResult matches_golden(const Image& actual, const std::string& name, const Tolerance& tol) {
    const fs::path golden = fs::path(PANOVIEW_TEST_GOLDEN_DIR) / (name + ".png");
    const char* update = std::getenv("PANOVIEW_UPDATE_GOLDENS");
    if (update && std::string(update) == "1") {
        io::write_image(golden, actual);
        return ::testing::AssertionSuccess() << "updated " << golden;
    }
    std::error_code ec;
    if (!fs::exists(golden, ec))
        return ::testing::AssertionFailure() << "missing golden " << golden
                                             << " (regenerate: scripts/update-goldens.sh, then review it)";
    const Image expected = io::read_image(golden);
    const ImageDiff d = compare_rgb(actual, expected);
    const bool ok = !d.size_mismatch && d.max_abs <= tol.max_abs && d.mean <= tol.max_mean &&
                    (tol.min_psnr_db <= 0 || d.psnr_db >= tol.min_psnr_db);
    std::ostringstream msg;
    msg << name << ": max " << d.max_abs << " (<= " << tol.max_abs << "), mean " << d.mean << " (<= "
        << tol.max_mean << "), PSNR " << d.psnr_db << " dB (>= " << tol.min_psnr_db << ")";
    if (ok) return ::testing::AssertionSuccess() << msg.str();
    const fs::path dir = test_output_dir("golden");
    io::write_image(dir / (name + ".actual.png"), actual);
    if (!d.size_mismatch) {
        // Differences amplified 8x so small drifts are visible.
        const Image a = to_rgba(actual), b = to_rgba(expected);
        Image diff(a.width, a.height, PixelFormat::Rgba8);
        for (size_t i = 0; i < a.pixels.size(); i += 4) {
            for (int c = 0; c < 3; ++c)
                diff.pixels[i + c] = std::uint8_t(std::min(255, 8 * std::abs(int(a.pixels[i + c]) - int(b.pixels[i + c]))));
            diff.pixels[i + 3] = 255;
        }
        io::write_image(dir / (name + ".diff.png"), diff);
    }
    return ::testing::AssertionFailure() << msg.str() << (d.size_mismatch ? " [size mismatch]" : "")
                                         << "; wrote " << (dir / (name + ".actual.png")) << " and .diff.png";
}

}  // namespace panoview::test
