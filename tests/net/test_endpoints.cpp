// Real sockets on loopback, end to end.
#include <gtest/gtest.h>

#include <asio.hpp>
#include <thread>

#include "image_compare.hpp"
#include "panoview/core/error.hpp"
#include "panoview/net/endpoints.hpp"
#include "test_frames.hpp"

using namespace panoview;
using namespace panoview::net;

namespace {

constexpr TimeNs kSecond = 1'000'000'000;

RobotDescription description() {
    RobotDescription d;
    d.robot_name = "test-robot";
    d.limits = HeadLimits::icub();
    for (int e = 0; e < 2; ++e) d.cameras[e] = test::icub_camera(e, true);
    return d;
}

RobotEndpoint::Config robot_config(std::uint16_t port = 0) {
    RobotEndpoint::Config c;
    c.host = "127.0.0.1";
    c.port = port;
    c.description = description();
    c.jpeg_quality = 92;
    return c;
}

OperatorEndpoint::Config operator_config(std::uint16_t port) {
    OperatorEndpoint::Config c;
    c.host = "127.0.0.1";
    c.port = port;
    c.ping_hz = 50;
    c.reconnect_ns = 100'000'000;
    return c;
}

StampedFrame make_frame(Eye eye, std::uint64_t seq, TimeNs t, YprDeg head, unsigned seed) {
    StampedFrame f;
    f.stamp = {eye, seq, t, head};
    f.image = std::make_shared<Image>(test::smooth_texture(640, 480, seed));
    return f;
}

std::vector<StampedFrame> collect(OperatorEndpoint& op, std::size_t n, TimeNs timeout) {
    std::vector<StampedFrame> got;
    const TimeNs end = monotonic_now_ns() + timeout;
    while (got.size() < n && monotonic_now_ns() < end) {
        op.wait_for_frames(50'000'000);
        for (auto& f : op.take_frames()) got.push_back(std::move(f));
    }
    return got;
}

void send_garbage_udp(std::uint16_t port, const std::vector<std::vector<std::uint8_t>>& packets) {
    asio::io_context io;
    asio::ip::udp::socket s(io, asio::ip::udp::v4());
    for (const auto& p : packets) s.send_to(asio::buffer(p), asio::ip::udp::endpoint(asio::ip::make_address("127.0.0.1"), port));
}

}  // namespace

TEST(Endpoints, FramesAndStampsArriveIntactInCaptureOrder) {
    RobotEndpoint robot(robot_config());
    OperatorEndpoint op(operator_config(robot.port()));
    ASSERT_TRUE(op.wait_connected(5 * kSecond));
    const auto d = op.description();
    ASSERT_TRUE(d);
    EXPECT_EQ(d->robot_name, "test-robot");
    EXPECT_EQ(d->limits.yaw_max, 45);  // the operator needs no hand-copied config
    EXPECT_DOUBLE_EQ(d->cameras[1].intrinsics.k1, description().cameras[1].intrinsics.k1);
    std::this_thread::sleep_for(std::chrono::milliseconds(300));  // a few clock pings

    std::vector<StampedFrame> sent;
    const TimeNs t0 = monotonic_now_ns();
    for (int i = 0; i < 8; ++i) {
        // Unsynchronised cameras: the right eye 11 ms after the left, turned a little more.
        const YprDeg head{double(i) * 5 - 20, -double(i), 0.5 * i}, head_r{head.yaw + 0.25, head.pitch, head.roll};
        StampedFrame l = make_frame(Eye::Left, i, t0 + i * 33'000'000, head, 100 + i);
        StampedFrame r = make_frame(Eye::Right, i, t0 + i * 33'000'000 + 11'000'000, head_r, 200 + i);
        robot.send_frame(l);
        robot.send_frame(r);
        sent.push_back(l);
        sent.push_back(r);
        std::this_thread::sleep_for(std::chrono::milliseconds(15));
    }
    const auto got = collect(op, sent.size(), 5 * kSecond);
    ASSERT_EQ(got.size(), sent.size());
    for (std::size_t i = 0; i < got.size(); ++i) {
        const auto it = std::find_if(sent.begin(), sent.end(), [&](const StampedFrame& s) {
            return s.stamp.eye == got[i].stamp.eye && s.stamp.sequence == got[i].stamp.sequence;
        });
        ASSERT_NE(it, sent.end());
        EXPECT_DOUBLE_EQ(got[i].stamp.head.yaw, it->stamp.head.yaw);
        EXPECT_DOUBLE_EQ(got[i].stamp.head.roll, it->stamp.head.roll);
        // Same clock on both ends: the mapped capture time equals the original within 1 ms.
        EXPECT_NEAR(double(got[i].stamp.capture_time_ns), double(it->stamp.capture_time_ns), 1e6);
        EXPECT_GT(test::psnr_db(*got[i].image, *it->image), 35.0);
        // Decoded into the eye texture's layout, so its upload is a copy.
        EXPECT_EQ(got[i].image->format, PixelFormat::Rgba8);
        if (i) {
            EXPECT_GE(got[i].stamp.capture_time_ns, got[i - 1].stamp.capture_time_ns);
        }
    }
    const auto stats = op.stats();
    const auto* frames = stats.channel("frames");
    ASSERT_TRUE(frames);
    EXPECT_EQ(frames->latency.at("capture->decoded").count, sent.size());
}

