#pragma once
// Link statistics per channel: counts, drops by reason, rates and per-stage latency,
// for logs and the operator's status panel. Thread-safe; cheap to update.
#include <array>
#include <deque>
#include <cstdint>
#include <map>
#include <mutex>
#include <string>
#include <vector>

#include "panoview/core/clock.hpp"
#include "panoview/core/series.hpp"

namespace panoview::net {

/// Latency distribution of one stage: percentiles over the most recent 512 samples,
/// count, mean and maximum over all (core's Series, in milliseconds).
class LatencyStat {
public:
    void add(TimeNs v) { series_.add(ns_to_ms(v)); }
    struct Summary {
        std::size_t count = 0;
        double mean_ms = 0, p50_ms = 0, p95_ms = 0, max_ms = 0;
    };
    Summary summary() const;

private:
    Series series_{512};
};

class ChannelStats {
public:
    explicit ChannelStats(std::string name) : name_(std::move(name)) {}
    void packet(std::size_t bytes);
    void drop(const std::string& reason);
    /// Something worth counting that is not a loss (frames rebuilt by error correction).
    void event(const std::string& what, std::uint64_t n = 1);
    void latency(const std::string& stage, TimeNs ns);

    struct Snapshot {
        std::string name;
        std::uint64_t packets = 0, bytes = 0;
        double packets_per_s = 0, bytes_per_s = 0;  ///< over the last two seconds
        std::map<std::string, std::uint64_t> drops;
        std::map<std::string, std::uint64_t> events;
        std::map<std::string, LatencyStat::Summary> latency;
        std::uint64_t counted(const std::string& event) const;
        std::uint64_t dropped_total() const;
        std::uint64_t dropped(const std::string& reason) const;
    };
    Snapshot snapshot() const;

private:
    std::string name_;
    mutable std::mutex mu_;
    std::uint64_t packets_ = 0, bytes_ = 0;
    std::deque<std::pair<TimeNs, std::size_t>> recent_;  ///< packets of the rate window
    std::size_t recent_bytes_ = 0;
    std::map<std::string, std::uint64_t> drops_;
    std::map<std::string, std::uint64_t> events_;
    std::map<std::string, LatencyStat> latency_;
};

/// A one-line summary such as "frames: 300 pkts 12.1 MB, dropped 3 (stale 2, loss 1), capture->decoded p50 41.2 ms".
std::string format_snapshot(const ChannelStats::Snapshot& s);

}  // namespace panoview::net
