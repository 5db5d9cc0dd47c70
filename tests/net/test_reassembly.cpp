#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "panoview/net/reassembly.hpp"

using namespace panoview;
using namespace panoview::net;

namespace {

std::vector<std::uint8_t> payload(std::size_t n, std::uint8_t seed) {
    std::vector<std::uint8_t> p(n);
    for (std::size_t i = 0; i < n; ++i) p[i] = std::uint8_t(i * 7 + seed);
    return p;
}

std::vector<FrameFragment> fragments(const std::vector<std::vector<std::uint8_t>>& datagrams) {
    std::vector<FrameFragment> out;
    for (const auto& d : datagrams) {
        Header h;
        Message m;
        EXPECT_EQ(decode(d.data(), d.size(), h, m), DecodeStatus::Ok);
        out.push_back(std::get<FrameFragment>(m));
    }
    return out;
}

}  // namespace

TEST(NewestWins, RefusesOldDuplicateAndReplayedAndSurvivesWrap) {
    NewestWins w;
    EXPECT_TRUE(w.accept(10));
    EXPECT_FALSE(w.accept(10));  // duplicate
    EXPECT_FALSE(w.accept(9));   // reordered, older
    EXPECT_TRUE(w.accept(12));
    EXPECT_FALSE(w.accept(11));
    NewestWins wrap;
    EXPECT_TRUE(wrap.accept(0xfffffffeu));
    EXPECT_TRUE(wrap.accept(1));  // wrapped: newer
    EXPECT_FALSE(wrap.accept(0xffffffffu));
}

TEST(Reassembly, InOrderOutOfOrderAndDuplicates) {
    const auto frame = payload(5000, 1);
    std::vector<std::vector<std::uint8_t>> dgrams;
    fragment_frame(frame, 1, Header{}, dgrams);
    ASSERT_EQ(dgrams.size(), (frame.size() + kMaxFragmentData - 1) / kMaxFragmentData);
    for (const auto& d : dgrams) EXPECT_LE(d.size(), kMaxDatagram);
    auto frags = fragments(dgrams);

    Reassembler r;
    std::optional<std::vector<std::uint8_t>> out;
    std::reverse(frags.begin(), frags.end());
    for (const auto& f : frags) {
        EXPECT_FALSE(out);
        out = r.add(f, 0);
        if (!out) {
            EXPECT_FALSE(r.add(f, 0));  // duplicate fragment ignored
        }
    }
    ASSERT_TRUE(out);
    EXPECT_EQ(*out, frame);
    EXPECT_EQ(r.counters().duplicate_fragments, frags.size() - 1);
    EXPECT_EQ(r.partial_frames(), 0u);
}

TEST(Reassembly, ALostFragmentLosesThatFrameOnly) {
    Reassembler r;
    std::vector<std::vector<std::uint8_t>> d1, d2;
    fragment_frame(payload(4000, 1), 1, Header{}, d1);
    fragment_frame(payload(4000, 2), 2, Header{}, d2);
    auto f1 = fragments(d1), f2 = fragments(d2);
    f1.erase(f1.begin() + 1);  // lost
    for (const auto& f : f1) EXPECT_FALSE(r.add(f, 0));
    std::optional<std::vector<std::uint8_t>> out;
    for (const auto& f : f2) out = r.add(f, 0);
    ASSERT_TRUE(out);
    EXPECT_EQ(*out, payload(4000, 2));
    EXPECT_EQ(r.partial_frames(), 0u);  // frame 1 can only be late now: dropped
    EXPECT_EQ(r.counters().stale, 1u);
}

TEST(Reassembly, StaleFramesAreDroppedNotDeliveredLate) {
    Reassembler r;
    std::vector<std::vector<std::uint8_t>> d1, d2;
    fragment_frame(payload(100, 1), 1, Header{}, d1);
    fragment_frame(payload(100, 2), 2, Header{}, d2);
    EXPECT_TRUE(r.add(fragments(d2)[0], 0));
    EXPECT_FALSE(r.add(fragments(d1)[0], 0));  // older than the newest completed
    EXPECT_EQ(r.counters().stale, 1u);
}

TEST(Reassembly, MemoryStaysBoundedAndPartialsExpire) {
    Reassembler::Limits lim;
    lim.max_partial_frames = 3;
    lim.timeout_ns = 100;
    Reassembler r(lim);
    std::vector<std::uint8_t> data(10, 1);
    for (std::uint32_t id = 1; id <= 50; ++id) {
        FrameFragment f{id, 0, 2, std::uint32_t(kMaxFragmentData + 10), 0, data.data(), 10};
        f.data_size = 10;
        f.index = 1;
        f.offset = std::uint32_t(kMaxFragmentData);
        r.add(f, 0);
        EXPECT_LE(r.partial_frames(), 3u);
    }
    EXPECT_EQ(r.counters().evicted, 47u);
    r.expire(1000);
    EXPECT_EQ(r.partial_frames(), 0u);
    EXPECT_EQ(r.counters().timed_out, 3u);
    // A peer claiming a frame beyond the limit gets no allocation at all.
    Reassembler::Limits small;
    small.max_frame_bytes = 1000;
    Reassembler r2(small);
    EXPECT_FALSE(r2.add(FrameFragment{1, 0, 200, 200000, 0, data.data(), 10}, 0));
    EXPECT_EQ(r2.counters().oversized, 1u);
    EXPECT_EQ(r2.partial_frames(), 0u);
}

TEST(Reassembly, ContradictingFragmentsDiscardTheFrame) {
    Reassembler r;
    std::vector<std::uint8_t> data(kMaxFragmentData, 1);
    EXPECT_FALSE(r.add(FrameFragment{1, 0, 2, std::uint32_t(kMaxFragmentData + 5), 0, data.data(),
                                     std::uint16_t(kMaxFragmentData)}, 0));
    // Same frame, different total size.
    EXPECT_FALSE(r.add(FrameFragment{1, 1, 2, std::uint32_t(kMaxFragmentData + 9), std::uint32_t(kMaxFragmentData),
                                     data.data(), 9}, 0));
    EXPECT_EQ(r.counters().inconsistent, 1u);
    EXPECT_EQ(r.partial_frames(), 0u);
}

TEST(Reassembly, ShuffledStreamOfManyFramesDeliversOnlyNewerFrames) {
    std::mt19937 rng(5);
    std::vector<FrameFragment> all;
    std::vector<std::vector<std::vector<std::uint8_t>>> keep(30);
    for (std::uint32_t id = 1; id <= 30; ++id) {
        fragment_frame(payload(3000 + id, std::uint8_t(id)), id, Header{}, keep[id - 1]);
        for (auto& f : fragments(keep[id - 1])) all.push_back(f);
    }
    // Local shuffles (reordering within a window of 6 datagrams) and 10% loss.
    for (std::size_t i = 0; i + 6 < all.size(); i += 3) std::shuffle(all.begin() + i, all.begin() + i + 6, rng);
    Reassembler r;
    std::uint32_t last = 0;
    int delivered = 0;
    for (const auto& f : all) {
        if (rng() % 10 == 0) continue;
        if (auto out = r.add(f, 0)) {
            FrameFragment probe = f;
            EXPECT_GT(probe.frame_id, last);
            EXPECT_EQ(*out, payload(3000 + f.frame_id, std::uint8_t(f.frame_id)));
            last = f.frame_id;
            ++delivered;
        }
    }
    EXPECT_GT(delivered, 5);
}
