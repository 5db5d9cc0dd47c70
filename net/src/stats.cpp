#include "panoview/net/stats.hpp"

#include <algorithm>
#include <cstdio>

namespace panoview::net {

LatencyStat::Summary LatencyStat::summary() const {
    const Series::Summary x = series_.summary();
    if (!x.count) return {};
    return {std::size_t(x.count), x.mean, x.p50, x.p95, x.max};
}

namespace {
constexpr TimeNs kRateWindowNs = 2'000'000'000;
}

void ChannelStats::packet(std::size_t bytes) {
    const TimeNs now = monotonic_now_ns();
    std::lock_guard<std::mutex> lk(mu_);
    ++packets_;
    bytes_ += bytes;
    recent_.emplace_back(now, bytes);
    recent_bytes_ += bytes;
    while (!recent_.empty() && now - recent_.front().first > kRateWindowNs) {
        recent_bytes_ -= recent_.front().second;
        recent_.pop_front();
    }
}

void ChannelStats::drop(const std::string& reason) {
    std::lock_guard<std::mutex> lk(mu_);
    ++drops_[reason];
}

void ChannelStats::event(const std::string& what, std::uint64_t n) {
    std::lock_guard<std::mutex> lk(mu_);
    events_[what] += n;
}

void ChannelStats::latency(const std::string& stage, TimeNs ns) {
    std::lock_guard<std::mutex> lk(mu_);
    latency_[stage].add(ns);
}

ChannelStats::Snapshot ChannelStats::snapshot() const {
    std::lock_guard<std::mutex> lk(mu_);
    Snapshot s{name_, packets_, bytes_, 0, 0, drops_, events_, {}};
    const TimeNs now = monotonic_now_ns();
    std::size_t n = 0, b = 0;
    for (auto it = recent_.rbegin(); it != recent_.rend() && now - it->first <= kRateWindowNs; ++it) {
        ++n;
        b += it->second;
    }
    s.packets_per_s = double(n) / (double(kRateWindowNs) * 1e-9);
    s.bytes_per_s = double(b) / (double(kRateWindowNs) * 1e-9);
    for (const auto& [k, v] : latency_) s.latency[k] = v.summary();
    return s;
}

std::uint64_t ChannelStats::Snapshot::dropped_total() const {
    std::uint64_t n = 0;
    for (const auto& [k, v] : drops) n += v;
    return n;
}

std::uint64_t ChannelStats::Snapshot::dropped(const std::string& reason) const {
    const auto it = drops.find(reason);
    return it == drops.end() ? 0 : it->second;
}

std::uint64_t ChannelStats::Snapshot::counted(const std::string& event) const {
    const auto it = events.find(event);
    return it == events.end() ? 0 : it->second;
}

std::string format_snapshot(const ChannelStats::Snapshot& s) {
    char buf[256];
    std::snprintf(buf, sizeof buf, "%s: %llu pkts %.2f MB (%.0f pkt/s, %.2f MB/s)", s.name.c_str(),
                  (unsigned long long)s.packets, double(s.bytes) / 1e6, s.packets_per_s, s.bytes_per_s / 1e6);
    std::string out = buf;
    if (!s.drops.empty()) {
        out += ", dropped " + std::to_string(s.dropped_total()) + " (";
        bool first = true;
        for (const auto& [k, v] : s.drops) {
            out += (first ? "" : ", ") + k + " " + std::to_string(v);
            first = false;
        }
        out += ")";
    }
    for (const auto& [k, v] : s.events) out += ", " + k + " " + std::to_string(v);
    for (const auto& [k, v] : s.latency) {
        std::snprintf(buf, sizeof buf, ", %s p50 %.1f p95 %.1f ms", k.c_str(), v.p50_ms, v.p95_ms);
        out += buf;
    }
    return out;
}

}  // namespace panoview::net
