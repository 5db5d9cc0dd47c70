#include "panoview/io/camera_yaml.hpp"

#include <opencv2/core.hpp>

#include "panoview/core/error.hpp"

namespace panoview::io {

namespace fs = std::filesystem;

namespace {

std::vector<double> read_vector(const cv::FileNode& n, const std::string& where, const char* key, size_t want) {
    std::vector<double> v;
    if (n.empty()) return v;
    if (n.isSeq()) {
        for (const auto& e : n) v.push_back(static_cast<double>(e));
    } else {
        cv::Mat m;
        n >> m;
        m.convertTo(m, CV_64F);
        v.assign(m.begin<double>(), m.end<double>());
    }
    if (v.size() != want)
        throw Error(where, std::string(key) + " has " + std::to_string(v.size()) + " values, expected " +
                               std::to_string(want));
    return v;
}

}  // namespace

CameraModel load_camera_yaml(const fs::path& file) {
    const std::string where = "camera " + file.string();
    std::error_code ec;
    if (!fs::is_regular_file(file, ec)) throw Error(where, "file does not exist");
    cv::FileStorage fsr;
    try {
        if (!fsr.open(file.string(), cv::FileStorage::READ)) throw Error(where, "cannot open as OpenCV YAML");
    } catch (const cv::Exception& e) {
        throw Error(where, std::string("not a valid OpenCV YAML file: ") + e.err);
    }
    CameraModel cam;
    try {
        cv::Mat K, D;
        fsr["camera_matrix"] >> K;
        fsr["distortion_coefficients"] >> D;
        if (K.empty()) throw Error(where, "missing camera_matrix");
        if (K.rows != 3 || K.cols != 3) throw Error(where, "camera_matrix must be 3x3");
        K.convertTo(K, CV_64F);
        if (fsr["image_width"].empty() || fsr["image_height"].empty())
            throw Error(where, "missing image_width or image_height");
        auto& in = cam.intrinsics;
        in.width = static_cast<int>(fsr["image_width"]);
        in.height = static_cast<int>(fsr["image_height"]);
        in.fx = K.at<double>(0, 0);
        in.fy = K.at<double>(1, 1);
        in.cx = K.at<double>(0, 2);
        in.cy = K.at<double>(1, 2);
        if (!D.empty()) {
            D.convertTo(D, CV_64F);
            const size_t n = D.total();
            // OpenCV writes 4, 5, 8, 12 or 14 coefficients; panoview models the first five.
            if (n < 4) throw Error(where, "distortion_coefficients needs at least 4 values");
            const double* d = D.ptr<double>();
            for (size_t i = 5; i < n; ++i)
                if (d[i] != 0)
                    throw Error(where, "distortion coefficients beyond k3 (rational/thin-prism) are not supported");
            in.k1 = d[0];
            in.k2 = d[1];
            in.p1 = d[2];
            in.p2 = d[3];
            in.k3 = n > 4 ? d[4] : 0.0;
        }
        if (auto t = read_vector(fsr["eye_position_m"], where, "eye_position_m", 3); !t.empty())
            cam.extrinsics.t_head_eye_m = Vec3(t[0], t[1], t[2]);
        if (auto r = read_vector(fsr["eye_orientation_deg"], where, "eye_orientation_deg", 3); !r.empty())
            cam.extrinsics.R_head_eye_deg = {r[0], r[1], r[2]};
    } catch (const cv::Exception& e) {
        throw Error(where, std::string("malformed entry: ") + e.err);
    }
    cam.intrinsics.validate(where);
    if (!cam.extrinsics.t_head_eye_m.allFinite() || !cam.extrinsics.R_head_eye_deg.is_finite())
        throw Error(where, "eye placement contains NaN or inf");
    return cam;
}

void save_camera_yaml(const fs::path& file, const CameraModel& cam) {
    cv::FileStorage fsw(file.string(), cv::FileStorage::WRITE);
    if (!fsw.isOpened()) throw Error("camera " + file.string(), "cannot write");
    const auto& in = cam.intrinsics;
    fsw << "image_width" << in.width << "image_height" << in.height;
    const cv::Mat K = (cv::Mat_<double>(3, 3) << in.fx, 0, in.cx, 0, in.fy, in.cy, 0, 0, 1);
    const cv::Mat D = (cv::Mat_<double>(1, 5) << in.k1, in.k2, in.p1, in.p2, in.k3);
    fsw << "camera_matrix" << K << "distortion_coefficients" << D;
    const auto& t = cam.extrinsics.t_head_eye_m;
    const auto& r = cam.extrinsics.R_head_eye_deg;
    fsw << "eye_position_m" << std::vector<double>{t.x(), t.y(), t.z()};
    fsw << "eye_orientation_deg" << std::vector<double>{r.yaw, r.pitch, r.roll};
}

}  // namespace panoview::io
