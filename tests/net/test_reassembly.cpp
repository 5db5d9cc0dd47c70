#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "panoview/net/fec.hpp"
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
    fragment_frame(payload(4000, 1), 2, Header{}, d1);  // one stream: ids 2n (the left eye's)
    fragment_frame(payload(4000, 2), 4, Header{}, d2);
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
    fragment_frame(payload(100, 1), 2, Header{}, d1);
    fragment_frame(payload(100, 2), 4, Header{}, d2);
    EXPECT_TRUE(r.add(fragments(d2)[0], 0));
    EXPECT_FALSE(r.add(fragments(d1)[0], 0));  // older than the newest completed of its stream
    EXPECT_EQ(r.counters().stale, 1u);
}

// The two eyes are two streams (a frame id's lowest bit): the right eye's frame completing
// before the left one's, as jitter allows, leaves the left one to complete; within a
// stream, older is still stale.
TEST(Reassembly, EachEyesStreamIsNewestWinsOnItsOwn) {
    Reassembler r;
    std::vector<std::vector<std::uint8_t>> left, right, left_older;
    fragment_frame(payload(4000, 1), 4, Header{}, left);        // left eye, its 2nd frame
    fragment_frame(payload(4000, 2), 5, Header{}, right);       // right eye, its 2nd frame
    fragment_frame(payload(4000, 3), 2, Header{}, left_older);  // left eye, its 1st frame
    const auto l = fragments(left), rt = fragments(right), lo = fragments(left_older);
    EXPECT_FALSE(r.add(l[0], 0));
    std::optional<std::vector<std::uint8_t>> out;
    for (const auto& f : rt) out = r.add(f, 0);
    ASSERT_TRUE(out);
    EXPECT_EQ(r.partial_frames(), 1u);  // the left frame is not superseded by the right one
    for (std::size_t i = 1; i < l.size(); ++i) out = r.add(l[i], 0);
    ASSERT_TRUE(out);
    EXPECT_EQ(*out, payload(4000, 1));
    EXPECT_EQ(r.counters().stale, 0u);
    EXPECT_FALSE(r.add(lo[0], 0));  // older than the left stream's newest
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
        fragment_frame(payload(3000 + id, std::uint8_t(id)), 2 * id, Header{}, keep[id - 1]);  // one stream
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
            EXPECT_EQ(*out, payload(3000 + f.frame_id / 2, std::uint8_t(f.frame_id / 2)));
            last = f.frame_id;
            ++delivered;
        }
    }
    EXPECT_GT(delivered, 5);
}

namespace {
// One datagram into the reassembler, whichever of the two frame messages it carries.
std::optional<std::vector<std::uint8_t>> feed(Reassembler& r, const std::vector<std::uint8_t>& d, TimeNs now = 0) {
    Header h;
    Message m;
    EXPECT_EQ(decode(d.data(), d.size(), h, m), DecodeStatus::Ok);
    if (auto* f = std::get_if<FrameFragment>(&m)) return r.add(*f, now);
    return r.add(std::get<FrameRecovery>(m), now);
}

struct Coded {
    std::vector<std::vector<std::uint8_t>> datagrams;
    int count = 0, groups = 0;
    std::vector<int> recovery;  // per group
};
Coded code(const std::vector<std::uint8_t>& frame, std::uint32_t id, double ratio) {
    Coded c;
    fragment_frame(frame, id, Header{}, c.datagrams, ratio);
    c.count = fragment_count(std::uint32_t(frame.size()));
    c.groups = fec_group_count(c.count, ratio);
    for (int g = 0; g < c.groups; ++g) c.recovery.push_back(fec_recovery_count(fec_group_size(c.count, c.groups, g), ratio));
    return c;
}
}  // namespace

