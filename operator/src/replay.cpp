#include "panoview/operator/replay.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <thread>

#include "panoview/core/error.hpp"
#include "panoview/net/jpeg_codec.hpp"

namespace panoview::op {

namespace {
TimeNs arrival(const io::FrameRecord& f) { return f.times.receive_ns >= 0 ? f.times.receive_ns : f.stamp.capture_time_ns; }

// JPEG frames go through the operator's own decoder (libjpeg-turbo with the live path's
// flags and format), so a replay shows the very pixels the live run showed; others
// through OpenCV.
StampedFrame load_frame(const io::FrameRecord& r, const CameraModel& cam, net::JpegCodec& codec) {
    const auto ext = r.image.extension().string();
    if (ext != ".jpg" && ext != ".jpeg") return io::Recording::load_frame(r);
    StampedFrame f;
    f.stamp = r.stamp;
    f.times = r.times;
    f.image = std::make_shared<Image>(
        codec.read_file(r.image, PixelFormat::Rgba8, cam.intrinsics.width, cam.intrinsics.height));
    return f;
}
}  // namespace

SampledPose::SampledPose(std::string name, std::vector<io::TimedYpr> samples)
    : name_(std::move(name)), samples_(std::move(samples)) {
    std::stable_sort(samples_.begin(), samples_.end(), [](const auto& a, const auto& b) { return a.time_ns < b.time_ns; });
}

YprDeg SampledPose::sample(TimeNs t) {
    return interpolate_at(samples_.begin(), samples_.end(), t, [](const auto& s) { return s.time_ns; },
                          [](const auto& s) { return s.ypr; });
}

SampledPose follow_head_pose(const io::Recording& rec) {
    std::vector<io::TimedYpr> s = rec.head_states;
    if (s.empty())
        for (const auto& f : rec.frames)
            if (f.stamp.eye == Eye::Left) s.push_back({f.stamp.capture_time_ns, f.stamp.head});
    return SampledPose("the robot's head", std::move(s));
}

SampledPose recorded_hmd_pose(const io::Recording& rec) {
    std::vector<io::TimedYpr> s;
    for (const auto& h : rec.hmd_poses) s.push_back({h.time_ns, h.ypr});
    return SampledPose("the recorded HMD", std::move(s));
}

ReplayResult replay(const io::Recording& rec, renderer::PanoramaRenderer& r, const ReplayOptions& o) {
    ReplayResult res;
    res.problems = rec.problems;
    if (rec.frames.empty()) throw Error("replay " + rec.dir.string(), "has no readable frames");

    // The display schedule: the recorded one, or the HMD's refresh over the frames' span.
    struct Tick {
        std::uint64_t index;
        TimeNs t;
        bool direct;
    };
    std::vector<Tick> ticks;
    const bool recorded = !rec.hmd_poses.empty();
    if (recorded) {
        for (const auto& s : rec.hmd_poses) ticks.push_back({s.display_index, s.time_ns, s.direct});
    } else {
        if (!(o.refresh_hz > 0 && o.refresh_hz <= 1000)) throw Error("replay", "refresh rate must be in (0, 1000] Hz");
        TimeNs first = arrival(rec.frames.front()), last = first;
        for (const auto& f : rec.frames) {
            first = std::min(first, arrival(f));
            last = std::max(last, arrival(f));
        }
        const TimeNs period = TimeNs(1e9 / o.refresh_hz);
        std::uint64_t i = 0;
        for (TimeNs t = first; t <= last + period; t += period) ticks.push_back({i++, t, false});
    }
    if (o.max_seconds > 0) {
        const TimeNs end = ticks.front().t + TimeNs(o.max_seconds * 1e9);
        ticks.erase(std::find_if(ticks.begin(), ticks.end(), [&](const Tick& k) { return k.t > end; }), ticks.end());
    }

    std::unique_ptr<PoseSource> own;
    PoseSource* pose = o.pose;
    if (!pose) {
        own = std::make_unique<SampledPose>(recorded ? recorded_hmd_pose(rec) : follow_head_pose(rec));
        pose = own.get();
    }
    CompositorConfig cfg;
    cfg.mode = o.mode;
    cfg.overlays = o.overlays;
    cfg.sample_pose_late = false;     // virtual time: the output must not depend on this machine
    cfg.splice_budget_ms = 1e9;       // no time box: every due frame is spliced
    cfg.max_splices_per_frame = 1 << 20;
    cfg.max_pending = 1 << 20;
    cfg.max_pending_age_ns = INT64_MAX / 4;
    Compositor comp(r, nullptr, *pose, cfg);

    // Which frames enter before each display frame.
    const bool by_schedule = recorded && o.keep_schedule &&
                             std::any_of(rec.frames.begin(), rec.frames.end(), [](const auto& f) { return f.display_index >= 0; });
    std::vector<const io::FrameRecord*> order;
    for (const auto& f : rec.frames)
        if (!by_schedule || f.display_index >= 0) order.push_back(&f);
    if (by_schedule) {
        std::stable_sort(order.begin(), order.end(), [](auto* a, auto* b) { return a->display_index < b->display_index; });
        // The index lists each display frame's splices in the order they ran; the
        // compositor splices the last pushed first (newest first), so push them reversed.
        // The order shows where a newer frame's feathered edge composites over older
        // content.
        for (auto it = order.begin(); it != order.end();) {
            const auto end = std::find_if(it, order.end(), [&](auto* f) { return f->display_index != (*it)->display_index; });
            std::reverse(it, end);
            it = end;
        }
    } else
        std::stable_sort(order.begin(), order.end(), [](auto* a, auto* b) { return arrival(*a) < arrival(*b); });

    net::JpegCodec codec;
    std::size_t next = 0;
    const TimeNs wall0 = monotonic_now_ns(), rec0 = ticks.empty() ? 0 : ticks.front().t;
    for (const Tick& k : ticks) {
        if (o.realtime) {
            const TimeNs due = wall0 + (k.t - rec0), now = monotonic_now_ns();
            if (due > now) std::this_thread::sleep_for(std::chrono::nanoseconds(due - now));
        }
        auto due = [&](const io::FrameRecord& f) {
            return by_schedule ? f.display_index <= std::int64_t(k.index) : arrival(f) <= k.t;
        };
        // Push in the order above and let the compositor take them all.
        for (; next < order.size() && due(*order[next]); ++next) {
            try {
                const auto& f = *order[next];
                comp.push(load_frame(f, rec.cameras[int(f.stamp.eye)], codec));
            } catch (const Error& e) {
                ++res.frames_unreadable;
                res.problems.push_back(e.what());
            }
        }
        if (recorded && o.keep_mode) comp.set_mode(k.direct ? renderer::ViewMode::Direct : renderer::ViewMode::Panoramic);
        DisplayFrame d = comp.frame(k.t);
        d.index = k.index;  // the recorded numbering, so pictures line up with the live run's
        res.frames_spliced += std::uint64_t(d.spliced);
        ++res.display_frames;
        if (o.on_frame) o.on_frame(d);
    }
    comp.finish();
    return res;
}

}  // namespace panoview::op
