#include <gtest/gtest.h>

#include <fstream>
#include <random>
#include <thread>

#include "expect_error.hpp"
#include "image_compare.hpp"
#include "panoview/core/error.hpp"
#include "panoview/net/clock_sync.hpp"
#include "panoview/net/jpeg_codec.hpp"
#include "panoview/net/link_emulator.hpp"
#include "test_frames.hpp"

using namespace panoview;
using namespace panoview::net;

TEST(Jpeg, RoundTripKeepsTheImage) {
    JpegCodec c;
    const Image in = test::smooth_texture(640, 480, 3);
    std::vector<std::uint8_t> jpg;
    c.encode(in, 90, jpg);
    EXPECT_LT(jpg.size(), in.pixels.size() / 4);
    const Image out = c.decode(jpg.data(), jpg.size(), 640, 480);
    EXPECT_GT(test::psnr_db(out, in), 35.0);
    // The same pixels in every output layout (compare_rgb reads each by its format).
    for (PixelFormat f : {PixelFormat::Bgra8, PixelFormat::Rgba8}) {
        const Image o = c.decode(jpg.data(), jpg.size(), 640, 480, f);
        EXPECT_EQ(o.format, f);
        EXPECT_EQ(test::compare_rgb(o, out).max_abs, 0);
    }
}

TEST(Jpeg, StreamSizeIsReadFromTheHeader) {
    JpegCodec c;
    std::vector<std::uint8_t> jpg;
    c.encode(test::smooth_texture(96, 40, 2), 80, jpg);
    int w = 0, h = 0;
    c.stream_size(jpg.data(), jpg.size(), w, h);
    EXPECT_EQ(w, 96);
    EXPECT_EQ(h, 40);
    std::vector<std::uint8_t> junk(64, 0x42);
    EXPECT_THROW(c.stream_size(junk.data(), junk.size(), w, h), Error);
}

TEST(Jpeg, FilesAreReadAtTheirOwnOrTheExpectedSizeAndErrorsNameThem) {
    JpegCodec c;
    const Image in = test::smooth_texture(96, 40, 2);
    std::vector<std::uint8_t> jpg;
    c.encode(in, 90, jpg);
    const auto dir = test::test_output_dir("jpeg_files");
    const auto good = dir / "good.jpg", junk = dir / "junk.jpg";
    std::ofstream(good, std::ios::binary).write(reinterpret_cast<const char*>(jpg.data()), std::streamsize(jpg.size()));
    std::ofstream(junk) << "not a jpeg at all";
    const Image own = c.read_file(good, PixelFormat::Rgba8);
    EXPECT_EQ(own.width, 96);
    EXPECT_EQ(own.height, 40);
    EXPECT_EQ(own.format, PixelFormat::Rgba8);
    EXPECT_GT(test::psnr_db(own, in), 35.0);
    EXPECT_EQ(c.read_file(good, PixelFormat::Bgr8, 96, 40).pixels, c.decode(jpg.data(), jpg.size(), 96, 40).pixels);
    EXPECT_TRUE(test::fails_with([&] { c.read_file(good, PixelFormat::Rgba8, 640, 480); }, "good.jpg"));
    EXPECT_TRUE(test::fails_with([&] { c.read_file(junk, PixelFormat::Rgba8); }, "junk.jpg"));
    EXPECT_TRUE(test::fails_with([&] { c.read_file(dir / "missing.jpg", PixelFormat::Rgba8); }, "missing.jpg: cannot open"));
    // A stream wider than the file bound is refused before its image is allocated.
    c.encode(Image(JpegCodec::kMaxFileSide + 1, 8, PixelFormat::Bgr8), 50, jpg);
    const auto wide = dir / "wide.jpg";
    std::ofstream(wide, std::ios::binary).write(reinterpret_cast<const char*>(jpg.data()), std::streamsize(jpg.size()));
    EXPECT_TRUE(test::fails_with([&] { c.read_file(wide, PixelFormat::Rgba8); }, "at most 16384"));
}

TEST(Jpeg, CorruptOrLyingStreamsAreErrorsNotCrashes) {
    JpegCodec c;
    std::vector<std::uint8_t> jpg;
    c.encode(test::smooth_texture(64, 48, 1), 80, jpg);
    EXPECT_THROW(c.decode(jpg.data(), jpg.size(), 640, 480), Error);  // size disagrees with the packet
    std::vector<std::uint8_t> junk(500, 0x42);
    EXPECT_THROW(c.decode(junk.data(), junk.size(), 64, 48), Error);
    // A truncated stream still decodes (libjpeg-turbo warns) or fails cleanly.
    std::vector<std::uint8_t> cut(jpg.begin(), jpg.begin() + jpg.size() / 2);
    try {
        c.decode(cut.data(), cut.size(), 64, 48);
    } catch (const Error&) {
    }
    std::mt19937 rng(2);
    for (int i = 0; i < 200; ++i) {
        auto b = jpg;
        for (int k = 0; k < 5; ++k) b[rng() % b.size()] = std::uint8_t(rng());
        try {
            c.decode(b.data(), b.size(), 64, 48);
        } catch (const Error&) {
        }
    }
    SUCCEED();
}