// A group survives the loss of as many of its datagrams as it has recovery blocks, which
// datagrams they are does not matter; one more loses the frame.
TEST(Fec, AnyRecoveryCountOfLossesPerGroupIsRebuilt) {
    std::mt19937 rng(7);
    for (std::size_t size : {std::size_t(1), kMaxFragmentData, kMaxFragmentData + 1, std::size_t(50'000), std::size_t(700'000)})
        for (double ratio : {0.05, 0.25, 1.0}) {
            const auto frame = payload(size, std::uint8_t(size));
            const Coded c = code(frame, 1, ratio);
            int total_r = 0;
            for (int r : c.recovery) total_r += r;
            ASSERT_EQ(int(c.datagrams.size()), c.count + total_r);
            for (const auto& d : c.datagrams) EXPECT_LE(d.size(), kMaxDatagram);
            for (int extra = 0; extra <= 1; ++extra) {
                // Lose recovery[g] (+ extra in group 0) random datagrams of each group: data or recovery.
                std::vector<bool> lost(c.datagrams.size(), false);
                std::size_t first_recovery = std::size_t(c.count);
                for (int g = 0; g < c.groups; ++g) {
                    std::vector<std::size_t> members;
                    for (int i = g; i < c.count; i += c.groups) members.push_back(std::size_t(i));
                    for (int j = 0; j < c.recovery[std::size_t(g)]; ++j) members.push_back(first_recovery + std::size_t(j));
                    first_recovery += std::size_t(c.recovery[std::size_t(g)]);
                    std::shuffle(members.begin(), members.end(), rng);
                    const int n_lose = std::min<int>(int(members.size()), c.recovery[std::size_t(g)] + (g == 0 ? extra : 0));
                    for (int j = 0; j < n_lose; ++j) lost[members[std::size_t(j)]] = true;
                }
                Reassembler r;
                std::optional<std::vector<std::uint8_t>> out;
                for (std::size_t i = 0; i < c.datagrams.size() && !out; ++i)
                    if (!lost[i]) out = feed(r, c.datagrams[i]);
                SCOPED_TRACE(testing::Message() << size << " bytes, ratio " << ratio << ", " << c.groups << " groups");
                if (extra == 0) {
                    ASSERT_TRUE(out);
                    EXPECT_EQ(*out, frame);
                    EXPECT_EQ(r.counters().completed, 1u);
                } else {
                    EXPECT_FALSE(out);  // still waiting (or nothing arrived), never delivered wrong
                    EXPECT_EQ(r.counters().completed, 0u);
                }
            }
        }
}

// Groups take fragments round-robin, so a burst of consecutive losses spreads over them.
TEST(Fec, ABurstSpreadsOverTheGroups) {
    const auto frame = payload(2 * 640 * 480 * 3, 5);  // two raw eyes: 1352 fragments
    const Coded c = code(frame, 3, 0.1);
    ASSERT_GT(c.groups, 1);
    int total_r = 0;
    for (int r : c.recovery) total_r += r;
    // Lose a run of consecutive data fragments as long as all the recovery blocks together.
    Reassembler::Limits lim;
    lim.max_frame_bytes = frame.size();
    Reassembler r(lim);
    std::optional<std::vector<std::uint8_t>> out;
    for (std::size_t i = 0; i < c.datagrams.size() && !out; ++i)
        if (i < 400 || i >= 400 + std::size_t(total_r)) out = feed(r, c.datagrams[i]);
    ASSERT_TRUE(out);
    EXPECT_EQ(*out, frame);
    EXPECT_EQ(r.counters().recovered, 1u);
    EXPECT_EQ(r.counters().recovered_fragments, std::uint64_t(total_r));
}

