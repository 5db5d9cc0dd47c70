#include <algorithm>
#include <cmath>

#include "panoview/core/panorama_geometry.hpp"
#include "panoview/robot/source.hpp"

namespace panoview::robot {

WarmUpSweep WarmUpSweep::corners(const HeadLimits& s, double f) {
    WarmUpSweep w;
    const double y0 = f * s.yaw_min, y1 = f * s.yaw_max, p0 = f * s.pitch_min, p1 = f * s.pitch_max;
    w.waypoints = {{0, 0, 0}, {y1, p1, 0}, {y0, p1, 0}, {y0, p0, 0}, {y1, p0, 0}, {0, 0, 0}};
    return w;
}

std::vector<StampedFrame> run_warm_up(RobotSource& src, const WarmUpSweep& sweep, TimeNs start, TimeNs settle) {
    std::vector<StampedFrame> frames;
    std::vector<EncoderSample> states;
    TimeNs t = start;
    for (const YprDeg& w : sweep.waypoints) {
        // Stream the waypoint as a real operator would (30 Hz), so the watchdog stays quiet.
        const TimeNs end = t + settle + sweep.dwell_ns;
        for (; t < end; t += 33'333'333) {
            src.command(w, t);
            src.advance_to(t, frames, states);
        }
    }
    return frames;
}

CoverageTracker::CoverageTracker(const CameraModel& cam, const HeadLimits& L, double step) : cam_(&cam) {
    const CameraIntrinsics& K = cam.intrinsics;
    const double hx = rad_to_deg(std::atan((K.width / 2.0) / K.fx)), hy = rad_to_deg(std::atan((K.height / 2.0) / K.fy));
    const double lon0 = L.yaw_min - hx, lon1 = L.yaw_max + hx;
    const double lat0 = std::max(-90.0, L.pitch_min - hy), lat1 = std::min(90.0, L.pitch_max + hy);
    for (double lat = lat0; lat <= lat1; lat += step)
        for (double lon = lon0; lon <= lon1; lon += step) cells_.push_back(direction_from_lon_lat(deg_to_rad(lon), deg_to_rad(lat)));
    covered_.assign(cells_.size(), false);
    // The image's half diagonal, widened for lens distortion and the eye's offset.
    cos_reach_ = std::cos(std::min(kPi / 2, std::atan(std::hypot(K.width / 2.0 / K.fx, K.height / 2.0 / K.fy)) * 1.3));
}

void CoverageTracker::add(const YprDeg& head) {
    const CameraIntrinsics& K = cam_->intrinsics;
    const PlacedCamera pc = place_camera(*cam_, head);
    const Vec3 axis = pc.R_world_cam * Vec3(0, 0, 1);  // OpenCV optical axis
    for (std::size_t i = 0; i < cells_.size(); ++i) {
        if (covered_[i] || cells_[i].dot(axis) < cos_reach_) continue;
        const auto px = camera_pixel_for_direction(pc, cells_[i], 0.0);
        if (px && px->x() >= -0.5 && px->y() >= -0.5 && px->x() <= K.width - 0.5 && px->y() <= K.height - 0.5) {
            covered_[i] = true;
            ++seen_;
        }
    }
}

double reachable_coverage(const std::vector<StampedFrame>& frames, const CameraModel& cam, const HeadLimits& L) {
    CoverageTracker t(cam, L);
    for (const auto& f : frames)
        if (f.stamp.eye == Eye::Left) t.add(f.stamp.head);
    return t.fraction();
}

}  // namespace panoview::robot
