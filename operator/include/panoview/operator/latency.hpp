#pragma once
// Latency at every stage, on the operator's clock (docs/latency.md).
//
// Per eye frame: capture -> send -> receive -> decode -> upload -> splice -> displayed
// (the present of the first display frame rendered after its splice). The paper's
//   Δt2 = receive - capture       (robot capture and the network)
//   Δt3 = displayed - receive     (decode, queue, upload, splice, render, present)
// Per display frame: pose sampled -> rendered -> presented, and the perceived latency of
// what is on screen:
//   panoramic: presented - pose sample (the view turns with the head; only unseen
//              regions wait for the network, which the content age says),
//   direct:    presented - capture + Δt1 (the head-locked image shows where the operator
//              looked Δt1 before the robot captured it).
//   With prediction (docs/latency.md) the view is rendered for the pose predicted
//   `predicted_ms` past the sample; these times stay sample-to-photon, and where the pose
//   source knows the truth at any time (scripted motions, tracks) the angle between the
//   view rendered and the true pose when the picture is seen (the present plus the
//   panel's scan-out) says what the operator saw of the lag.
// Per head command (the robot's echo): Δt1 = head reached the target - pose sample.
//
// Pure bookkeeping: records come in complete; the compositor resolves GPU times first.
#include <array>
#include <cstdint>
#include <deque>
#include <map>
#include <ostream>
#include <string>
#include <vector>

#include "panoview/core/clock.hpp"
#include "panoview/core/series.hpp"
#include "panoview/core/stamped_frame.hpp"

namespace panoview::op {

struct EyeFrameLatency {
    Eye eye = Eye::Left;
    std::uint64_t sequence = 0;
    TimeNs capture_ns = -1, send_ns = -1, receive_ns = -1, decoded_ns = -1;
    TimeNs uploaded_ns = -1, spliced_ns = -1, displayed_ns = -1;
    std::uint64_t display_index = 0;  ///< the display frame that first showed it
};

struct DisplayLatency {
    std::uint64_t index = 0;
    bool direct = false;
    TimeNs pose_ns = -1, rendered_ns = -1, presented_ns = -1;
    std::array<TimeNs, 2> newest_capture_ns{-1, -1};  ///< per eye, in the atlas at render
    double dt1_ms = -1;                                 ///< the Δt1 estimate in use (-1: none yet)
    double predicted_ms = 0;       ///< how far past pose_ns the rendered view was predicted
    double photon_error_deg = -1;  ///< panoramic: rendered view vs the true pose when seen (-1: unknown)
    double motion_to_photon_ms() const { return ns_to_ms(presented_ns - pose_ns); }
    double content_age_ms(Eye e) const {
        const TimeNs c = newest_capture_ns[int(e)];
        return c < 0 ? -1 : ns_to_ms(presented_ns - c);
    }
    /// -1 when it cannot be known yet (direct mode before any frame or Δt1).
    double perceived_ms() const;
};

class LatencyLog {
public:
    /// CSV streams may be null. Each gets its header line now.
    LatencyLog(std::ostream* eye_csv = nullptr, std::ostream* display_csv = nullptr);

    void eye_frame(const EyeFrameLatency& f);
    void display(const DisplayLatency& d);
    void command(TimeNs sampled_ns, TimeNs applied_ns, TimeNs reached_ns);
    /// Records that could not be completed (a GPU mark forgotten, a frame never shown).
    void lost(const std::string& why) { ++lost_[why]; }

    /// Named series: "dt1", "dt1 applied", "dt2", "dt3", "capture->send", "send->receive",
    /// "receive->decoded", "decoded->uploaded", "uploaded->spliced", "spliced->displayed",
    /// "capture->displayed", "motion-to-photon", "pose->rendered", "rendered->presented",
    /// "perceived panoramic", "perceived direct", "content age left", "content age right",
    /// "prediction" (the horizon used, where prediction is on).
    const std::map<std::string, Series>& series() const { return series_; }
    /// Angles (degrees): "view error at photon" (the rendered view against the true pose
    /// when the picture is seen, where the pose source knows it).
    const std::map<std::string, Series>& angles() const { return angles_; }
    double recent(const std::string& name) const;
    const std::map<std::string, std::uint64_t>& lost() const { return lost_; }

    /// A stage measured by whoever paces the display (an OpenXR runtime's frame timing):
    /// `to - from` into the series `name`; skipped where either time is unknown (< 0).
    void stage(const std::string& name, TimeNs from, TimeNs to) { add(name, from, to); }
    /// A human summary, one line per series.
    std::string format_summary() const;
    /// The same as JSON (summary.json: tests and the evaluation read it).
    std::string summary_json() const;

private:
    void add(const std::string& name, TimeNs from, TimeNs to);
    std::ostream* eye_csv_;
    std::ostream* display_csv_;
    std::map<std::string, Series> series_;
    std::map<std::string, Series> angles_;
    std::map<std::string, std::uint64_t> lost_;
};

}  // namespace panoview::op
