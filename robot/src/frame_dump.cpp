#include "panoview/robot/frame_dump.hpp"

#include <cstdio>

#include "panoview/io/camera_yaml.hpp"
#include "panoview/io/frame_index.hpp"
#include "panoview/io/image_io.hpp"

namespace panoview::robot {

FrameDumpResult dump_frames(RobotSource& src, const std::optional<WarmUpSweep>& sweep, TimeNs duration_ns,
                            const std::filesystem::path& dir) {
    FrameDumpResult res;
    std::filesystem::create_directories(dir / "frames");
    std::vector<StampedFrame> frames;
    std::vector<EncoderSample> states;
    TimeNs t = 0;
    if (sweep) {
        frames = run_warm_up(src, *sweep, 0);
        t = frames.empty() ? 0 : frames.back().stamp.capture_time_ns;
        res.warm_up_frames = frames.size();
        res.warm_up_coverage = reachable_coverage(frames, src.cameras()[0], src.limits());
    }
    for (const TimeNs end = t + duration_ns; t < end; t += 10'000'000) src.advance_to(t, frames, states);
    std::vector<io::FrameRecord> recs;
    for (const auto& e : frames) {
        char name[64];
        std::snprintf(name, sizeof name, "frames/%s_%05llu.jpg", eye_name(e.stamp.eye), (unsigned long long)e.stamp.sequence);
        io::FrameRecord rec;
        rec.stamp = e.stamp;
        rec.image = dir / name;
        io::write_image(rec.image, *e.image);
        recs.push_back(rec);
    }
    io::write_frame_index(dir / "index.csv", recs);
    const auto cams = src.cameras();
    io::save_camera_yaml(dir / "left.yaml", cams[0]);
    io::save_camera_yaml(dir / "right.yaml", cams[1]);
    res.frames = frames.size();
    return res;
}

}  // namespace panoview::robot
