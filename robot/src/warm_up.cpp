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

std::vector<StereoFrame> run_warm_up(RobotSource& src, const WarmUpSweep& sweep, TimeNs start, TimeNs settle) {
    std::vector<StereoFrame> frames;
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

double reachable_coverage(const std::vector<StereoFrame>& frames, const CameraModel& cam, const HeadLimits& L) {
    const CameraIntrinsics& K = cam.intrinsics;
    const double hx = rad_to_deg(std::atan((K.width / 2.0) / K.fx)), hy = rad_to_deg(std::atan((K.height / 2.0) / K.fy));
    const double lon0 = L.yaw_min - hx, lon1 = L.yaw_max + hx;
    const double lat0 = std::max(-90.0, L.pitch_min - hy), lat1 = std::min(90.0, L.pitch_max + hy);
    std::vector<PlacedCamera> placed;
    for (const auto& f : frames) placed.push_back(place_camera(cam, f.eyes[0].stamp.head));
    long total = 0, seen = 0;
    for (double lat = lat0; lat <= lat1; lat += 0.5)
        for (double lon = lon0; lon <= lon1; lon += 0.5) {
            ++total;
            const Vec3 d = direction_from_lon_lat(deg_to_rad(lon), deg_to_rad(lat));
            for (const auto& pc : placed) {
                const auto px = camera_pixel_for_direction(pc, d, 0.0);
                if (px && px->x() >= -0.5 && px->y() >= -0.5 && px->x() <= K.width - 0.5 && px->y() <= K.height - 0.5) {
                    ++seen;
                    break;
                }
            }
        }
    return total ? double(seen) / double(total) : 0.0;
}

}  // namespace panoview::robot