// Order does not matter (recovery blocks first, data reversed), and a clean link needs none
// of the blocks: they are counted as unneeded, not as stale frames.
TEST(Fec, RecoveryInAnyOrderAndUnneededOnACleanLink) {
    const auto frame = payload(20'000, 9);
    Coded c = code(frame, 4, 0.25);
    std::reverse(c.datagrams.begin(), c.datagrams.end());
    Reassembler r;
    std::optional<std::vector<std::uint8_t>> out;
    std::size_t fed = 0;
    for (const auto& d : c.datagrams) {
        ++fed;
        if ((out = feed(r, d))) break;
    }
    ASSERT_TRUE(out);
    EXPECT_EQ(*out, frame);
    EXPECT_EQ(fed, std::size_t(c.count));  // exactly as many blocks as fragments
    const Coded clean = code(payload(20'000, 10), 5, 0.25);
    Reassembler r2;
    std::size_t i = 0;
    for (; i < std::size_t(clean.count); ++i) out = feed(r2, clean.datagrams[i]);
    ASSERT_TRUE(out);
    EXPECT_EQ(r2.counters().recovered, 0u);
    for (; i < clean.datagrams.size(); ++i) EXPECT_FALSE(feed(r2, clean.datagrams[i]));
    EXPECT_EQ(r2.counters().unneeded_recovery, clean.datagrams.size() - std::size_t(clean.count));
    EXPECT_EQ(r2.counters().stale, 0u);
}

// Jitter reorders datagrams: a frame rebuilt from its recovery blocks before its last data
// fragments came is no lost frame, and neither those fragments nor the blocks of a frame
// completed just before another are counted as stale. A frame superseded before it
// completed is.
TEST(Fec, FragmentsAfterTheirFrameWasRebuiltAreNotStale) {
    const Coded a = code(payload(20'000, 1), 10, 0.25), b = code(payload(20'000, 2), 12, 0.25),
                c = code(payload(20'000, 3), 14, 0.25);
    Reassembler r;
    // Frame 10: all but its first two data fragments, then its recovery blocks: rebuilt.
    std::optional<std::vector<std::uint8_t>> out;
    for (std::size_t i = 2; i < a.datagrams.size() && !out; ++i) out = feed(r, a.datagrams[i]);
    ASSERT_TRUE(out);
    // Frame 12 whole, then frame 10's two late fragments and frame 14's first fragment...
    for (std::size_t i = 0; i < std::size_t(b.count); ++i) out = feed(r, b.datagrams[i]);
    ASSERT_TRUE(out);
    EXPECT_FALSE(feed(r, a.datagrams[0]));
    EXPECT_FALSE(feed(r, a.datagrams[1]));
    EXPECT_FALSE(feed(r, b.datagrams.back()));  // 12's recovery, after 12 completed
    EXPECT_EQ(r.counters().unneeded_fragments, 2u);
    EXPECT_EQ(r.counters().stale, 0u);
    // ...frame 14 begun, frame 16 completes first: 14 is superseded, its fragments stale.
    EXPECT_FALSE(feed(r, c.datagrams[0]));
    const Coded d = code(payload(20'000, 4), 16, 0.25);
    for (std::size_t i = 0; i < std::size_t(d.count); ++i) out = feed(r, d.datagrams[i]);
    ASSERT_TRUE(out);
    EXPECT_FALSE(feed(r, c.datagrams[1]));
    EXPECT_EQ(r.counters().stale, 2u);  // the partial frame, and its fragment after
    EXPECT_EQ(r.counters().unneeded_fragments, 2u);
}

// What the operator reports for the robot's recovery ratio: of the data fragments of the
// frames that ended, those lost. A frame given up counts what it lacked then; a frame
// rebuilt counts what has not come once its late fragments have had time to (late is not
// lost), each late fragment once.
TEST(Fec, FramesThatEndCountTheirLostFragments) {
    constexpr TimeNs kMs = 1'000'000;
    Reassembler r;
    const Coded a = code(payload(20'000, 1), 20, 0.25), b = code(payload(20'000, 2), 22, 0.25),
                c = code(payload(20'000, 3), 24, 0.25);
    ASSERT_EQ(a.count, 15);
    // 20: three data fragments missing, rebuilt; one of them comes late (twice), two never.
    std::optional<std::vector<std::uint8_t>> out;
    for (std::size_t i = 3; i < a.datagrams.size() && !out; ++i) out = feed(r, a.datagrams[i], 0);
    ASSERT_TRUE(out);
    EXPECT_FALSE(feed(r, a.datagrams[0], 10 * kMs));
    EXPECT_FALSE(feed(r, a.datagrams[0], 11 * kMs));
    EXPECT_EQ(r.counters().unneeded_fragments, 1u);
    EXPECT_EQ(r.counters().ended_fragments, 0u);  // not yet: more may come
    r.expire(Reassembler::kLateWindowNs + 1);
    EXPECT_EQ(r.counters().ended_fragments, 15u);
    EXPECT_EQ(r.counters().missing_fragments, 2u);
    EXPECT_FALSE(feed(r, a.datagrams[1], Reassembler::kLateWindowNs + 2));  // later still: counted lost already
    EXPECT_EQ(r.counters().missing_fragments, 2u);
    // 22: only five data fragments came; 24 whole supersedes it: 22 counts at once.
    const TimeNs t = Reassembler::kLateWindowNs + 10 * kMs;
    for (std::size_t i = 0; i < 5; ++i) feed(r, b.datagrams[i], t);
    for (std::size_t i = 0; i < std::size_t(c.count); ++i) out = feed(r, c.datagrams[i], t);
    ASSERT_TRUE(out);
    EXPECT_EQ(r.counters().ended_fragments, 30u);
    EXPECT_EQ(r.counters().missing_fragments, 2u + 10u);
    // A partial frame that times out ends too (and 24, whole, long since).
    const Coded d = code(payload(20'000, 4), 26, 0.25);
    feed(r, d.datagrams[0], t);
    r.expire(10'000'000'000);
    EXPECT_EQ(r.counters().ended_fragments, 60u);
    EXPECT_EQ(r.counters().missing_fragments, 12u + 14u);
}

// A peer's numbers never make the reassembler allocate for a frame they do not describe,
// and blocks that contradict the frame's fragments discard it.
TEST(Fec, ContradictionsDiscardTheFrame) {
    Reassembler r;
    std::vector<std::uint8_t> data(10, 1);
    // 60000 fragments claimed for a 10-byte frame: refused before any allocation.
    EXPECT_FALSE(r.add(FrameFragment{1, 0, 60000, 10, 0, data.data(), 10}, 0));
    EXPECT_EQ(r.counters().inconsistent, 1u);
    EXPECT_EQ(r.partial_frames(), 0u);
    const auto frame = payload(10'000, 2);
    const Coded c = code(frame, 2, 0.5);
    feed(r, c.datagrams[0]);
    feed(r, c.datagrams[std::size_t(c.count)]);  // a first recovery block says: one group
    Header h;
    Message m;
    ASSERT_EQ(decode(c.datagrams.back().data(), c.datagrams.back().size(), h, m), DecodeStatus::Ok);
    FrameRecovery rec = std::get<FrameRecovery>(m);
    rec.groups = 2;  // another coding of the same frame (the decoder accepts it alone)
    rec.group = 1;
    EXPECT_FALSE(r.add(rec, 0));
    EXPECT_EQ(r.counters().inconsistent, 2u);
    EXPECT_EQ(r.partial_frames(), 0u);
}
