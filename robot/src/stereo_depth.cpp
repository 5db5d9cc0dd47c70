#include "panoview/robot/stereo_depth.hpp"

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <string>

#include "panoview/core/error.hpp"

namespace panoview::robot {

namespace {

// A camera at half resolution: pixel centres (x + 0.5) / 2 - 0.5.
cv::Mat half_k(const CameraIntrinsics& K) {
    return (cv::Mat_<double>(3, 3) << K.fx / 2, 0, (K.cx + 0.5) / 2 - 0.5, 0, K.fy / 2, (K.cy + 0.5) / 2 - 0.5, 0, 0, 1);
}
cv::Mat dist(const CameraIntrinsics& K) { return (cv::Mat_<double>(1, 5) << K.k1, K.k2, K.p1, K.p2, K.k3); }
cv::Mat to_cv(const Mat3& m) {
    cv::Mat out(3, 3, CV_64F);
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) out.at<double>(r, c) = m(r, c);
    return out;
}

cv::Mat grey_half(const Image& img) {
    const int type = img.format == PixelFormat::Bgr8 ? CV_8UC3 : CV_8UC4;
    const cv::Mat m(img.height, img.width, type, const_cast<std::uint8_t*>(img.pixels.data()));
    cv::Mat grey, half;
    cv::cvtColor(m, grey, img.format == PixelFormat::Bgr8 ? cv::COLOR_BGR2GRAY
                          : img.format == PixelFormat::Bgra8 ? cv::COLOR_BGRA2GRAY
                                                             : cv::COLOR_RGBA2GRAY);
    cv::resize(grey, half, cv::Size(img.width / 2, img.height / 2), 0, 0, cv::INTER_AREA);
    return half;
}

}  // namespace

struct StereoDepth::Impl {
    std::array<CameraModel, 2> cams;
    StereoDepthConfig cfg;
    cv::Size size;
    double baseline = 0, f_rect = 0;
    std::array<cv::Mat, 2> map1, map2;        ///< rectification maps, per eye
    std::array<cv::Mat, 2> rect_pt;           ///< per half-res original pixel: its rectified position (CV_32FC2)
    std::array<double, 2> cx_rect{}, cy_rect{};
    cv::Ptr<cv::StereoSGBM> sgbm;
};

StereoDepth::StereoDepth(const std::array<CameraModel, 2>& cams, StereoDepthConfig cfg) : impl_(std::make_unique<Impl>()) {
    Impl& I = *impl_;
    I.cams = cams;
    I.cfg = cfg;
    const CameraIntrinsics &KL = cams[0].intrinsics, &KR = cams[1].intrinsics;
    KL.validate("stereo depth: left camera");
    KR.validate("stereo depth: right camera");
    if (KL.width != KR.width || KL.height != KR.height || KL.width % 2 || KL.height % 2)
        throw Error("stereo depth", "the two cameras must have the same even image size");
    if (!(cfg.near_m > 0) || cfg.block_px < 3 || cfg.block_px % 2 == 0 || cfg.every < 1)
        throw Error("stereo depth", "nearest range must be > 0, the block odd and >= 3, every >= 1");
    I.size = cv::Size(KL.width / 2, KL.height / 2);
    // Head-fixed extrinsics: X_right = R X_left + T in OpenCV camera axes.
    std::array<Mat3, 2> R_head_cam;
    for (int e = 0; e < 2; ++e)
        R_head_cam[e] = rotation_from_ypr(cams[e].extrinsics.R_head_eye_deg) * T_cv_rep().transpose();
    const Mat3 R = R_head_cam[1].transpose() * R_head_cam[0];
    const Vec3 T = R_head_cam[1].transpose() * (cams[0].extrinsics.t_head_eye_m - cams[1].extrinsics.t_head_eye_m);
    I.baseline = T.norm();
    if (!(I.baseline > 0.005)) throw Error("stereo depth", "the cameras are less than 5 mm apart: no stereo baseline");
    cv::Mat R1, R2, P1, P2, Q;
    const cv::Mat Tcv = (cv::Mat_<double>(3, 1) << T.x(), T.y(), T.z());
    const std::array<cv::Mat, 2> K{half_k(KL), half_k(KR)}, D{dist(KL), dist(KR)};
    // alpha 1: every source pixel stays in the rectified images (each gets a range).
    cv::stereoRectify(K[0], D[0], K[1], D[1], I.size, to_cv(R), Tcv, R1, R2, P1, P2, Q, cv::CALIB_ZERO_DISPARITY, 1.0,
                      I.size);
    const std::array<cv::Mat, 2> Rr{R1, R2}, Pr{P1, P2};
    I.f_rect = P1.at<double>(0, 0);
    for (int e = 0; e < 2; ++e) {
        cv::initUndistortRectifyMap(K[e], D[e], Rr[e], Pr[e], I.size, CV_16SC2, I.map1[e], I.map2[e]);
        I.cx_rect[e] = Pr[e].at<double>(0, 2);
        I.cy_rect[e] = Pr[e].at<double>(1, 2);
        std::vector<cv::Point2f> src, dst;
        src.reserve(std::size_t(I.size.area()));
        for (int y = 0; y < I.size.height; ++y)
            for (int x = 0; x < I.size.width; ++x) src.emplace_back(float(x), float(y));
        cv::undistortPoints(src, dst, K[e], D[e], Rr[e], Pr[e]);
        I.rect_pt[e] = cv::Mat(dst, true).reshape(2, I.size.height);
    }
    // Disparities down to the nearest trusted range, in whole multiples of 16.
    const int max_disp = int(std::ceil(I.f_rect * I.baseline / cfg.near_m));
    const int num_disp = std::max(16, (max_disp + 15) / 16 * 16);
    const int b = cfg.block_px;
    I.sgbm = cv::StereoSGBM::create(0, num_disp, b, 8 * b * b, 32 * b * b, -1, 0, 10, 100, 2, cv::StereoSGBM::MODE_SGBM_3WAY);
}

