#include "panoview/robot/import.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>

#include "panoview/core/error.hpp"
#include "panoview/io/image_io.hpp"
#include "panoview/io/recording.hpp"
#include "panoview/io/yarp_dump.hpp"
#include "panoview/robot/icub_kinematics.hpp"

namespace panoview::robot {

namespace fs = std::filesystem;

int IcubJointMap::joints_needed() const {
    return 1 + std::max({neck_pitch, neck_roll, neck_yaw, eyes_tilt, eyes_version, eyes_vergence});
}

namespace {
double joint(const std::vector<double>& j, int i) { return i < 0 ? 0.0 : j[std::size_t(i)]; }

void check_joints(const std::vector<double>& j, const IcubJointMap& m) {
    if (int(j.size()) < m.joints_needed())
        throw Error("icub head state", "has " + std::to_string(j.size()) + " joints, the joint map needs " +
                                           std::to_string(m.joints_needed()));
}

CameraModel scaled_to(const CameraModel& c, int w, int h, const std::string& eye, std::vector<std::string>& problems) {
    if (c.intrinsics.width == w && c.intrinsics.height == h) return c;
    CameraModel s = c;
    const double sx = double(w) / c.intrinsics.width, sy = double(h) / c.intrinsics.height;
    s.intrinsics.fx *= sx;
    s.intrinsics.fy *= sy;
    s.intrinsics.cx = (c.intrinsics.cx + 0.5) * sx - 0.5;  // OpenCV: pixel centres at integers
    s.intrinsics.cy = (c.intrinsics.cy + 0.5) * sy - 0.5;
    s.intrinsics.width = w;
    s.intrinsics.height = h;
    problems.push_back(fmt::format("{} camera: calibration is {}x{}, images are {}x{}: intrinsics scaled", eye,
                                   c.intrinsics.width, c.intrinsics.height, w, h));
    return s;
}
}  // namespace

YprDeg icub_neck_orientation(const std::vector<double>& j, const IcubJointMap& m) {
    check_joints(j, m);
    return icub_neck_ypr_from_joints(m.pitch_sign * joint(j, m.neck_pitch), m.roll_sign * joint(j, m.neck_roll),
                                     m.yaw_sign * joint(j, m.neck_yaw));
}

YprDeg icub_eye_orientation(const std::vector<double>& j, Eye eye, const IcubJointMap& m, const TorsoJoints& torso) {
    check_joints(j, m);
    return icub_eye_ypr({m.pitch_sign * joint(j, m.neck_pitch), m.roll_sign * joint(j, m.neck_roll),
                         m.yaw_sign * joint(j, m.neck_yaw), m.pitch_sign * joint(j, m.eyes_tilt),
                         joint(j, m.eyes_version), joint(j, m.eyes_vergence)},
                        eye, m.head, torso);
}

std::string ImportReport::summary() const {
    return fmt::format("{} of {} left and {} of {} right images matched to {} head samples (stamps apart: mean {:.1f} ms, "
                       "max {:.1f} ms); {} problems",
                       matched[0], images[0], matched[1], images[1], head_samples, mean_gap_ms, max_gap_ms,
                       problems.size());
}

ImportReport import_yarp_dump(const YarpImportOptions& o) {
    ImportReport rep;
    const io::DumpLog head = io::read_yarp_dump(o.head);
    for (const auto& p : head.problems) rep.problems.push_back(p);
    if (head.images) throw Error("import " + o.head.string(), "is an image dump, not the head state");
    struct Sample {
        TimeNs t;
        std::vector<double> joints;
    };
    std::vector<Sample> states;
    for (const auto& e : head.entries) {
        if (int(e.values.size()) < o.joints.joints_needed()) {
            rep.problems.push_back(fmt::format("{}:{}: head state has {} joints, {} needed: skipped",
                                               (o.head / "data.log").string(), e.line, e.values.size(),
                                               o.joints.joints_needed()));
            continue;
        }
        states.push_back({e.time_ns, e.values});
    }
    rep.head_samples = states.size();
    if (states.empty()) throw Error("import " + o.head.string(), "has no usable head states");

    std::array<io::DumpLog, 2> cams;
    std::array<bool, 2> have{true, !o.right.empty()};
    cams[0] = io::read_yarp_dump(o.left);
    if (have[1]) cams[1] = io::read_yarp_dump(o.right);
    for (int e = 0; e < 2; ++e)
        if (have[e]) {
            if (!cams[e].images) throw Error("import " + cams[e].dir.string(), "is not an image dump");
            for (const auto& p : cams[e].problems) rep.problems.push_back(p);
        }

    // The cameras: the calibration files, scaled to the images' size if needed.
    std::array<CameraModel, 2> cameras = o.cameras;
    for (int e = 0; e < 2; ++e)
        if (have[e] && !cams[e].entries.empty()) {
            const Image first = io::read_image(cams[e].entries.front().image);
            cameras[e] = scaled_to(o.cameras[e], first.width, first.height, eye_name(Eye(e)), rep.problems);
        }
    if (!have[1]) cameras[1] = cameras[0];

    io::RecordingWriter::Options wo;
    wo.dir = o.out;
    wo.cameras = cameras;
    wo.max_queued_frames = 1u << 20;  // an import may wait for the disk
    wo.meta_json = fmt::format(R"({{"imported_from": "yarpdatadumper", "left": "{}", "right": "{}", "head": "{}",
                                  "stamp_offset_ns": {}}})",
                               o.left.string(), o.right.string(), o.head.string(), o.stamp_offset_ns);
    io::RecordingWriter w(wo);
    for (const auto& s : states) w.head_state(s.t, icub_neck_orientation(s.joints, o.joints));

    double gap_sum = 0;
    std::uint64_t gap_n = 0;
    for (int e = 0; e < 2; ++e) {
        if (!have[e]) continue;
        std::uint64_t seq = 0;
        for (const auto& img : cams[e].entries) {
            ++rep.images[e];
            const TimeNs t = img.time_ns + o.stamp_offset_ns;
            const auto b = std::lower_bound(states.begin(), states.end(), t, [](const Sample& s, TimeNs x) { return s.t < x; });
            TimeNs gap = 0;
            std::vector<double> j;
            if (b == states.begin() || b == states.end()) {
                const Sample& s = b == states.begin() ? states.front() : states.back();
                gap = std::abs(s.t - t);
                j = s.joints;
            } else {
                const Sample& a = *(b - 1);
                gap = std::min(t - a.t, b->t - t);
                const double f = double(t - a.t) / double(b->t - a.t);
                j.resize(a.joints.size());
                for (std::size_t k = 0; k < j.size(); ++k) j[k] = a.joints[k] + f * (b->joints[k] - a.joints[k]);
            }
            if (gap > o.max_gap_ns) {
                rep.problems.push_back(fmt::format("{}:{}: no head state within {:.0f} ms of the image (nearest {:.0f} ms): skipped",
                                                   (cams[e].dir / "data.log").string(), img.line, ns_to_ms(o.max_gap_ns),
                                                   ns_to_ms(gap)));
                continue;
            }
            StampedFrame f;
            f.stamp.eye = Eye(e);
            f.stamp.sequence = seq++;
            f.stamp.capture_time_ns = t;
            f.stamp.head = icub_eye_orientation(j, Eye(e), o.joints);
            try {
                Image im = io::read_image(img.image);
                if (im.width != cameras[e].intrinsics.width || im.height != cameras[e].intrinsics.height)
                    throw Error("image " + img.image.string(), "is not the size of the first image of its dump");
                f.image = std::make_shared<Image>(std::move(im));
            } catch (const Error& err) {
                rep.problems.push_back(err.what());
                continue;
            }
            w.frame(f, -1);
            ++rep.matched[e];
            gap_sum += ns_to_ms(gap);
            ++gap_n;
            rep.max_gap_ms = std::max(rep.max_gap_ms, ns_to_ms(gap));
        }
    }
    rep.mean_gap_ms = gap_n ? gap_sum / double(gap_n) : 0;
    w.flush();
    if (!w.error().empty()) throw Error("import " + o.out.string(), w.error());
    return rep;
}

