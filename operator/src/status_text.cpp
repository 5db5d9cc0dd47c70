#include "panoview/operator/status_text.hpp"

#include <opencv2/imgproc.hpp>

#include <cstring>

namespace panoview::op {

Image render_status_panel(const std::vector<std::string>& lines, int width) {
    const int line_h = 22, pad = 8;
    const int height = pad * 2 + line_h * int(std::max<std::size_t>(lines.size(), 1));
    cv::Mat m(height, width, CV_8UC4, cv::Scalar(16, 16, 16, 170));  // RGBA, translucent dark
    for (size_t i = 0; i < lines.size(); ++i) {
        const bool error = lines[i].rfind("!", 0) == 0;
        cv::putText(m, lines[i], {pad, pad + line_h * int(i) + 16}, cv::FONT_HERSHEY_SIMPLEX, 0.5,
                    error ? cv::Scalar(255, 90, 60, 255) : cv::Scalar(235, 235, 235, 255), 1, cv::LINE_AA);
    }
    Image img(width, height, PixelFormat::Rgba8);
    std::memcpy(img.pixels.data(), m.data, img.pixels.size());
    return img;
}

}  // namespace panoview::op