TEST(ClockSync, RecoversOffsetDespiteQueueingNoise) {
    ClockSync cs;
    std::mt19937 rng(3);
    std::exponential_distribution<double> queueing(1.0 / 3e6);  // mean 3 ms of extra delay
    const TimeNs offset = 123'456'789, base = 5'000'000;
    TimeNs t = 1'000'000'000;
    for (int i = 0; i < 64; ++i) {
        const TimeNs t1 = t;
        const TimeNs t2 = t1 + base + TimeNs(queueing(rng)) + offset;
        const TimeNs t3 = t2 + 50'000;
        const TimeNs t4 = t3 - offset + base + TimeNs(queueing(rng));
        EXPECT_TRUE(cs.add(t1, t2, t3, t4));
        t += 50'000'000;
    }
    const auto e = cs.estimate();
    ASSERT_TRUE(e.valid);
    EXPECT_NEAR(double(e.offset_ns), double(offset), 1e6);
    EXPECT_NEAR(double(e.rtt_ns), 2.0 * base, 2e6);
    EXPECT_EQ(cs.to_operator(offset + 10), 10 + (offset - e.offset_ns));
    EXPECT_FALSE(cs.add(100, 0, 0, 50));  // t4 before t1: refused
}

// A slow link the frames fill: the pongs wait in its queue (robot -> operator) for 20 to
// 500 ms, and only a few slip through while it is empty. Each queued sample is off by half
// its wait; the estimate must come from the few. (The lowest quarter's median was 29 ms off.)
TEST(ClockSync, AQueueOneWayDoesNotBiasTheEstimate) {
    ClockSync cs;
    std::mt19937 rng(5);
    std::uniform_int_distribution<TimeNs> queue(20'000'000, 500'000'000);
    const TimeNs offset = -61'000'000, base = 60'000;
    TimeNs t = 1'000'000'000;
    for (int i = 0; i < 32; ++i) {
        const TimeNs wait = i % 11 == 3 ? TimeNs(rng() % 20'000) : queue(rng);  // 3 of 32 unqueued
        const TimeNs t1 = t, t2 = t1 + base + offset, t3 = t2 + 20'000;
        const TimeNs t4 = t3 - offset + base + wait;
        ASSERT_TRUE(cs.add(t1, t2, t3, t4));
        t += 50'000'000;
    }
    const auto e = cs.estimate();
    EXPECT_NEAR(double(e.offset_ns), double(offset), 0.1e6);
    EXPECT_LT(e.rtt_ns, 200'000);
}

TEST(LinkEmulator, PassThroughDeliversImmediately) {
    int n = 0;
    LinkEmulator l(LinkConfig{}, [&](const std::vector<std::uint8_t>&) { ++n; });
    l.submit({1, 2, 3});
    EXPECT_EQ(n, 1);
}

TEST(LinkEmulator, DelayLossJitterAndBandwidth) {
    std::mutex mu;
    std::vector<std::pair<int, TimeNs>> got;
    LinkConfig cfg;
    cfg.delay_ms = 30;
    cfg.jitter_ms = 10;
    cfg.loss = 0.2;
    cfg.seed = 9;
    std::map<int, TimeNs> sent;
    {
        LinkEmulator l(cfg, [&](const std::vector<std::uint8_t>& d) {
            std::lock_guard<std::mutex> lk(mu);
            got.emplace_back(d[0] | (d[1] << 8), monotonic_now_ns());
        });
        for (int i = 0; i < 400; ++i) {
            {
                std::lock_guard<std::mutex> lk(mu);
                sent[i] = monotonic_now_ns();
            }
            l.submit({std::uint8_t(i & 0xff), std::uint8_t(i >> 8)});
            std::this_thread::sleep_for(std::chrono::microseconds(500));
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(150));
        const auto c = l.counters();
        EXPECT_EQ(c.submitted, 400u);
        EXPECT_EQ(c.lost + c.delivered, 400u);
    }
    const double loss = 1.0 - double(got.size()) / 400.0;
    EXPECT_NEAR(loss, 0.2, 0.07);
    double sum = 0;
    int reordered = 0;
    for (std::size_t i = 0; i < got.size(); ++i) {
        sum += ns_to_ms(got[i].second - sent[got[i].first]);
        if (i && got[i].first < got[i - 1].first) ++reordered;
    }
    // 30 ms configured; a loaded machine (the suite runs in parallel) wakes threads late.
    EXPECT_GT(sum / got.size(), 27.0);
    EXPECT_LT(sum / got.size(), 45.0);
    EXPECT_GT(reordered, 10);  // 10 ms jitter with 0.5 ms spacing reorders

    // Bandwidth: 200 datagrams of 1250 bytes at 1 Mbit/s take about 2 s; in 0.5 s about 50 arrive.
    std::atomic<int> arrived{0};
    LinkConfig bw;
    bw.bandwidth_mbps = 1.0;
    LinkEmulator l2(bw, [&](const std::vector<std::uint8_t>&) { ++arrived; });
    for (int i = 0; i < 200; ++i) l2.submit(std::vector<std::uint8_t>(1250));
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
    EXPECT_GE(arrived.load(), 30);  // about 50; never all 200 (the cap holds)
    EXPECT_LE(arrived.load(), 65);
}

TEST(LinkEmulator, BadSettingsAreRefused) {
    LinkConfig c;
    c.loss = 1.5;
    EXPECT_THROW(LinkEmulator(c, [](const std::vector<std::uint8_t>&) {}), Error);
    c = {};
    c.delay_ms = std::nan("");
    EXPECT_THROW(c.validate("x"), Error);
}
