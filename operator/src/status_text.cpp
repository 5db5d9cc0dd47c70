#include "panoview/operator/status_text.hpp"

#include <opencv2/imgproc.hpp>

#include <fmt/format.h>

#include <cstring>

namespace panoview::op {

std::vector<std::string> status_lines(const StatusInputs& in) {
    auto ms = [&](const char* name) {
        const double v = in.latency ? in.latency->recent(name) : -1;
        return v < 0 ? std::string("-") : fmt::format("{:.0f}", v);
    };
    const bool direct = in.mode == "direct";
    const std::string ahead = ms("prediction");
    std::vector<std::string> lines{
        fmt::format("{}{} | {:.1f} Hz of {:.0f}{}", in.mode, in.warm_up ? " | warm-up" : "", in.rate_hz, in.refresh_hz,
                    ahead == "-" ? std::string() : " | ahead " + ahead + " ms"),
        // Hershey fonts have no Greek: dt for the paper's delta-t.
        fmt::format("dt1 {} dt2 {} dt3 {} ms | perceived {} ms", ms("dt1"), ms("dt2"), ms("dt3"),
                    ms(direct ? "perceived direct" : "perceived panoramic")),
        fmt::format("frame age L {} R {} ms | clock {:+.1f} ms", ms("content age left"), ms("content age right"),
                    in.clock_offset_ms),
        fmt::format("dropped: {} on the link, {} waiting", in.dropped_link, in.dropped_waiting)};
    for (int e = 0; e < 2; ++e) {
        const char* eye = e == 0 ? "left" : "right";
        if (in.eye_age_ms[e] < 0) lines.push_back(fmt::format("! {} eye: no frame yet", eye));
        else if (in.eye_age_ms[e] > 1000) lines.push_back(fmt::format("! {} eye: no frame for {:.1f} s", eye, in.eye_age_ms[e] / 1000));
    }
    if (!in.shader_error.empty()) lines.push_back("! " + in.shader_error.substr(0, 60));
    return lines;
}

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
