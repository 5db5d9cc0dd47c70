#include <gtest/gtest.h>

#include <algorithm>

#include "panoview/net/rate_control.hpp"

using namespace panoview;
using namespace panoview::net;

namespace {
constexpr TimeNs kMs = 1'000'000;

// A bottleneck of `link_mbps` with an unbounded queue, fed by a source of `source_mbps` in
// frames of `frame_bytes` through the controller; every 100 ms a report as the operator
// makes it: the bytes that arrived and the median send-to-complete delay of the frames
// completed from send to its first datagram's arrival (propagation + the queue ahead of it).
struct Sim {
    Sim(double link, double source) : link_mbps(link), source_mbps(source) {}
    double link_mbps, source_mbps;
    std::size_t frame_bytes = 75'000;
    TimeNs base_delay_ns = 20 * kMs;
    RateController rc;
    TimeNs link_free = 0;
    std::uint64_t sent = 0, skipped = 0;
    double max_delay_ms = 0;
    struct InFlight {
        TimeNs sent, first, done;
    };
    std::vector<InFlight> flight;
    // Runs for `seconds`; returns the delays reported in the last second.
    std::vector<double> run(double seconds, TimeNs& t) {
        const TimeNs frame_period = TimeNs(double(frame_bytes) * 8 / (source_mbps * 1e6) * 1e9);
        const TimeNs serialise = TimeNs(double(frame_bytes) * 8 / (link_mbps * 1e6) * 1e9);
        TimeNs next_frame = t, next_report = t + 100 * kMs;
        std::vector<double> last;
        const TimeNs end = t + TimeNs(seconds * 1e9);
        for (; t < end; t += kMs) {
            if (t >= next_frame) {
                next_frame += frame_period;
                if (rc.admit(t, frame_bytes)) {
                    const TimeNs start = std::max(link_free, t);
                    link_free = start + serialise;
                    flight.push_back({t, start + base_delay_ns, link_free + base_delay_ns});
                    ++sent;
                } else {
                    ++skipped;
                }
            }
            if (t >= next_report) {
                std::vector<TimeNs> delays;
                std::uint64_t bytes = 0;
                for (auto it = flight.begin(); it != flight.end();) {
                    if (it->done > t) {
                        ++it;
                        continue;
                    }
                    delays.push_back(it->first - it->sent);
                    bytes += frame_bytes;
                    it = flight.erase(it);
                }
                TimeNs median = -1;
                if (!delays.empty()) {
                    std::nth_element(delays.begin(), delays.begin() + std::ptrdiff_t(delays.size() / 2), delays.end());
                    median = delays[delays.size() / 2];
                    max_delay_ms = std::max(max_delay_ms, ns_to_ms(median));
                    if (end - t <= 1'000'000'000) last.push_back(ns_to_ms(median));
                }
                rc.on_report(t, bytes, 100 * kMs, median);
                next_report += 100 * kMs;
            }
        }
        return last;
    }
};
}  // namespace

// A link that carries everything: nothing limited, nothing skipped.
TEST(RateControl, AFastLinkIsNotLimited) {
    Sim s(100, 22);
    TimeNs t = 0;
    s.run(10, t);
    EXPECT_EQ(s.skipped, 0u);
    EXPECT_EQ(s.rc.rate_mbps(), 0.0);
}

// A link slower than the cameras: the queue (and so capture-to-arrival) stays short, the
// frames that go fill the link, and the rest are skipped rather than queued.
TEST(RateControl, ASlowLinkKeepsItsQueueShortBySkippingFrames) {
    Sim s(12, 22);
    TimeNs t = 0;
    const auto last = s.run(20, t);
    ASSERT_FALSE(last.empty());
    const double worst_late = *std::max_element(last.begin(), last.end());
    EXPECT_LT(worst_late, 20 + 150) << "propagation + queueing";
    EXPECT_GT(s.skipped, 0u);
    // The link is used, not starved: most of what it could carry went.
    const double carried_mbps = double(s.sent) * double(s.frame_bytes) * 8 / 20 / 1e6;
    EXPECT_GT(carried_mbps, 0.7 * 12);
    EXPECT_LE(carried_mbps, 12 * 1.05);
    EXPECT_GT(s.rc.rate_mbps(), 0.0);
    // Without the controller the same link queues without bound (here: 10 Mbit/s of excess).
    Sim unlimited(12, 22);
    unlimited.rc = RateController(RateController::Config{1e9});  // a target no queue reaches
    TimeNs t2 = 0;
    unlimited.run(20, t2);
    EXPECT_GT(unlimited.max_delay_ms, 5000);
}

// When the link gets fast again the limit grows and is then lifted.
TEST(RateControl, TheLimitLiftsWhenTheLinkRecovers) {
    Sim s(12, 22);
    TimeNs t = 0;
    s.run(10, t);
    ASSERT_GT(s.rc.rate_mbps(), 0.0);
    s.link_mbps = 200;
    s.run(15, t);
    EXPECT_EQ(s.rc.rate_mbps(), 0.0);
    const auto skipped = s.skipped;
    s.run(2, t);
    EXPECT_EQ(s.skipped, skipped);
}
