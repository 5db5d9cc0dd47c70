#include "panoview/io/image_io.hpp"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cstring>

#include "panoview/core/error.hpp"

namespace panoview::io {

namespace fs = std::filesystem;

Image read_image(const fs::path& file) {
    const std::string where = "image " + file.string();
    std::error_code ec;
    if (!fs::is_regular_file(file, ec)) throw Error(where, "file does not exist");
    cv::Mat m;
    try {
        m = cv::imread(file.string(), cv::IMREAD_COLOR);
    } catch (const cv::Exception& e) {
        throw Error(where, std::string("cannot decode: ") + e.err);
    }
    if (m.empty()) throw Error(where, "cannot decode (not an image, or a format OpenCV cannot read)");
    if (m.depth() != CV_8U) m.convertTo(m, CV_8U);
    Image img(m.cols, m.rows, PixelFormat::Bgr8);
    for (int y = 0; y < m.rows; ++y) std::memcpy(img.row(y), m.ptr(y), img.row_bytes());
    return img;
}

void write_image(const fs::path& file, const Image& img) {
    const std::string where = "image " + file.string();
    if (img.empty()) throw Error(where, "nothing to write (empty image)");
    const int type = img.format == PixelFormat::Bgr8 ? CV_8UC3 : CV_8UC4;
    cv::Mat m(img.height, img.width, type, const_cast<std::uint8_t*>(img.pixels.data()));
    cv::Mat out;
    if (img.format == PixelFormat::Rgba8)
        cv::cvtColor(m, out, cv::COLOR_RGBA2BGRA);
    else
        out = m;
    if (file.has_parent_path()) fs::create_directories(file.parent_path());
    bool ok = false;
    try {
        ok = cv::imwrite(file.string(), out);
    } catch (const cv::Exception& e) {
        throw Error(where, std::string("cannot encode: ") + e.err);
    }
    if (!ok) throw Error(where, "cannot write");
}

}  // namespace panoview::io