StereoDepth::~StereoDepth() = default;
double StereoDepth::baseline_m() const { return impl_->baseline; }

std::array<DepthImage, 2> StereoDepth::compute(const Image& left, const Image& right) {
    Impl& I = *impl_;
    for (const Image* img : {&left, &right})
        if (img->width != I.cams[0].intrinsics.width || img->height != I.cams[0].intrinsics.height ||
            img->pixels.size() != img->row_bytes() * std::size_t(img->height))
            throw Error("stereo depth", "image of " + std::to_string(img->width) + "x" + std::to_string(img->height) +
                                            " does not fit the cameras");
    const std::array<cv::Mat, 2> grey{grey_half(left), grey_half(right)};
    std::array<cv::Mat, 2> rect;
    for (int e = 0; e < 2; ++e) cv::remap(grey[e], rect[e], I.map1[e], I.map2[e], cv::INTER_LINEAR);
    // Left on right, and right on left (mirrored, so the matcher's left-reference search
    // runs the other way): disparities in 1/16 pixel.
    std::array<cv::Mat, 2> disp;
    I.sgbm->compute(rect[0], rect[1], disp[0]);
    cv::Mat fl, fr, dr;
    cv::flip(rect[1], fl, 1);
    cv::flip(rect[0], fr, 1);
    I.sgbm->compute(fl, fr, dr);
    cv::flip(dr, disp[1], 1);
    const int W = I.size.width, H = I.size.height;
    // The left-right check: a disparity stands where the other way, at the pixel it names,
    // agrees (else an occlusion or a mismatch).
    auto valid = [&](int e, int x, int y, double& d) {
        const short v = disp[e].at<short>(y, x);
        if (v <= 0) return false;
        d = v / 16.0;
        const int xo = e == 0 ? int(std::lround(x - d)) : int(std::lround(x + d));
        if (xo < 0 || xo >= W) return false;
        const short o = disp[1 - e].at<short>(y, xo);
        return o > 0 && std::abs(o / 16.0 - d) <= I.cfg.lr_tolerance_px;
    };
    std::array<DepthImage, 2> out{DepthImage(W, H), DepthImage(W, H)};
    for (int e = 0; e < 2; ++e) {
        const cv::Mat& pts = I.rect_pt[e];
        for (int y = 0; y < H; ++y)
            for (int x = 0; x < W; ++x) {
                const cv::Vec2f p = pts.at<cv::Vec2f>(y, x);
                const int u = int(std::lround(p[0])), v = int(std::lround(p[1]));
                double d = 0;
                if (u < 0 || v < 0 || u >= W || v >= H || !valid(e, u, v, d)) continue;
                const double z = I.f_rect * I.baseline / d;
                const double a = (p[0] - I.cx_rect[e]) / I.f_rect, b = (p[1] - I.cy_rect[e]) / I.f_rect;
                out[e].range_mm[std::size_t(y) * W + x] = range_to_mm(z * std::sqrt(1 + a * a + b * b), I.cfg.near_m);
            }
    }
    return out;
}

int StereoDepth::attach(std::vector<StampedFrame>& frames) {
    // The newest left and right that agree in exposure and head orientation.
    StampedFrame *l = nullptr, *r = nullptr;
    for (auto it = frames.rbegin(); it != frames.rend() && !(l && r); ++it) {
        if (!it->image) continue;
        StampedFrame*& slot = it->stamp.eye == Eye::Left ? l : r;
        if (!slot) slot = &*it;
    }
    if (!l || !r) return 0;
    if (std::llabs(l->stamp.capture_time_ns - r->stamp.capture_time_ns) > impl_->cfg.max_pair_skew_ns) return 0;
    if (rotation_angle_deg(l->stamp.head, r->stamp.head) > impl_->cfg.max_head_motion_deg) return 0;
    if (pairs_seen_++ % std::uint64_t(impl_->cfg.every) != 0) return 0;
    auto d = compute(*l->image, *r->image);
    l->depth = std::make_shared<DepthImage>(std::move(d[0]));
    r->depth = std::make_shared<DepthImage>(std::move(d[1]));
    ++matched_;
    return 1;
}

}  // namespace panoview::robot