TEST(Endpoints, ClockOffsetOfAShiftedRobotClockIsRecoveredWithinAMillisecond) {
    const TimeNs shift = 250'000'000 + 123'457;
    auto cfg = robot_config();
    cfg.clock = [shift] { return monotonic_now_ns() + shift; };
    RobotEndpoint robot(cfg);
    OperatorEndpoint op(operator_config(robot.port()));
    ASSERT_TRUE(op.wait_connected(5 * kSecond));
    std::this_thread::sleep_for(std::chrono::milliseconds(1200));
    const auto e = op.clock_estimate();
    ASSERT_TRUE(e.valid);
    EXPECT_NEAR(double(e.offset_ns), double(shift), 1e6);
    RecordProperty("offset_error_us", std::to_string((e.offset_ns - shift) / 1000));
    // A frame stamped on the robot clock arrives stamped on the operator's.
    const TimeNs t_robot = cfg.clock();
    StampedFrame l = make_frame(Eye::Left, 0, t_robot, {0, 0, 0}, 1);
    robot.send_frame(l);
    const auto got = collect(op, 1, 3 * kSecond);
    ASSERT_EQ(got.size(), 1u);
    EXPECT_NEAR(double(got[0].stamp.capture_time_ns), double(t_robot - shift), 1e6);
}

TEST(Endpoints, NewestWinsUnderLossAndReordering) {
    auto rcfg = robot_config();
    // Loss is per datagram and a 640x480 frame is ~100 datagrams: 0.5% loses ~40% of frames.
    rcfg.link.delay_ms = 10;
    rcfg.link.jitter_ms = 6;
    rcfg.link.loss = 0.005;
    RobotEndpoint robot(rcfg);
    auto ocfg = operator_config(robot.port());
    ocfg.link.delay_ms = 5;
    ocfg.link.jitter_ms = 4;
    OperatorEndpoint op(ocfg);
    std::mutex mu;
    std::vector<TimeNs> commands;
    robot.on_head_command([&](const HeadCommand& c) {
        std::lock_guard<std::mutex> lk(mu);
        commands.push_back(c.operator_time_ns);
    });
    ASSERT_TRUE(op.wait_connected(5 * kSecond));
    std::this_thread::sleep_for(std::chrono::milliseconds(200));

    const TimeNs t0 = monotonic_now_ns();
    std::vector<StampedFrame> got;
    for (int i = 0; i < 30; ++i) {
        StampedFrame l = make_frame(Eye::Left, i, t0 + i * 10'000'000, {0, 0, 0}, i);
        robot.send_frame(l);
        for (int k = 0; k < 3; ++k) op.send_head_command({double(i % 40), double(k), 0});  // a burst: jitter reorders it
        std::this_thread::sleep_for(std::chrono::milliseconds(12));
        for (auto& f : op.take_frames()) got.push_back(std::move(f));
    }
    for (auto& f : collect(op, 30, kSecond)) got.push_back(std::move(f));
    ASSERT_GT(got.size(), 3u);
    for (std::size_t i = 1; i < got.size(); ++i)
        EXPECT_GT(got[i].stamp.sequence, got[i - 1].stamp.sequence) << "a frame was delivered after a newer one";
    const auto s = op.stats();
    EXPECT_LT(got.size(), 30u);  // loss and reordering cost frames...
    EXPECT_GT(s.channel("frames")->dropped_total() + robot.stats().link.lost, 0u);  // ...and are counted
    std::lock_guard<std::mutex> lk(mu);
    ASSERT_GT(commands.size(), 3u);
    for (std::size_t i = 1; i < commands.size(); ++i) EXPECT_GT(commands[i], commands[i - 1]);
    EXPECT_GT(robot.stats().channel("head-commands")->dropped("old or duplicate"), 0u);
}

