#include <gtest/gtest.h>

#include <fstream>
#include <opencv2/core.hpp>

#include "image_compare.hpp"
#include "panoview/core/error.hpp"
#include "panoview/io/camera_yaml.hpp"
#include "expect_error.hpp"

using namespace panoview;
namespace fs = std::filesystem;

namespace {

fs::path dir() { return test::test_output_dir("io"); }

void write_text(const fs::path& p, const std::string& s) { std::ofstream(p) << s; }

std::string error_of(const fs::path& p) {
    return test::error_message([&] { io::load_camera_yaml(p); });
}

}  // namespace

// Written exactly as OpenCV's calibration sample writes it (cv::FileStorage, 5x1 distortion).
TEST(CameraYaml, ReadsOpenCvCalibrationOutput) {
    const fs::path p = dir() / "calib.yaml";
    {
        cv::FileStorage fs(p.string(), cv::FileStorage::WRITE);
        fs << "calibration_time" << "Sat Dec 12 2026";
        fs << "image_width" << 640 << "image_height" << 480;
        fs << "flags" << 0;
        fs << "camera_matrix" << (cv::Mat_<double>(3, 3) << 530.1, 0, 321.2, 0, 531.7, 242.9, 0, 0, 1);
        fs << "distortion_coefficients" << (cv::Mat_<double>(5, 1) << -0.21, 0.07, 0.001, -0.002, 0.003);
        fs << "avg_reprojection_error" << 0.31;
    }
    const CameraModel c = io::load_camera_yaml(p);
    EXPECT_EQ(c.intrinsics.width, 640);
    EXPECT_EQ(c.intrinsics.height, 480);
    EXPECT_DOUBLE_EQ(c.intrinsics.fx, 530.1);
    EXPECT_DOUBLE_EQ(c.intrinsics.fy, 531.7);
    EXPECT_DOUBLE_EQ(c.intrinsics.cx, 321.2);
    EXPECT_DOUBLE_EQ(c.intrinsics.cy, 242.9);
    EXPECT_DOUBLE_EQ(c.intrinsics.k1, -0.21);
    EXPECT_DOUBLE_EQ(c.intrinsics.k3, 0.003);
    EXPECT_TRUE(c.extrinsics.t_head_eye_m.isZero());
}

TEST(CameraYaml, RoundTripKeepsEyePlacement) {
    CameraModel c;
    c.intrinsics = CameraIntrinsics::ideal(320, 240, 70);
    c.intrinsics.k2 = 0.01;
    c.extrinsics.t_head_eye_m = Vec3(0.05, -0.034, 0.08);
    c.extrinsics.R_head_eye_deg = {1.5, -2, 0.25};
    const fs::path p = dir() / "roundtrip.yaml";
    io::save_camera_yaml(p, c);
    const CameraModel d = io::load_camera_yaml(p);
    EXPECT_DOUBLE_EQ(d.intrinsics.fx, c.intrinsics.fx);
    EXPECT_DOUBLE_EQ(d.intrinsics.k2, 0.01);
    EXPECT_TRUE(d.extrinsics.t_head_eye_m.isApprox(c.extrinsics.t_head_eye_m));
    EXPECT_DOUBLE_EQ(d.extrinsics.R_head_eye_deg.pitch, -2);
}

TEST(CameraYaml, BadFilesGiveErrorsNamingFileAndProblem) {
    EXPECT_EQ(error_of(dir() / "nope.yaml"), "camera " + (dir() / "nope.yaml").string() + ": file does not exist");

    const fs::path missing = dir() / "missing_matrix.yaml";
    write_text(missing, "%YAML:1.0\n---\nimage_width: 640\nimage_height: 480\n");
    EXPECT_NE(error_of(missing).find("missing camera_matrix"), std::string::npos) << error_of(missing);

    const fs::path garbage = dir() / "garbage.yaml";
    write_text(garbage, "\x01\x02 this is : : not [ yaml");
    EXPECT_NE(error_of(garbage).find(garbage.string()), std::string::npos) << error_of(garbage);

    const fs::path nan = dir() / "nan.yaml";
    {
        cv::FileStorage fs(nan.string(), cv::FileStorage::WRITE);
        fs << "image_width" << 640 << "image_height" << 480;
        fs << "camera_matrix" << (cv::Mat_<double>(3, 3) << std::nan(""), 0, 320, 0, 500, 240, 0, 0, 1);
    }
    EXPECT_NE(error_of(nan).find("NaN"), std::string::npos) << error_of(nan);

    const fs::path huge = dir() / "huge.yaml";
    {
        cv::FileStorage fs(huge.string(), cv::FileStorage::WRITE);
        fs << "image_width" << 1000000 << "image_height" << 480;
        fs << "camera_matrix" << (cv::Mat_<double>(3, 3) << 500, 0, 320, 0, 500, 240, 0, 0, 1);
    }
    EXPECT_NE(error_of(huge).find("outside 1..16384"), std::string::npos) << error_of(huge);

    const fs::path rational = dir() / "rational.yaml";
    {
        cv::FileStorage fs(rational.string(), cv::FileStorage::WRITE);
        fs << "image_width" << 640 << "image_height" << 480;
        fs << "camera_matrix" << (cv::Mat_<double>(3, 3) << 500, 0, 320, 0, 500, 240, 0, 0, 1);
        fs << "distortion_coefficients" << (cv::Mat_<double>(8, 1) << 0.1, 0, 0, 0, 0, 0.2, 0, 0);
    }
    EXPECT_NE(error_of(rational).find("not supported"), std::string::npos) << error_of(rational);
}