ImportReport import_video(const VideoImportOptions& o) {
    ImportReport rep;
    if (o.video.live) throw Error("import", "a live camera cannot be imported; record it with panoview robot");
    VideoSource src(o.video, 0);
    io::RecordingWriter::Options wo;
    wo.dir = o.out;
    wo.cameras = o.video.cameras;
    wo.max_queued_frames = 1u << 20;
    wo.meta_json = fmt::format(R"({{"imported_from": "video", "left": "{}", "right": "{}", "orientation": "{}"}})",
                               o.video.left, o.video.right, o.video.orientation_csv.string());
    io::RecordingWriter w(wo);
    std::vector<StampedFrame> frames;
    std::vector<EncoderSample> states;
    const TimeNs step = TimeNs(1e9 / o.video.fps);
    for (TimeNs t = 0; !src.finished() && t < TimeNs(24) * 3600 * 1'000'000'000; t += step) {
        frames.clear();
        states.clear();
        src.advance_to(t, frames, states);
        for (const auto& s : states) w.head_state(s.time_ns, s.ypr);
        for (const auto& e : frames) {
            ++rep.images[int(e.stamp.eye)];
            ++rep.matched[int(e.stamp.eye)];
            w.frame(e, -1);
        }
    }
    rep.head_samples = 0;
    w.flush();
    if (!w.error().empty()) throw Error("import " + o.out.string(), w.error());
    return rep;
}

}  // namespace panoview::robot
