#include <gtest/gtest.h>

#include <opencv2/calib3d.hpp>
#include <random>

#include "panoview/core/camera_model.hpp"
#include "panoview/core/error.hpp"
#include "expect_error.hpp"

using namespace panoview;

namespace {

CameraIntrinsics distorted() {
    CameraIntrinsics K = CameraIntrinsics::ideal(640, 480, 60);
    K.fy *= 1.01;
    K.cx += 3.2;
    K.cy -= 2.1;
    K.k1 = -0.28;
    K.k2 = 0.09;
    K.p1 = 0.0012;
    K.p2 = -0.0008;
    K.k3 = -0.01;
    return K;
}

cv::Mat camera_matrix(const CameraIntrinsics& K) {
    return (cv::Mat_<double>(3, 3) << K.fx, 0, K.cx, 0, K.fy, K.cy, 0, 0, 1);
}
cv::Mat dist_coeffs(const CameraIntrinsics& K) { return (cv::Mat_<double>(1, 5) << K.k1, K.k2, K.p1, K.p2, K.k3); }

}  // namespace

TEST(CameraModel, IdealCameraHasRequestedFieldOfView) {
    const CameraIntrinsics K = CameraIntrinsics::ideal(640, 480, 60);
    EXPECT_NEAR(K.fx, 320.0 / std::tan(deg_to_rad(30)), 1e-9);
    const auto px = project_point(K, {std::tan(deg_to_rad(30)), 0, 1});
    ASSERT_TRUE(px);
    EXPECT_NEAR(px->x(), K.cx + 320.0, 1e-9);
}

// The projection is OpenCV's, checked against cv::projectPoints itself.
TEST(CameraModel, ProjectionMatchesOpenCv) {
    const CameraIntrinsics K = distorted();
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> u(-0.6, 0.6);
    std::vector<cv::Point3d> pts;
    for (int i = 0; i < 500; ++i) pts.emplace_back(u(rng), u(rng) * 0.75, 1.0 + std::abs(u(rng)));
    std::vector<cv::Point2d> ref;
    cv::projectPoints(pts, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), camera_matrix(K), dist_coeffs(K), ref);
    for (size_t i = 0; i < pts.size(); ++i) {
        const auto px = project_point(K, {pts[i].x, pts[i].y, pts[i].z});
        ASSERT_TRUE(px);
        EXPECT_NEAR(px->x(), ref[i].x, 1e-9);
        EXPECT_NEAR(px->y(), ref[i].y, 1e-9);
    }
}

TEST(CameraModel, UnprojectionMatchesOpenCvUndistortPoints) {
    const CameraIntrinsics K = distorted();
    std::vector<cv::Point2d> px;
    for (int y = 0; y < 480; y += 37)
        for (int x = 0; x < 640; x += 41) px.emplace_back(x, y);
    std::vector<cv::Point2d> ref;
    // OpenCV's default iteration count is low; ask for convergence.
    cv::undistortPoints(px, ref, camera_matrix(K), dist_coeffs(K), cv::noArray(), cv::noArray(),
                        cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 100, 1e-12));
    for (size_t i = 0; i < px.size(); ++i) {
        const Vec3 r = unproject_pixel(K, {px[i].x, px[i].y});
        EXPECT_NEAR(r.x() / r.z(), ref[i].x, 1e-7);
        EXPECT_NEAR(r.y() / r.z(), ref[i].y, 1e-7);
    }
}

// Distort then undistort within 0.01 px over the whole image.
TEST(CameraModel, DistortionRoundTripWithinHundredthOfAPixel) {
    const CameraIntrinsics K = distorted();
    double worst = 0;
    for (int y = -1; y <= 480; y += 5)
        for (int x = -1; x <= 640; x += 5) {
            const Vec3 ray = unproject_pixel(K, {double(x), double(y)});
            const auto back = project_point(K, ray);
            ASSERT_TRUE(back);
            worst = std::max(worst, (*back - Vec2(x, y)).norm());
        }
    EXPECT_LT(worst, 0.01);
    RecordProperty("worst_px", std::to_string(worst));
}

TEST(CameraModel, BehindTheCameraDoesNotProject) {
    EXPECT_FALSE(project_point(distorted(), {0, 0, -1}));
    EXPECT_FALSE(project_point(distorted(), {1, 0, 0}));
}

TEST(CameraModel, ValidationNamesTheProblem) {
    CameraIntrinsics K = distorted();
    K.fx = std::nan("");
    EXPECT_EQ(test::error_message([&] { K.validate("left.yaml"); }), "left.yaml: camera parameters contain NaN or inf");
    K = distorted();
    K.width = 100000;
    EXPECT_THROW(K.validate("x"), Error);
    K = distorted();
    K.fy = -1;
    EXPECT_THROW(K.validate("x"), Error);
}