TEST(Endpoints, GarbageAndForeignPacketsAreCountedAndHarmless) {
    RobotEndpoint robot(robot_config());
    OperatorEndpoint op(operator_config(robot.port()));
    ASSERT_TRUE(op.wait_connected(5 * kSecond));
    std::vector<std::vector<std::uint8_t>> junk{{}, {1, 2, 3}, std::vector<std::uint8_t>(1400, 0xff)};
    std::vector<std::uint8_t> wrong_session, wrong_version;
    Header h;
    h.session = 12345;  // not this connection's
    encode(h, HeadCommand{1, {0, 0, 0}}, wrong_session);
    junk.push_back(wrong_session);
    encode(Header{}, ClockPing{1}, wrong_version);
    wrong_version[5] = 7;
    junk.push_back(wrong_version);
    for (int i = 0; i < 50; ++i) {
        send_garbage_udp(robot.port(), junk);
        send_garbage_udp(op.udp_port(), junk);
    }
    // A TCP client that speaks nonsense is dropped; the real operator stays served.
    {
        asio::io_context io;
        asio::ip::tcp::socket s(io);
        s.connect(asio::ip::tcp::endpoint(asio::ip::make_address("127.0.0.1"), robot.port()));
        std::vector<std::uint8_t> bad(64, 0x5a);
        asio::error_code ec;
        asio::write(s, asio::buffer(bad), ec);
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    const auto rs = robot.stats(), os = op.stats();
    EXPECT_GE(rs.channel("malformed")->dropped_total(), 200u);
    EXPECT_GE(os.channel("malformed")->dropped_total(), 200u);
    EXPECT_GE(rs.channel("malformed")->dropped("wrong session"), 50u);
    EXPECT_GE(rs.channel("malformed")->dropped("wrong protocol version"), 50u);
    // The intruder replaced the operator's TCP connection; the operator comes back.
    ASSERT_TRUE(op.wait_connected(5 * kSecond));
    for (int i = 0; i < 50 && !robot.operator_connected(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(50));
    const TimeNs t = monotonic_now_ns();
    StampedFrame l = make_frame(Eye::Left, 1, t, {1, 2, 3}, 4);
    bool arrived = false;
    for (int i = 0; i < 20 && !arrived; ++i) {
        robot.send_frame(l);
        arrived = !collect(op, 1, 200'000'000).empty();
    }
    EXPECT_TRUE(arrived);
}

TEST(Endpoints, ARobotThatVanishesAndReturnsIsReconnected) {
    std::uint16_t port;
    std::uint32_t first_session;
    auto op_cfg = operator_config(0);
    std::unique_ptr<OperatorEndpoint> op;
    {
        RobotEndpoint robot(robot_config());
        port = robot.port();
        op_cfg.port = port;
        op = std::make_unique<OperatorEndpoint>(op_cfg);
        ASSERT_TRUE(op->wait_connected(5 * kSecond));
        for (int i = 0; i < 50 && !robot.session(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(20));
        first_session = robot.session();
    }
    for (int i = 0; i < 50 && op->connected(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(20));
    EXPECT_FALSE(op->connected());
    RobotEndpoint robot2(robot_config(port));
    ASSERT_TRUE(op->wait_connected(5 * kSecond));
    for (int i = 0; i < 50 && !robot2.operator_connected(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(20));
    EXPECT_NE(robot2.session(), first_session);
    StampedFrame l = make_frame(Eye::Left, 1, monotonic_now_ns(), {0, 0, 0}, 4);
    robot2.send_frame(l);
    EXPECT_EQ(collect(*op, 1, 3 * kSecond).size(), 1u);
}

TEST(Endpoints, HeadStateAndControlFlow) {
    RobotEndpoint robot(robot_config());
    std::atomic<int> warmups{0};
    robot.on_control([&](ControlCommand c) {
        if (c == ControlCommand::WarmUp) ++warmups;
    });
    OperatorEndpoint op(operator_config(robot.port()));
    ASSERT_TRUE(op.wait_connected(5 * kSecond));
    for (int i = 0; i < 50 && !robot.operator_connected(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(20));
    op.send_control(ControlCommand::WarmUp);
    for (int i = 0; i < 20; ++i) {
        robot.send_head_state(monotonic_now_ns(), {double(i), 1, 2});
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    const auto hs = op.latest_head_state();
    ASSERT_TRUE(hs);
    EXPECT_DOUBLE_EQ(hs->ypr.yaw, 19);
    EXPECT_EQ(warmups.load(), 1);
    // ...and the robot says when its sweep is over.
    EXPECT_EQ(op.warm_ups_done(), 0u);
    robot.send_control(ControlCommand::WarmUpDone);
    for (int i = 0; i < 100 && op.warm_ups_done() == 0; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
    EXPECT_EQ(op.warm_ups_done(), 1u);
}

TEST(Endpoints, AnOperatorThatVanishesAndReturnsIsServedAgain) {
    RobotEndpoint robot(robot_config());
    std::uint32_t first;
    {
        OperatorEndpoint op(operator_config(robot.port()));
        ASSERT_TRUE(op.wait_connected(5 * kSecond));
        for (int i = 0; i < 50 && !robot.operator_connected(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(20));
        first = robot.session();
    }
    for (int i = 0; i < 50 && robot.operator_connected(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(20));
    EXPECT_FALSE(robot.operator_connected());
    StampedFrame l = make_frame(Eye::Left, 1, monotonic_now_ns(), {0, 0, 0}, 4);
    robot.send_frame(l);  // nobody there: counted, not an error
    EXPECT_EQ(robot.stats().channel("frames")->dropped("no operator"), 1u);
    OperatorEndpoint op2(operator_config(robot.port()));
    ASSERT_TRUE(op2.wait_connected(5 * kSecond));
    for (int i = 0; i < 50 && !robot.operator_connected(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(20));
    EXPECT_NE(robot.session(), first);
    l.stamp.capture_time_ns = monotonic_now_ns();
    robot.send_frame(l);
    EXPECT_EQ(collect(op2, 1, 3 * kSecond).size(), 1u);
    EXPECT_GT(op2.stats().channel("frames")->packets_per_s, 0.0);
}

// Settings out of range are refused at construction, naming what was wrong.
TEST(Endpoints, ARobotsSettingsOutOfRangeAreClearErrors) {
    auto refused = [](auto change) {
        RobotEndpoint::Config c = robot_config();
        change(c);
        try {
            RobotEndpoint r(c);
        } catch (const Error& e) {
            return std::string(e.what());
        }
        return std::string();
    };
    EXPECT_NE(refused([](auto& c) { c.jpeg_quality = 0; }).find("jpeg quality"), std::string::npos);
    EXPECT_NE(refused([](auto& c) { c.min_jpeg_quality = 101; }).find("minimum jpeg quality"), std::string::npos);
    EXPECT_NE(refused([](auto& c) { c.fec_ratio = -0.1; }).find("error-correction ratio"), std::string::npos);
    EXPECT_NE(refused([](auto& c) { c.fec_max_ratio = 2; }).find("error-correction ceiling"), std::string::npos);
    EXPECT_EQ(refused([](auto& c) { c.min_jpeg_quality = 95; }), "");  // above jpeg_quality: held at it
}
