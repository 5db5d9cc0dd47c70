#include <gtest/gtest.h>

#include "expect_error.hpp"

#include <random>

#include "panoview/net/depth_codec.hpp"
#include "panoview/net/protocol.hpp"
#include "panoview/net/wire.hpp"

using namespace panoview;
using namespace panoview::net;

namespace {

template <typename T>
T round_trip(const T& msg, Header h = {}) {
    std::vector<std::uint8_t> buf;
    encode(h, msg, buf);
    Header h2;
    Message m;
    EXPECT_EQ(decode(buf.data(), buf.size(), h2, m), DecodeStatus::Ok);
    EXPECT_EQ(h2.session, h.session);
    EXPECT_EQ(h2.seq, h.seq);
    return std::get<T>(m);
}

RobotDescription description() {
    RobotDescription d;
    d.udp_port = 7800;
    d.robot_name = "icubSim";
    d.limits = HeadLimits::icub();
    for (int e = 0; e < 2; ++e) {
        d.cameras[e].intrinsics = CameraIntrinsics::ideal(640, 480, 60);
        d.cameras[e].intrinsics.k1 = -0.1;
        d.cameras[e].extrinsics.t_head_eye_m = Vec3(0.054, e ? -0.034 : 0.034, 0.082);
    }
    return d;
}

DecodeStatus decode_bytes(const std::vector<std::uint8_t>& b) {
    Header h;
    Message m;
    return decode(b.data(), b.size(), h, m);
}

}  // namespace

TEST(Protocol, HeaderIsBigEndianAndDocumented) {
    std::vector<std::uint8_t> buf;
    Header h;
    h.session = 0x01020304;
    h.seq = 0x0a0b0c0d;
    encode(h, ClockPing{0x1122334455667788}, buf);
    // docs/protocol.md: magic "PNVW", version 1, type, flags, length, session, seq.
    const std::vector<std::uint8_t> expect{'P', 'N', 'V', 'W', 0, 1, 19, 0, 0, 0, 0, 8, 1, 2, 3, 4, 10, 11, 12, 13,
                                           0x11, 0x22, 0x33, 0x44, 0x55, 0x66, 0x77, 0x88};
    EXPECT_EQ(buf, expect);
}

TEST(Protocol, EveryMessageRoundTrips) {
    Header h;
    h.session = 77;
    h.seq = 123456;
    EXPECT_EQ(round_trip(Hello{5000, "op"}, h).name, "op");
    const RobotDescription d = round_trip(description(), h);
    EXPECT_EQ(d.robot_name, "icubSim");
    EXPECT_EQ(d.limits.pitch_max, 22);
    EXPECT_DOUBLE_EQ(d.cameras[1].intrinsics.k1, -0.1);
    EXPECT_DOUBLE_EQ(d.cameras[1].extrinsics.t_head_eye_m.y(), -0.034);
    EXPECT_EQ(round_trip(Control{ControlCommand::WarmUp}, h).command, ControlCommand::WarmUp);
    const HeadState s = round_trip(HeadState{42, {10.5, -3.25, 1}}, h);
    EXPECT_EQ(s.time_ns, 42);
    EXPECT_DOUBLE_EQ(s.ypr.pitch, -3.25);
    EXPECT_DOUBLE_EQ(round_trip(HeadCommand{7, {-44.9, 21.9, 0}}, h).target.yaw, -44.9);
    const ClockPong p = round_trip(ClockPong{1, 2, 3}, h);
    EXPECT_EQ(p.t3, 3);
    const CommandEcho c = round_trip(CommandEcho{10, 20, 35}, h);
    EXPECT_EQ(c.operator_time_ns, 10);
    EXPECT_EQ(c.reached_ns, 35);
    // A decoded fragment points into its datagram, so the datagram stays in scope here.
    std::vector<std::uint8_t> data(100, 9);
    std::vector<std::uint8_t> datagram;
    encode(h, FrameFragment{5, 1, 3, 3000, 1356, data.data(), 100}, datagram);
    Header h2;
    Message m;
    ASSERT_EQ(decode(datagram.data(), datagram.size(), h2, m), DecodeStatus::Ok);
    const FrameFragment g = std::get<FrameFragment>(m);
    EXPECT_EQ(g.frame_id, 5u);
    EXPECT_EQ(g.data_size, 100);
    EXPECT_GE(g.data, datagram.data());
    EXPECT_EQ(g.data + g.data_size, datagram.data() + datagram.size());
    EXPECT_EQ(g.data[99], 9);
}

