#include <gtest/gtest.h>

#include <algorithm>

#include "panoview/net/fec_control.hpp"
#include "panoview/net/protocol.hpp"
#include "panoview/net/quality_control.hpp"
#include "panoview/net/rate_control.hpp"

using namespace panoview;
using namespace panoview::net;

namespace {
constexpr TimeNs kMs = 1'000'000;

// A bottleneck of `link_mbps` with an unbounded queue, fed by a source of `source_mbps` in
// frames of `frame_bytes` through the controller; every 100 ms a report as the operator
// makes it: the bytes that arrived and the smallest delay, over the frames completed, from
// send to the first datagram's arrival (propagation + the queue ahead of it), read on the
// operator's clock against the robot's stamp: `clock_offset_ns` apart.
struct Sim {
    Sim(double link, double source) : link_mbps(link), source_mbps(source) {}
    double link_mbps, source_mbps;
    std::size_t frame_bytes = 75'000;
    TimeNs base_delay_ns = 20 * kMs;
    TimeNs clock_offset_ns = 0;  ///< operator clock minus robot clock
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
                    rc.on_sent(t, frame_bytes);
                    ++sent;
                } else {
                    ++skipped;
                }
            }
            if (t >= next_report) {
                std::vector<std::pair<TimeNs, TimeNs>> delays;  // (delay, send) of the frames completed
                double bytes = 0;  // as datagrams arrive: spread over each frame's serialisation
                const TimeNs from = t - 100 * kMs;
                for (auto it = flight.begin(); it != flight.end();) {
                    const TimeNs overlap = std::min(it->done, t) - std::max(it->first, from);
                    if (overlap > 0) bytes += double(frame_bytes) * double(overlap) / double(it->done - it->first);
                    if (it->done > t) {
                        ++it;
                        continue;
                    }
                    delays.emplace_back(it->first - it->sent, it->sent);
                    it = flight.erase(it);
                }
                ReceiverReport r{std::uint64_t(bytes), 100 * kMs, ReceiverReport::kNoDelay, 0};
                if (!delays.empty()) {
                    const auto [d, sent_at] = *std::min_element(delays.begin(), delays.end());
                    max_delay_ms = std::max(max_delay_ms, ns_to_ms(d));
                    if (end - t <= 1'000'000'000) last.push_back(ns_to_ms(d));
                    r.delay_ns = d + clock_offset_ns;
                    r.frame_send_ns = sent_at;
                }
                rc.on_report(t, r);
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

// A link that queues nothing, but a receiver that is busy for a moment (two cores, a
// decoder, a renderer): its reports show a delay for a report or two, and after a stall more
// arrives at once than went. Not a queue: nothing is limited.
TEST(RateControl, AMomentsDelayAtTheReceiverIsNoQueue) {
    RateController rc;
    const std::size_t frame = 75'000;  // 30 frames/s: 18 Mbit/s
    TimeNs last_frame = 0;
    for (int i = 0; i < 300; ++i) {  // 10 s of frames, a report every third
        const TimeNs t = TimeNs(i) * 33 * kMs;
        ASSERT_TRUE(rc.admit(t, frame)) << "frame " << i;
        rc.on_sent(t, frame);
        if (i % 3 != 2) continue;
        ReceiverReport r{3 * frame, 99 * kMs, 20 * kMs, last_frame};
        if (i == 62 || i == 65) r.delay_ns += 80 * kMs;  // busy for two reports, not three
        // Stalled for 300 ms: no reports, then one over all it read at once, late.
        if (i >= 122 && i < 131) continue;
        if (i == 131) r = {12 * frame, 400 * kMs, 300 * kMs, TimeNs(120) * 33 * kMs};
        rc.on_report(t + 5 * kMs, r);
        last_frame = t;
    }
    EXPECT_EQ(rc.decreases(), 0u);
    EXPECT_EQ(rc.rate_mbps(), 0.0);
}

// Into a link that takes longer than a report's interval to carry one frame, the frame on
// its way is no queue: the link is still filled, and the delay stays near propagation.
// (Counting the newest frame as queued halved the rate: 2.4 of 4 Mbit/s.)
TEST(RateControl, FramesLongerThanAReportToCarryStillFillTheLink) {
    Sim s(4, 22);  // 75 kB: 150 ms at 4 Mbit/s
    TimeNs t = 0;
    const auto last = s.run(20, t);
    ASSERT_FALSE(last.empty());
    EXPECT_LT(*std::max_element(last.begin(), last.end()), 20 + 100);
    const double carried_mbps = double(s.sent) * double(s.frame_bytes) * 8 / 20 / 1e6;
    EXPECT_GT(carried_mbps, 0.75 * 4);
}

// The two machines' clocks are hours apart (either way): the delays are read against each
// other, so the same link is kept as short. (Reading them through the operator's estimate of
// the offset let its corrections, as a queue built and drained, look like queueing.)
TEST(RateControl, TheMachinesClocksNeedNotAgree) {
    for (const TimeNs offset : {TimeNs(-3'600'000'000'000), TimeNs(3'600'000'000'000)}) {
        Sim s(12, 22);
        s.clock_offset_ns = offset;
        TimeNs t = 0;
        const auto last = s.run(20, t);
        ASSERT_FALSE(last.empty());
        EXPECT_LT(*std::max_element(last.begin(), last.end()), 20 + 150) << "offset " << offset;
        EXPECT_GT(s.skipped, 0u);
    }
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

// Into a link that carries a fifth of the frames the quality steps down, twice as fast as
// for one that carries under half, to its floor and no further; it holds while most go,
// and once all go it steps back up to what was asked, and no further. (Each second is
// judged as the next one's first frame is offered.)
TEST(QualityControl, FewFramesGoingLowersTheQualityAllGoingRaisesIt) {
    QualityController q({85, 50, 5, 0.5, 0.9, 1'000'000'000});
    TimeNs j = 0;  // frames offered, 30 a second
    auto second = [&](int sent_of_5) {
        for (int i = 0; i < 30; ++i, ++j) q.on_frame(j * 1'000'000'000 / 30, i % 5 < sent_of_5);
        return q.quality();
    };
    EXPECT_EQ(second(1), 85);  // nothing judged yet
    EXPECT_EQ(second(1), 75);  // a fifth went: two steps
    EXPECT_EQ(second(2), 65);
    EXPECT_EQ(second(1), 60);  // two fifths: one step
    EXPECT_EQ(second(1), 50);
    EXPECT_EQ(second(3), 50);  // the floor
    EXPECT_EQ(second(5), 50);  // three fifths: held
    EXPECT_EQ(second(5), 55);  // all: up
    for (int k = 0; k < 10; ++k) second(5);
    EXPECT_EQ(q.quality(), 85);  // what was asked
    // A floor above what was asked is what was asked: never lowered.
    QualityController fixed({60, 70, 5, 0.5, 0.9, 1'000'000'000});
    for (int i = 0; i < 90; ++i) fixed.on_frame(TimeNs(i) * 33'333'333, false);
    EXPECT_EQ(fixed.quality(), 60);
}

// The recovery ratio follows twice the share of fragments the operator reports lost,
// between --fec and --fec-max, and falls back as the loss ends; --fec 0 is none, ever.
TEST(FecControl, TheRatioFollowsTheLossReported) {
    FecController f({0.1, 0.5, 2.0, 2'000'000'000});
    TimeNs t = 0;
    auto seconds = [&](double s, double loss) {
        for (int i = 0; i < int(s * 10); ++i, t += 100'000'000) f.on_report(t, 160, std::uint32_t(160 * loss + 0.5));
        return f.ratio();
    };
    EXPECT_DOUBLE_EQ(seconds(3, 0.0), 0.1);   // nothing lost: the floor
    EXPECT_NEAR(seconds(10, 0.1), 0.2, 0.01);  // 10 % (16 of 160): twice it
    EXPECT_NEAR(seconds(0.5, 0.3), 0.35, 0.08);  // a worse moment: up within half a second
    EXPECT_DOUBLE_EQ(seconds(10, 0.4), 0.5);  // the ceiling
    EXPECT_DOUBLE_EQ(seconds(20, 0.0), 0.1);  // over: back to the floor
    FecController none({0.0, 0.0, 2.0, 2'000'000'000});
    for (int i = 0; i < 50; ++i) none.on_report(TimeNs(i) * 100'000'000, 160, 80);
    EXPECT_EQ(none.ratio(), 0.0);
    // A first report alone is too few fragments to judge by.
    FecController early;
    early.on_report(0, 160, 30);
    EXPECT_DOUBLE_EQ(early.ratio(), 0.1);
}
