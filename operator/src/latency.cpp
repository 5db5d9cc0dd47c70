#include "panoview/operator/latency.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

namespace panoview::op {

double DisplayLatency::perceived_ms() const {
    if (presented_ns < 0) return -1;
    if (!direct) return pose_ns < 0 ? -1 : motion_to_photon_ms();
    const TimeNs c = newest_capture_ns[0];
    if (c < 0 || dt1_ms < 0) return -1;
    return ns_to_ms(presented_ns - c) + dt1_ms;
}

LatencyLog::LatencyLog(std::ostream* eye_csv, std::ostream* display_csv) : eye_csv_(eye_csv), display_csv_(display_csv) {
    if (eye_csv_)
        *eye_csv_ << "eye,sequence,capture_ns,send_ns,receive_ns,decoded_ns,uploaded_ns,spliced_ns,displayed_ns,"
                     "display_index,dt2_ms,dt3_ms\n";
    if (display_csv_)
        *display_csv_ << "index,mode,pose_ns,rendered_ns,presented_ns,motion_to_photon_ms,age_left_ms,age_right_ms,"
                         "dt1_ms,perceived_ms,predicted_ms,photon_error_deg\n";
}

void LatencyLog::add(const std::string& name, TimeNs from, TimeNs to) {
    if (from >= 0 && to >= 0) series_[name].add(ns_to_ms(to - from));
}

void LatencyLog::eye_frame(const EyeFrameLatency& f) {
    add("capture->send", f.capture_ns, f.send_ns);
    add("send->receive", f.send_ns, f.receive_ns);
    add("receive->decoded", f.receive_ns, f.decoded_ns);
    add("decoded->uploaded", f.decoded_ns, f.uploaded_ns);
    add("uploaded->spliced", f.uploaded_ns, f.spliced_ns);
    add("spliced->displayed", f.spliced_ns, f.displayed_ns);
    add("capture->displayed", f.capture_ns, f.displayed_ns);
    add("dt2", f.capture_ns, f.receive_ns);
    add("dt3", f.receive_ns, f.displayed_ns);
    if (eye_csv_) {
        auto ms = [](TimeNs a, TimeNs b) { return a < 0 || b < 0 ? -1.0 : ns_to_ms(b - a); };
        *eye_csv_ << eye_name(f.eye) << ',' << f.sequence << ',' << f.capture_ns << ',' << f.send_ns << ','
                  << f.receive_ns << ',' << f.decoded_ns << ',' << f.uploaded_ns << ',' << f.spliced_ns << ','
                  << f.displayed_ns << ',' << f.display_index << ',' << ms(f.capture_ns, f.receive_ns) << ','
                  << ms(f.receive_ns, f.displayed_ns) << '\n';
    }
}

void LatencyLog::display(const DisplayLatency& d) {
    add("motion-to-photon", d.pose_ns, d.presented_ns);
    add("pose->rendered", d.pose_ns, d.rendered_ns);
    add("rendered->presented", d.rendered_ns, d.presented_ns);
    const double p = d.perceived_ms();
    if (p >= 0) series_[d.direct ? "perceived direct" : "perceived panoramic"].add(p);
    if (d.predicted_ms > 0) series_["prediction"].add(d.predicted_ms);
    if (d.photon_error_deg >= 0) angles_["view error at photon"].add(d.photon_error_deg);
    for (Eye e : {Eye::Left, Eye::Right})
        if (d.content_age_ms(e) >= 0) series_[std::string("content age ") + eye_name(e)].add(d.content_age_ms(e));
    if (display_csv_)
        *display_csv_ << d.index << ',' << (d.direct ? "direct" : "panoramic") << ',' << d.pose_ns << ','
                      << d.rendered_ns << ',' << d.presented_ns << ',' << d.motion_to_photon_ms() << ','
                      << d.content_age_ms(Eye::Left) << ',' << d.content_age_ms(Eye::Right) << ',' << d.dt1_ms << ','
                      << p << ',' << d.predicted_ms << ',' << d.photon_error_deg << '\n';
}

void LatencyLog::command(TimeNs sampled_ns, TimeNs applied_ns, TimeNs reached_ns) {
    add("dt1", sampled_ns, reached_ns);
    add("dt1 applied", sampled_ns, applied_ns);
}

double LatencyLog::recent(const std::string& name) const {
    const auto it = series_.find(name);
    return it == series_.end() ? -1 : it->second.recent_median();
}

std::string LatencyLog::format_summary() const {
    std::string out = fmt::format("{:<20} {:>7} {:>9} {:>9} {:>9} {:>9}\n", "latency (ms)", "count", "mean", "p50",
                                  "p95", "max");
    for (const auto& [name, s] : series_) {
        const auto x = s.summary();
        out += fmt::format("{:<20} {:>7} {:>9.1f} {:>9.1f} {:>9.1f} {:>9.1f}\n", name, x.count, x.mean, x.p50, x.p95,
                           x.max);
    }
    for (const auto& [name, s] : angles_) {
        const auto x = s.summary();
        out += fmt::format("{:<20} {:>7} {:>9.2f} {:>9.2f} {:>9.2f} {:>9.2f}  (deg)\n", name, x.count, x.mean, x.p50,
                           x.p95, x.max);
    }
    for (const auto& [why, n] : lost_) out += fmt::format("{} records lost: {}\n", n, why);
    return out;
}

std::string LatencyLog::summary_json() const {
    nlohmann::json j;
    auto summary = [](const Series& s) {
        const auto x = s.summary();
        return nlohmann::json{{"count", x.count}, {"mean", x.mean}, {"p50", x.p50}, {"p95", x.p95}, {"max", x.max}};
    };
    for (const auto& [name, s] : series_) j["latency_ms"][name] = summary(s);
    for (const auto& [name, s] : angles_) j["angle_deg"][name] = summary(s);
    for (const auto& [why, n] : lost_) j["lost"][why] = n;
    return j.dump(2);
}

}  // namespace panoview::op