TEST(Protocol, FrameMessageRoundTrips) {
    FrameMessage f;
    f.send_time_ns = 99;
    for (int e = 0; e < 2; ++e) {
        EncodedEye eye;
        eye.stamp = {Eye(e), 17, 1'000'000'000, {5, -2, 0.5}};
        eye.width = 4;
        eye.height = 2;
        eye.encoding = ImageEncoding::RawBgr;
        eye.data.assign(24, std::uint8_t(e + 1));
        f.eyes.push_back(eye);
    }
    std::vector<std::uint8_t> buf;
    encode_frame(f, buf);
    FrameMessage g;
    ASSERT_EQ(decode_frame(buf.data(), buf.size(), g), DecodeStatus::Ok);
    ASSERT_EQ(g.eyes.size(), 2u);
    EXPECT_EQ(g.eyes[1].stamp.eye, Eye::Right);
    EXPECT_EQ(g.eyes[1].data, f.eyes[1].data);
    EXPECT_DOUBLE_EQ(g.eyes[0].stamp.head.roll, 0.5);
}

TEST(Protocol, MalformedMessagesAreRefusedWithAReason) {
    std::vector<std::uint8_t> good;
    encode(Header{}, HeadCommand{5, {1, 2, 3}}, good);
    ASSERT_EQ(decode_bytes(good), DecodeStatus::Ok);

    auto b = good;
    b[0] = 'X';
    EXPECT_EQ(decode_bytes(b), DecodeStatus::BadMagic);
    b = good;
    b[5] = 2;
    EXPECT_EQ(decode_bytes(b), DecodeStatus::BadVersion);
    b = good;
    b[6] = 99;
    EXPECT_EQ(decode_bytes(b), DecodeStatus::UnknownType);
    b = good;
    b.resize(b.size() - 1);
    EXPECT_EQ(decode_bytes(b), DecodeStatus::Truncated);
    b = good;
    b.push_back(0);
    EXPECT_EQ(decode_bytes(b), DecodeStatus::LengthMismatch);
    EXPECT_EQ(decode_bytes({}), DecodeStatus::Truncated);
    b = good;
    b[8] = 0x7f;  // length claims 2 GB
    EXPECT_EQ(decode_bytes(b), DecodeStatus::Oversized);

    for (double bad : {std::nan(""), double(INFINITY), 181.0}) {
        std::vector<std::uint8_t> c;
        encode(Header{}, HeadCommand{5, {bad, 0, 0}}, c);
        EXPECT_EQ(decode_bytes(c), DecodeStatus::BadValue) << bad;
    }
    std::vector<std::uint8_t> c;
    encode(Header{}, HeadState{1, {0, 95, 0}}, c);
    EXPECT_EQ(decode_bytes(c), DecodeStatus::BadValue);
    encode(Header{}, Control{ControlCommand(9)}, c);
    EXPECT_EQ(decode_bytes(c), DecodeStatus::BadValue);
    encode(Header{}, CommandEcho{5, 100, 90}, c);  // reached before it was applied
    EXPECT_EQ(decode_bytes(c), DecodeStatus::BadValue);
    RobotDescription d = description();
    d.cameras[0].intrinsics.fx = std::nan("");
    encode(Header{}, d, c);
    EXPECT_EQ(decode_bytes(c), DecodeStatus::BadValue);
    d = description();
    d.limits.yaw_min = 50;  // min above max
    encode(Header{}, d, c);
    EXPECT_EQ(decode_bytes(c), DecodeStatus::BadValue);
}

TEST(Protocol, FragmentFieldsAreChecked) {
    std::vector<std::uint8_t> data(10, 1), c;
    encode(Header{}, FrameFragment{1, 3, 3, 100, 0, data.data(), 10}, c);  // index >= count
    EXPECT_EQ(decode_bytes(c), DecodeStatus::BadValue);
    encode(Header{}, FrameFragment{1, 0, 1, 5, 0, data.data(), 10}, c);  // data past the frame
    EXPECT_EQ(decode_bytes(c), DecodeStatus::BadValue);
    encode(Header{}, FrameFragment{1, 0, 1, 0xffffffffu, 0, data.data(), 10}, c);  // absurd total
    EXPECT_EQ(decode_bytes(c), DecodeStatus::Oversized);
    encode(Header{}, FrameFragment{1, 0, 2, 100000, 0, data.data(), 10}, c);  // count cannot hold total
    EXPECT_EQ(decode_bytes(c), DecodeStatus::BadValue);
}

TEST(Protocol, BadFrameMessagesAreRefused) {
    FrameMessage f;
    EncodedEye e;
    e.stamp = {Eye::Left, 1, 100, {0, 0, 0}};
    e.width = 640;
    e.height = 480;
    e.encoding = ImageEncoding::RawBgr;
    e.data.assign(10, 0);  // raw data that does not match 640x480x3
    f.eyes = {e};
    std::vector<std::uint8_t> buf;
    encode_frame(f, buf);
    FrameMessage g;
    EXPECT_EQ(decode_frame(buf.data(), buf.size(), g), DecodeStatus::BadValue);

    e.encoding = ImageEncoding::Jpeg;
    e.width = 60000;  // absurd image size
    f.eyes = {e};
    encode_frame(f, buf);
    EXPECT_EQ(decode_frame(buf.data(), buf.size(), g), DecodeStatus::Oversized);

    e.width = 640;
    EncodedEye r = e;
    f.eyes = {e, r};  // two left eyes in one message
    encode_frame(f, buf);
    EXPECT_EQ(decode_frame(buf.data(), buf.size(), g), DecodeStatus::BadValue);

    // Two eyes of two instants are two frames, each with its own stamp (unsynchronised
    // cameras): accepted, and each keeps its own time and orientation.
    r.stamp.capture_time_ns = 101;
    r.stamp.eye = Eye::Right;
    r.stamp.head = {3, -2, 1};
    f.eyes = {e, r};
    encode_frame(f, buf);
    ASSERT_EQ(decode_frame(buf.data(), buf.size(), g), DecodeStatus::Ok);
    EXPECT_EQ(g.eyes[0].stamp.capture_time_ns, 100);
    EXPECT_EQ(g.eyes[1].stamp.capture_time_ns, 101);
    EXPECT_EQ(g.eyes[1].stamp.head.yaw, 3);

    // A length field larger than the message: refused without allocating it.
    f.eyes = {e};
    encode_frame(f, buf);
    buf[buf.size() - e.data.size() - 4] = 0x7f;
    EXPECT_EQ(decode_frame(buf.data(), buf.size(), g), DecodeStatus::Truncated);
}

// A range image rides with its frame: lossless through the codec, its size checked
// against its image, nonsense refused by name (docs/protocol.md).
TEST(Protocol, RangeImagesRoundTripWithTheirFrame) {
    DepthImage d(320, 240);
    for (int y = 0; y < d.height; ++y)
        for (int x = 0; x < d.width; ++x) d.range_mm[std::size_t(y) * d.width + x] = std::uint16_t(x < 100 ? 0 : 400 + x + y);
    FrameMessage f;
    EncodedEye e;
    e.stamp = {Eye::Right, 3, 100, {1, 2, 3}};
    e.width = 640;
    e.height = 480;
    e.data.assign(50, 7);
    encode_depth(d, e.depth_data);
    EXPECT_LT(e.depth_data.size(), d.range_mm.size() * 2 / 4) << "smooth ranges deflate";
    e.depth_width = 320;
    e.depth_height = 240;
    f.eyes = {e};
    std::vector<std::uint8_t> buf;
    encode_frame(f, buf);
    FrameMessage g;
    ASSERT_EQ(decode_frame(buf.data(), buf.size(), g), DecodeStatus::Ok);
    ASSERT_EQ(g.eyes[0].depth_width, 320);
    const DepthImage back = decode_depth(g.eyes[0].depth_data.data(), g.eyes[0].depth_data.size(), 320, 240);
    EXPECT_EQ(back.range_mm, d.range_mm);
    EXPECT_EQ(g.eyes[0].data, e.data);

    // A frame without one decodes with none.
    e.depth_width = e.depth_height = 0;
    e.depth_data.clear();
    f.eyes = {e};
    encode_frame(f, buf);
    ASSERT_EQ(decode_frame(buf.data(), buf.size(), g), DecodeStatus::Ok);
    EXPECT_TRUE(g.eyes[0].depth_data.empty());

    // A size that does not divide the image by 1, 2 or 4: refused.
    encode_depth(d, e.depth_data);
    e.depth_width = 300;
    e.depth_height = 240;
    f.eyes = {e};
    encode_frame(f, buf);
    EXPECT_EQ(decode_frame(buf.data(), buf.size(), g), DecodeStatus::BadValue);
    // Its length beyond the message: truncated, nothing allocated.
    e.depth_width = 320;
    f.eyes = {e};
    encode_frame(f, buf);
    buf[buf.size() - e.depth_data.size() - 4] = 0x7f;
    EXPECT_EQ(decode_frame(buf.data(), buf.size(), g), DecodeStatus::Truncated);

    // The codec: bytes that are not zlib, or inflate to the wrong count, are named.
    const std::vector<std::uint8_t> junk(100, 0x55);
    EXPECT_TRUE(test::fails_with([&] { decode_depth(junk.data(), junk.size(), 320, 240); }, "not zlib"));
    std::vector<std::uint8_t> small;
    encode_depth(DepthImage(10, 10), small);
    EXPECT_TRUE(test::fails_with([&] { decode_depth(small.data(), small.size(), 320, 240); }, "100 values, not 76800"));
    std::vector<std::uint8_t> big;
    encode_depth(DepthImage(640, 480), big);
    EXPECT_TRUE(test::fails_with([&] { decode_depth(big.data(), big.size(), 320, 240); }, "more than"));
    EXPECT_TRUE(test::fails_with([&] { decode_depth(small.data(), small.size(), 0, 240); }, "0x240"));
    EXPECT_TRUE(test::fails_with([&] { decode_depth(small.data(), small.size(), 100000, 2); }, "100000x2"));
}

TEST(Protocol, RandomBytesNeverCrashTheDecoders) {
    std::mt19937 rng(1);
    std::vector<std::uint8_t> good;
    encode(Header{}, description(), good);
    for (int i = 0; i < 20000; ++i) {
        auto b = good;
        const int flips = 1 + rng() % 8;
        for (int k = 0; k < flips; ++k) b[rng() % b.size()] = std::uint8_t(rng());
        if (rng() % 4 == 0) b.resize(rng() % b.size());
        Header h;
        Message m;
        decode(b.data(), b.size(), h, m);
        FrameMessage f;
        decode_frame(b.data(), b.size(), f);
    }
    SUCCEED();
}

TEST(Protocol, RecoveryBlocksRoundTripAndTheirLayoutIsChecked) {
    std::vector<std::uint8_t> block(kMaxFragmentData, 3), d;
    Header h;
    h.seq = 9;
    // 100 fragments in 2 groups: group 1 holds 50 of them, with 5 recovery blocks.
    encode(h, FrameRecovery{9, 100, 99 * kMaxFragmentData + 1, 2, 1, 4, 5, block.data(), std::uint16_t(block.size())}, d);
    EXPECT_LE(d.size(), kMaxDatagram);
    Header h2;
    Message m;
    ASSERT_EQ(decode(d.data(), d.size(), h2, m), DecodeStatus::Ok);
    const FrameRecovery r = std::get<FrameRecovery>(m);
    EXPECT_EQ(r.count, 100);
    EXPECT_EQ(r.groups, 2);
    EXPECT_EQ(r.group, 1);
    EXPECT_EQ(r.index, 4);
    EXPECT_EQ(r.recovery_count, 5);
    EXPECT_EQ(r.data_size, kMaxFragmentData);
    auto status = [&](FrameRecovery x) {
        encode(h, x, d);
        return decode_bytes(d);
    };
    const std::uint32_t total = 99 * kMaxFragmentData + 1;
    const std::uint16_t bs = std::uint16_t(block.size());
    EXPECT_EQ(status({9, 100, total, 2, 2, 0, 5, block.data(), bs}), DecodeStatus::BadValue);    // group >= groups
    EXPECT_EQ(status({9, 100, total, 2, 1, 5, 5, block.data(), bs}), DecodeStatus::BadValue);    // index >= recovery count
    EXPECT_EQ(status({9, 100, total, 0, 0, 0, 5, block.data(), bs}), DecodeStatus::BadValue);    // no groups
    EXPECT_EQ(status({9, 100, total, 101, 0, 0, 5, block.data(), bs}), DecodeStatus::BadValue);  // more groups than fragments
    EXPECT_EQ(status({9, 100, total + kMaxFragmentData, 2, 1, 0, 5, block.data(), bs}), DecodeStatus::BadValue);  // count != size
    EXPECT_EQ(status({9, 300, 299 * kMaxFragmentData + 1, 1, 0, 0, 5, block.data(), bs}), DecodeStatus::BadValue);  // > 256 blocks
    EXPECT_EQ(status({9, 100, total, 2, 1, 0, 5, block.data(), 100}), DecodeStatus::BadValue);   // not a whole block
    EXPECT_EQ(status({9, 100, 0xffffffffu, 2, 1, 0, 5, block.data(), bs}), DecodeStatus::Oversized);
}

TEST(Protocol, ReceiverReportsRoundTripAndAreChecked) {
    Header h;
    const ReceiverReport r = round_trip(ReceiverReport{1'234'567, 100'000'000, 35'000'000}, h);
    EXPECT_EQ(r.bytes, 1'234'567u);
    EXPECT_EQ(r.interval_ns, 100'000'000);
    EXPECT_EQ(r.delay_ns, 35'000'000);
    std::vector<std::uint8_t> d;
    encode(h, ReceiverReport{10, 0, 5}, d);  // no interval
    EXPECT_EQ(decode_bytes(d), DecodeStatus::BadValue);
    // A delay is read on two clocks, so negative is fine; beyond 2^62 ns it is refused
    // (differences of two must not overflow); "none" has its own value.
    encode(h, ReceiverReport{10, 100, -2}, d);
    EXPECT_EQ(decode_bytes(d), DecodeStatus::Ok);
    encode(h, ReceiverReport{10, 100, ReceiverReport::kMaxDelayMagnitude + 1}, d);
    EXPECT_EQ(decode_bytes(d), DecodeStatus::BadValue);
    encode(h, ReceiverReport{10, 100, -ReceiverReport::kMaxDelayMagnitude - 1}, d);
    EXPECT_EQ(decode_bytes(d), DecodeStatus::BadValue);
    EXPECT_EQ(round_trip(ReceiverReport{10, 100, ReceiverReport::kNoDelay}, h).delay_ns, ReceiverReport::kNoDelay);
    const ReceiverReport f = round_trip(ReceiverReport{10, 100, -5, 77, 160, 16}, h);
    EXPECT_EQ(f.frame_send_ns, 77);
    EXPECT_EQ(f.fragments_ended, 160u);
    EXPECT_EQ(f.fragments_missing, 16u);
    encode(h, ReceiverReport{10, 100, 5, 0, 16, 17}, d);  // more missing than ended
    EXPECT_EQ(decode_bytes(d), DecodeStatus::BadValue);
}
