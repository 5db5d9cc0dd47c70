#include "cpu_peer.hpp"

#include <opencv2/imgproc.hpp>

namespace panoview::bench {

CpuSplicer::CpuSplicer(AtlasSize atlas, double radius, double feather)
    : size_(atlas), radius_(radius), feather_(feather), atlas_(atlas.height, atlas.width, CV_8UC4, cv::Scalar::all(0)) {}

void CpuSplicer::splice(const CameraModel& cam, const StampedFrame& f) {
    const PlacedCamera pc = place_camera(cam, f.stamp.head);
    const CameraIntrinsics& K = cam.intrinsics;
    // Frames come as the operator decodes them (RGBA) or raw (BGR); the atlas is RGBA.
    const int channels = bytes_per_pixel(f.image->format);
    const bool rgb_order = f.image->format == PixelFormat::Rgba8;
    const cv::Mat src(f.image->height, f.image->width, CV_8UC(channels), const_cast<std::uint8_t*>(f.image->pixels.data()));
    for (const TexelRect& r : atlas_footprint(size_, pc, radius_)) {
        mapx_.create(r.h, r.w, CV_32F);
        mapy_.create(r.h, r.w, CV_32F);
        weight_.create(r.h, r.w, CV_32F);
        cv::parallel_for_(cv::Range(0, r.h), [&](const cv::Range& rows) {
            for (int y = rows.start; y < rows.end; ++y)
                for (int x = 0; x < r.w; ++x) {
                    const Vec3 d = atlas_direction_from_pixel(size_, {r.x0 + x + 0.5, r.y0 + y + 0.5});
                    const auto px = camera_pixel_for_direction(pc, d, radius_);
                    float w = 0, mx = -1, my = -1;
                    if (px) {
                        const double e = std::min(std::min(px->x() + 0.5, K.width - 0.5 - px->x()),
                                                  std::min(px->y() + 0.5, K.height - 0.5 - px->y()));
                        if (e > 0) {
                            const double t = std::clamp(e / feather_, 0.0, 1.0);
                            w = float(t * t * (3 - 2 * t));
                            mx = float(px->x());
                            my = float(px->y());
                        }
                    }
                    mapx_.at<float>(y, x) = mx;
                    mapy_.at<float>(y, x) = my;
                    weight_.at<float>(y, x) = w;
                }
        });
        cv::Mat sampled;
        cv::remap(src, sampled, mapx_, mapy_, cv::INTER_LINEAR, cv::BORDER_REPLICATE);
        cv::Mat roi = atlas_(cv::Rect(r.x0, r.y0, r.w, r.h));
        cv::parallel_for_(cv::Range(0, r.h), [&](const cv::Range& rows) {
            for (int y = rows.start; y < rows.end; ++y)
                for (int x = 0; x < r.w; ++x) {
                    const float w = weight_.at<float>(y, x);
                    if (w <= 0) continue;
                    cv::Vec4b& o = roi.at<cv::Vec4b>(y, x);
                    const uchar* c = sampled.ptr<uchar>(y) + std::ptrdiff_t(x) * channels;
                    const float oa = o[3] / 255.f, a = w + oa * (1 - w);
                    for (int k = 0; k < 3; ++k)
                        o[k] = cv::saturate_cast<uchar>((c[rgb_order ? k : 2 - k] * w + o[k] * oa * (1 - w)) / std::max(a, 1e-6f));
                    o[3] = cv::saturate_cast<uchar>(a * 255);
                }
        });
    }
}

CpuStereoPass::CpuStereoPass(const HmdProfile& hmd, const std::array<CameraModel, 2>& cams, AtlasSize atlas, double radius)
    : hmd_(hmd), cams_(cams), atlas_(atlas), radius_(radius) {
    for (int e = 0; e < 2; ++e)
        for (int ch = 0; ch < 3; ++ch) {
            cv::Mat& t = tangents_[e][ch];
            t.create(hmd.eye_height_px, hmd.eye_width_px, CV_32FC2);
            for (int y = 0; y < t.rows; ++y)
                for (int x = 0; x < t.cols; ++x) {
                    const Vec2 v = lens_tangent(hmd, Eye(e), {x + 0.5, y + 0.5}, ch);
                    t.at<cv::Vec2f>(y, x) = {float(v.x()), float(v.y())};
                }
        }
}

void CpuStereoPass::render(const std::array<const cv::Mat*, 2>& atlases, const YprDeg& pose, cv::Mat& out) {
    out.create(hmd_.panel_height_px(), hmd_.panel_width_px(), CV_8UC4);
    const Mat3 R_hmd = rotation_from_ypr(pose);
    for (int e = 0; e < 2; ++e) {
        const Mat3 R = R_hmd * rotation_from_ypr(hmd_.eye_calibration[e]);
        const Vec3 t = cams_[e].extrinsics.t_head_eye_m;
        const Vec3 origin = R_hmd * t - t;
        std::vector<cv::Mat> planes;
        cv::split(*atlases[e], planes);
        cv::Mat eye_out(out, cv::Rect(e * hmd_.eye_width_px, 0, hmd_.eye_width_px, hmd_.eye_height_px));
        std::vector<cv::Mat> result(4);
        for (int ch = 0; ch < 3; ++ch) {
            const cv::Mat& tan = tangents_[e][ch];
            mapx_.create(tan.rows, tan.cols, CV_32F);
            mapy_.create(tan.rows, tan.cols, CV_32F);
            cv::parallel_for_(cv::Range(0, tan.rows), [&](const cv::Range& rows) {
                for (int y = rows.start; y < rows.end; ++y)
                    for (int x = 0; x < tan.cols; ++x) {
                        const cv::Vec2f tv = tan.at<cv::Vec2f>(y, x);
                        const Vec3 ray = R * Vec3(1.0, -tv[0], tv[1]);
                        const Vec2 p = atlas_pixel_from_direction(atlas_, sphere_direction(origin, ray, radius_));
                        mapx_.at<float>(y, x) = float(p.x() - 0.5);
                        mapy_.at<float>(y, x) = float(p.y() - 0.5);
                    }
            });
            cv::remap(planes[ch], result[ch], mapx_, mapy_, cv::INTER_LINEAR, cv::BORDER_WRAP);
            // Coverage with the green channel's lookup, so callers can tell seen from unseen.
            if (ch == 1) cv::remap(planes[3], result[3], mapx_, mapy_, cv::INTER_LINEAR, cv::BORDER_WRAP);
        }
        cv::merge(result, eye_out);
    }
}

}  // namespace panoview::bench
