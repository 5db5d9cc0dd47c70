// panoview demo-data: writes the built-in demo data set (assets/demo): a procedural room
// seen by two iCub-like eye cameras over the paper's warm-up sweep, as JPEG frames with
// an index and OpenCV calibration files. Regenerate with
//   panoview demo-data --out assets/demo
// The room is an equirectangular picture on a sphere of `radius` metres around the head;
// the frames are rendered on the CPU (cv::remap), independently of the GPU path.
#include <spdlog/spdlog.h>

#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "commands.hpp"
#include "panoview/core/error.hpp"
#include "panoview/core/panorama_geometry.hpp"
#include "panoview/io/camera_yaml.hpp"
#include "panoview/io/frame_index.hpp"

namespace panoview::app {

namespace fs = std::filesystem;

namespace {

cv::Vec3b hsv_bgr(double h, double s, double v) {
    cv::Mat hsv(1, 1, CV_8UC3, cv::Scalar(h / 2, s * 255, v * 255)), bgr;
    cv::cvtColor(hsv, bgr, cv::COLOR_HSV2BGR);
    return bgr.at<cv::Vec3b>(0, 0);
}

// The room: floor checker 1.2 m below the eyes, walls of coloured panels per 30 deg of
// longitude with a label at eye height, a graded ceiling, and a sun-like disc up high.
cv::Mat make_world(int W, int H) {
    cv::Mat world(H, W, CV_8UC3);
    std::array<cv::Vec3b, 12> panel;
    for (int i = 0; i < 12; ++i) panel[i] = hsv_bgr(i * 30.0, 0.45, 0.85);
    for (int y = 0; y < H; ++y) {
        const double lat = (0.5 - (y + 0.5) / H) * kPi;
        for (int x = 0; x < W; ++x) {
            const double lon = (0.5 - (x + 0.5) / W) * 2 * kPi;
            const Vec3 d = direction_from_lon_lat(lon, lat);
            cv::Vec3b c;
            const double lat_deg = rad_to_deg(lat), lon_deg = rad_to_deg(lon);
            if (lat_deg < -22) {
                const double s = 1.2 / -d.z();
                const int cx = int(std::floor(d.x() * s / 0.4)), cy = int(std::floor(d.y() * s / 0.4));
                c = ((cx + cy) & 1) ? cv::Vec3b(70, 90, 110) : cv::Vec3b(200, 210, 220);
            } else if (lat_deg > 35) {
                const double t = (lat_deg - 35) / 55;
                c = cv::Vec3b(cv::saturate_cast<uchar>(235 - 60 * t), cv::saturate_cast<uchar>(215 - 80 * t),
                              cv::saturate_cast<uchar>(190 - 120 * t));
            } else {
                const double sector = std::floor((lon_deg + 180.0) / 30.0);
                c = panel[int(sector) % 12];
                // Fine vertical slats and a dado rail give texture for alignment checks.
                const double f = std::fmod(lon_deg + 360.0, 3.0);
                if (f < 0.25) c = c * 0.7;
                if (std::abs(lat_deg + 8) < 0.6) c = cv::Vec3b(40, 40, 40);
                const double sd = std::fmod(lon_deg + 180.0, 30.0);
                if (sd < 0.5 || sd > 29.5) c = cv::Vec3b(25, 25, 25);
            }
            world.at<cv::Vec3b>(y, x) = c;
        }
    }
    // Labels: the longitude of each panel centre, readable from the head's position.
    for (int i = -6; i < 6; ++i) {
        const double lon_deg = i * 30.0 + 15.0;
        const int x = int((0.5 - lon_deg / 360.0) * W);
        const int y = int((0.5 - 8.0 / 180.0) * H);
        const std::string label = std::to_string(int(lon_deg));
        const double scale = W / 1400.0;
        int base = 0;
        const cv::Size sz = cv::getTextSize(label, cv::FONT_HERSHEY_DUPLEX, scale, 3, &base);
        cv::putText(world, label, {x - sz.width / 2, y}, cv::FONT_HERSHEY_DUPLEX, scale, cv::Scalar(20, 20, 20),
                    std::max(2, W / 1000), cv::LINE_AA);
    }
    cv::circle(world, {int(0.5 * W), int((0.5 - 60.0 / 180.0) * H)}, W / 90, cv::Scalar(120, 230, 255), -1,
               cv::LINE_AA);
    return world;
}

// Renders what a camera sees of the world sphere. The room is one sphere centred on the
// neck's rotation centre, seen from each eye's actual position: so the two eyes see it
// with real disparity (unlike panoview's per-eye proxy spheres, which are centred on the
// eyes' rest positions).
cv::Mat render_view(const cv::Mat& world, const CameraModel& cam, const YprDeg& head, double radius) {
    const CameraIntrinsics& K = cam.intrinsics;
    const PlacedCamera pc = place_camera(cam, head);
    const Vec3 centre_from_neck = rotation_from_ypr(head) * cam.extrinsics.t_head_eye_m;
    cv::Mat mx(K.height, K.width, CV_32F), my(K.height, K.width, CV_32F);
    const AtlasSize ws{world.cols, world.rows};
    for (int y = 0; y < K.height; ++y)
        for (int x = 0; x < K.width; ++x) {
            const Vec3 ray = pc.R_world_cam * unproject_pixel(K, {double(x), double(y)});
            const Vec3 d = sphere_direction(centre_from_neck, ray, radius);
            const Vec2 p = atlas_pixel_from_direction(ws, d);
            mx.at<float>(y, x) = float(p.x() - 0.5);
            my.at<float>(y, x) = float(p.y() - 0.5);
        }
    cv::Mat out;
    cv::remap(world, out, mx, my, cv::INTER_LINEAR, cv::BORDER_WRAP);
    return out;
}

struct DemoOptions {
    fs::path out = "assets/demo";
    int world_width = 4096;
    double radius = 3.0;
    int jpeg_quality = 90;
};

void run_demo_data(const DemoOptions& o) {
    fs::create_directories(o.out / "frames");
    // iCub-like eyes: 640x480, 60 deg horizontal FOV, 68 mm baseline, ahead of and above
    // the neck's rotation centre, with a mild barrel distortion to exercise undistortion.
    std::array<CameraModel, 2> cams;
    for (int e = 0; e < 2; ++e) {
        cams[e].intrinsics = CameraIntrinsics::ideal(640, 480, 60.0);
        cams[e].intrinsics.k1 = -0.12;
        cams[e].intrinsics.k2 = 0.04;
        cams[e].intrinsics.p1 = 0.0005;
        cams[e].intrinsics.p2 = -0.0003;
        cams[e].extrinsics.t_head_eye_m = Vec3(0.054, e == 0 ? 0.034 : -0.034, 0.082);
    }
    io::save_camera_yaml(o.out / "left.yaml", cams[0]);
    io::save_camera_yaml(o.out / "right.yaml", cams[1]);

    spdlog::info("demo-data: building the {}x{} world", o.world_width, o.world_width / 2);
    const cv::Mat world = make_world(o.world_width, o.world_width / 2);
    // The warm-up sweep: centre, then a grid reaching the four corners near the joint
    // limits (yaw +-45, pitch -30..22 on the iCub), 30 fps apart.
    std::vector<YprDeg> poses{{0, 0, 0}};
    for (double p : {18.0, 0.0, -25.0})
        for (double y : {-40.0, -20.0, 0.0, 20.0, 40.0})
            if (!(p == 0 && y == 0)) poses.push_back({y, p, 0});
    std::vector<io::FrameRecord> recs;
    const TimeNs t0 = 1'000'000'000, dt = 33'333'333;
    for (size_t i = 0; i < poses.size(); ++i) {
        for (int e = 0; e < 2; ++e) {
            io::FrameRecord r;
            r.stamp.eye = Eye(e);
            r.stamp.capture_time_ns = t0 + TimeNs(i) * dt;
            r.stamp.head = poses[i];
            char name[64];
            std::snprintf(name, sizeof name, "frames/%s_%03zu.jpg", eye_name(Eye(e)), i);
            r.image = o.out / name;
            const cv::Mat img = render_view(world, cams[e], poses[i], o.radius);
            if (!cv::imwrite(r.image.string(), img, {cv::IMWRITE_JPEG_QUALITY, o.jpeg_quality}))
                throw Error("demo-data", "cannot write " + r.image.string());
            recs.push_back(r);
        }
    }
    io::write_frame_index(o.out / "index.csv", recs);
    cv::imwrite((o.out / "world.jpg").string(), world, {cv::IMWRITE_JPEG_QUALITY, 85});
    spdlog::info("demo-data: wrote {} frames to {}", recs.size(), o.out.string());
}

}  // namespace

void add_demo_data_command(CLI::App& app) {
    auto o = std::make_shared<DemoOptions>();
    CLI::App* c = app.add_subcommand("demo-data", "Write the built-in demo data set (procedural room, warm-up sweep)");
    c->add_option("--out", o->out, "output directory")->capture_default_str();
    c->add_option("--world-width", o->world_width, "width of the world panorama")->capture_default_str();
    c->add_option("--radius", o->radius, "distance of the room's walls, metres")->capture_default_str();
    c->add_option("--jpeg-quality", o->jpeg_quality, "JPEG quality")->capture_default_str();
    c->callback([o] { run_demo_data(*o); });
}

}  // namespace panoview::app
