// The YARP protocol against real YARP 4.0 byte captures: every capture decodes to the
// values its description gives, and encoding those values gives back the same bytes.
#include <gtest/gtest.h>

#include <cstring>

#include "capture.hpp"
#include "panoview/yarp/protocol.hpp"

using namespace panoview;
using namespace panoview::yarp;
using test::load_capture;

namespace {

// The captures are part of the repository: a missing one is a failure, not a skip.
#define LOAD_CAPTURE(var, name)                                                    \
    const test::Capture var = load_capture(name);                                  \
    ASSERT_TRUE(var.loaded) << "capture " << name << " not found in " << test::capture_dir()
#define LOAD_CAPTURE3(var, name)                                                   \
    const test::Capture var = load_capture(name, "yarp3");                         \
    ASSERT_TRUE(var.loaded) << "capture " << name << " not found in " << test::capture_dir("yarp3")

std::vector<std::uint8_t> sub(const std::vector<std::uint8_t>& v, std::size_t a, std::size_t n) {
    return {v.begin() + std::ptrdiff_t(a), v.begin() + std::ptrdiff_t(a + n)};
}
std::vector<std::uint8_t> text(const std::string& s) { return {s.begin(), s.end()}; }
std::vector<std::uint8_t> cat(std::vector<std::uint8_t> a, const std::vector<std::uint8_t>& b) {
    a.insert(a.end(), b.begin(), b.end());
    return a;
}

std::vector<Message> read_all(const std::vector<std::uint8_t>& stream, std::size_t skip, MessageReader& r) {
    r.feed(stream.data() + skip, stream.size() - skip);
    std::vector<Message> out;
    while (auto m = r.next()) out.push_back(std::move(*m));
    return out;
}

// The red line of the fake frame grabber: which rows hold non-zero pixels.
std::vector<int> lit_rows(const YarpImage& img) {
    std::vector<int> rows;
    for (int y = 0; y < img.height; ++y)
        for (int x = 0; x < img.width * img.depth; ++x)
            if (img.pixels[std::size_t(y * img.width * img.depth + x)]) {
                rows.push_back(y);
                break;
            }
    return rows;
}

}  // namespace

TEST(YarpNameServer, CapturesDecodeAndRequestsEncodeToTheSameBytes) {
    {
        LOAD_CAPTURE(c, "ns_query");
        EXPECT_EQ(c.client, text(ns_query_text("/icub/cam/left")));
        const auto contact = parse_ns_reply(std::string(c.server.begin(), c.server.end()));
        ASSERT_TRUE(contact);
        EXPECT_EQ(contact->name, "/icub/cam/left");
        EXPECT_EQ(contact->host, "127.0.0.1");
        EXPECT_EQ(contact->port, 10009);
        EXPECT_EQ(contact->carrier, "tcp");
    }
    {
        LOAD_CAPTURE(c, "ns_register");
        EXPECT_EQ(c.client, text(ns_register_text("/panoview/test", "127.0.0.1", 33543)));
        EXPECT_EQ(parse_ns_reply(std::string(c.server.begin(), c.server.end()))->port, 33543);
    }
    {
        LOAD_CAPTURE(c, "ns_query_registered");
        EXPECT_EQ(parse_ns_reply(std::string(c.server.begin(), c.server.end()))->name, "/panoview/test");
    }
    {
        LOAD_CAPTURE(c, "ns_unregister");
        EXPECT_EQ(c.client, text(ns_unregister_text("/panoview/test")));
        EXPECT_FALSE(parse_ns_reply(std::string(c.server.begin(), c.server.end())));
    }
    {
        LOAD_CAPTURE(c, "ns_query_unknown");
        EXPECT_FALSE(parse_ns_reply(std::string(c.server.begin(), c.server.end())));  // not registered
    }
    EXPECT_THROW(parse_ns_reply("HTTP/1.1 400 Bad Request\r\n"), Error);  // not a name server
    EXPECT_THROW(parse_ns_reply("registration name /x ip h port 99999 type tcp\r\n*** end of message\r\n"), Error);
}

// /icub/cam/left over tcp with a reverse connection: our header, YARP's port, the '~r'
// request and its ack, three images with envelopes, each acknowledged by us.
TEST(YarpCarrier, CameraStreamOverTcpDecodesAndReencodesExactly) {
    LOAD_CAPTURE(c, "cam_left_tcp_reverse");
    const auto header = encode_connection_header(Carrier::Tcp, "/panoview/camreader");
    EXPECT_EQ(sub(c.client, 0, header.size()), header);
    EXPECT_EQ(parse_carrier(c.client.data()), Carrier::Tcp);
    EXPECT_EQ(parse_yarp_int(c.server.data()), 10009);
    const auto reverse = encode_message(PortCommand{'r', ""}, {});
    EXPECT_EQ(sub(c.client, header.size(), reverse.size()), reverse);
    const auto ack = encode_yarp_int(0);
    for (int i = 0; i < 3; ++i) EXPECT_EQ(sub(c.client, header.size() + reverse.size() + 8 * std::size_t(i), 8), ack);

    MessageReader r;
    const auto msgs = read_all(c.server, 8, r);
    ASSERT_EQ(msgs.size(), 3u);
    EXPECT_EQ(r.acks(), 1u);  // the ack of the reverse request
    std::size_t at = 8 + 8;   // after the header reply and that ack
    for (int i = 0; i < 3; ++i) {
        const Message& m = msgs[std::size_t(i)];
        ASSERT_TRUE(m.envelope);
        EXPECT_EQ(m.envelope->seq, 8 + i);
        const YarpImage img = decode_image(m.payload);
        EXPECT_EQ(img.width, 32);
        EXPECT_EQ(img.height, 24);
        EXPECT_EQ(img.pixel_code, kPixelRgb);
        EXPECT_EQ(lit_rows(img), std::vector<int>{3 + i}) << "message " << i;
        // Encoding the same image and envelope gives YARP's bytes, blocks as YARP splits them.
        const auto enc = encode_image(img);
        const auto again = encode_message(PortCommand{0, m.command.text}, {sub(enc, 0, 60), sub(enc, 60, enc.size() - 60)});
        EXPECT_EQ(sub(c.server, at, again.size()), again) << "message " << i;
        at += again.size();
    }
    EXPECT_EQ(msgs[0].command.text, "D 8 1797050006.80642");
    EXPECT_EQ(msgs[0].envelope->time_ns, 1797050006806420000);
    Envelope e{8, 1797050006.80642, 0};
    EXPECT_EQ(encode_data_message(msgs[0].payload, &e), encode_message(PortCommand{0, "D 8 1797050006.80642"}, {msgs[0].payload}));
}

TEST(YarpCarrier, FastTcpAndYarpsOwnPushConnection) {
    {
        LOAD_CAPTURE(c, "cam_left_fast_tcp_reverse");
        EXPECT_EQ(parse_carrier(c.client.data()), Carrier::FastTcp);
        EXPECT_EQ(sub(c.client, 0, 8), sub(encode_connection_header(Carrier::FastTcp, "x"), 0, 8));
        MessageReader r;
        const auto msgs = read_all(c.server, 8, r);
        ASSERT_EQ(msgs.size(), 3u);
        EXPECT_EQ(r.acks(), 0u);  // fast_tcp: no acknowledgements at all
        EXPECT_EQ(msgs[2].envelope->seq, 13);
        EXPECT_EQ(decode_image(msgs[2].payload).width, 32);
    }
    {
        LOAD_CAPTURE(c, "cam_left_tcp_push_yarp_connect");
        // Here YARP is the client: its own header, name and messages.
        EXPECT_EQ(sub(c.client, 0, 27), encode_connection_header(Carrier::Tcp, "/icub/cam/left"));
        MessageReader r;
        const auto msgs = read_all(c.client, 27, r);
        ASSERT_EQ(msgs.size(), 3u);
        EXPECT_EQ(msgs[0].command.text, "D 13 1797050183.84242");
        EXPECT_EQ(decode_image(msgs[1].payload).height, 24);
    }
}

// The head: state:o vectors, both streaming commands byte for byte, the control-mode RPC
// and its bare-bottle reply.
TEST(YarpControlBoard, StateCommandsAndRpcMatchTheCaptures) {
    {
        LOAD_CAPTURE(c, "head_state_tcp_reverse");
        MessageReader r;
        const auto msgs = read_all(c.server, 8, r);
        ASSERT_EQ(msgs.size(), 3u);
        const auto j = decode_joint_vector(msgs[0].payload, WireVersion::Yarp4);
        EXPECT_EQ(j, std::vector<double>(6, 0.0));
        EXPECT_EQ(msgs[0].envelope->seq, 8224);
        // State is sent as two blocks (tag and count, then the doubles).
        List zeros(6, Value{0.0});
        const auto body = encode_bottle(zeros, WireVersion::Yarp4);
        const auto again = encode_message(PortCommand{0, msgs[0].command.text}, {sub(body, 0, 8), sub(body, 8, 48)});
        EXPECT_EQ(sub(c.server, 16, again.size()), again);
        // Read with 3.x's numbering, a 4.0 double is not a double: a clear error.
        try {
            decode_joint_vector(msgs[0].payload, WireVersion::Yarp3);
            ADD_FAILURE() << "4.0 doubles decoded as 3.x";
        } catch (const Error& e) {
            EXPECT_NE(std::string(e.what()).find("other YARP version"), std::string::npos) << e.what();
        }
    }
    struct Cmd {
        const char* capture;
        const char* after;
        std::vector<double> values;
        bool direct;
    };
    for (const Cmd& k : {Cmd{"head_cmd_ipod_dpos", "head_state_after_dpos", {1.5, 12.75, 33.0, 0.5, 89.875, 45.25}, true},
                         Cmd{"head_cmd_ipos_poss", "head_state_after_poss", {10, 20.5, 30.25, 40.125, 50.0625, 60.03125}, false}}) {
        LOAD_CAPTURE(c, k.capture);
        const auto header = encode_connection_header(Carrier::Tcp, "/panoview/headcmd");
        EXPECT_EQ(sub(c.client, 0, header.size()), header) << k.capture;
        const auto payload = k.direct ? encode_position_direct(k.values, WireVersion::Yarp4)
                                      : encode_position_move(k.values, WireVersion::Yarp4);
        const auto msg = encode_message(PortCommand{'D', ""}, {payload});
        EXPECT_EQ(sub(c.client, header.size(), c.client.size() - header.size()), msg) << k.capture;
        EXPECT_EQ(sub(c.server, 8, 8), encode_yarp_int(0)) << k.capture;  // acknowledged
        // Decoded back: (ipod dpos) (values).
        const List l = decode_bottle(payload.data(), payload.size(), WireVersion::Yarp4);
        ASSERT_EQ(l.size(), 2u);
        EXPECT_EQ(std::get<Vocab>(l[0].list()[0].v).code, vocab(k.direct ? "ipod" : "ipos"));
        EXPECT_EQ(*l[1].list()[5].number(), k.values[5]);
        // The state afterwards shows exactly those values.
        LOAD_CAPTURE(s, k.after);
        MessageReader r;
        const auto msgs = read_all(s.server, 8, r);
        ASSERT_FALSE(msgs.empty());
        EXPECT_EQ(decode_joint_vector(msgs.back().payload, WireVersion::Yarp4), k.values);
    }
    {
        LOAD_CAPTURE(c, "head_rpc_setControlModeAll_posd");
        const auto header = encode_connection_header(Carrier::Tcp, "/panoview/headrpc");
        const auto msg = encode_message(PortCommand{'d', ""}, {encode_set_control_mode_all(vocab("posd"), 6, WireVersion::Yarp4)});
        EXPECT_EQ(c.client, cat(header, msg));
        std::size_t used = 0;
        const List reply = decode_bottle_prefix(c.server.data() + 8, c.server.size() - 8, WireVersion::Yarp4, used);
        ASSERT_EQ(reply.size(), 1u);
        EXPECT_EQ(std::get<Vocab>(reply[0].v).code, vocab("ok"));
        EXPECT_EQ(sub(c.server, 8 + used, 8), encode_yarp_int(0));
    }
}

// Bad bytes: clear errors, never a crash or a huge allocation.
TEST(YarpProtocol, BadInputIsRefusedWithAReason) {
    MessageReader r(1 << 20);
    const std::vector<std::uint8_t> junk{'G', 'E', 'T', ' ', '/', ' ', 'H', 'T', 'T', 'P'};
    r.feed(junk.data(), junk.size());
    EXPECT_THROW(r.next(), Error);
    MessageReader big(1 << 10);
    auto m = encode_message(PortCommand{'D', ""}, {std::vector<std::uint8_t>(4096, 1)});
    big.feed(m.data(), m.size());
    EXPECT_THROW(big.next(), Error);
    MessageReader partial;
    partial.feed(m.data(), 20);
    EXPECT_FALSE(partial.next());  // incomplete: wait for more
    partial.feed(m.data() + 20, m.size() - 20);
    EXPECT_TRUE(partial.next());

    YarpImage img;
    img.width = 4;
    img.height = 2;
    img.pixels.assign(24, 7);
    auto enc = encode_image(img);
    EXPECT_EQ(decode_image(enc).pixels, img.pixels);
    auto bad_code = enc;
    std::memcpy(bad_code.data() + 20, "yuv", 4);
    EXPECT_THROW(decode_image(bad_code), Error);
    enc.pop_back();
    EXPECT_THROW(decode_image(enc), Error);  // sizes disagree
    const std::vector<std::uint8_t> absurd{0x00, 0x01, 0x00, 0x00, 0xff, 0xff, 0xff, 0x7f};  // a list of 2^31 items
    EXPECT_THROW(decode_bottle(absurd.data(), absurd.size(), WireVersion::Yarp4), Error);
    EXPECT_FALSE(parse_envelope("D x 12"));
    EXPECT_FALSE(parse_envelope("D 1 nan"));
    // Past what int64 nanoseconds hold (found by fuzz.yarp_protocol: the conversion overflowed).
    EXPECT_FALSE(parse_envelope("D 12 1751700000000"));
    EXPECT_FALSE(parse_envelope("D 12 1e300"));
    EXPECT_EQ(parse_envelope("D 12 9199999999.5")->time_ns, 9'199'999'999'500'000'000);
    EXPECT_EQ(parse_envelope("D 5 12.5")->time_ns, 12'500'000'000);
    const auto mixed = encode_bottle({Value{std::int32_t(3)}, Value{std::string("hi")}, Value{List{Value{1.5}}}}, WireVersion::Yarp4);
    const List back = decode_bottle(mixed.data(), mixed.size(), WireVersion::Yarp4);
    EXPECT_EQ(std::get<std::string>(back[1].v), "hi");
    EXPECT_EQ(*back[2].list()[0].number(), 1.5);
}

// ---- YARP 3.12.3: real bytes of a 3.x world (tests/data/yarp-captures/yarp3) -------------

// 3.x images carry the quantum in 16 bits with a "top is low" flag above it: 4.0's reading
// takes 65544 for the quantum, 3.x's the 8 it is. Encoding 3.x's way gives YARP's bytes.
TEST(Yarp3, ImagesDecodeWithTheirQuantumAndEncodeToTheCapturedBytes) {
    LOAD_CAPTURE3(c, "cam_left_tcp_reverse");
    MessageReader r;
    const auto msgs = read_all(c.server, 8, r);
    ASSERT_EQ(msgs.size(), 3u);
    for (const auto& m : msgs) {
        ASSERT_TRUE(m.envelope);
        const YarpImage img = decode_image(m.payload, 8192, WireVersion::Yarp3);
        EXPECT_EQ(img.width, 32);
        EXPECT_EQ(img.height, 24);
        EXPECT_EQ(img.quantum, 8);
        EXPECT_EQ(lit_rows(img).size(), 1u);  // the fake grabber's line
        EXPECT_EQ(encode_image(img, WireVersion::Yarp3), m.payload);
        try {
            decode_image(m.payload, 8192, WireVersion::Yarp4);
            ADD_FAILURE() << "a 3.x image read as 4.0";
        } catch (const Error& e) {
            EXPECT_NE(std::string(e.what()).find("row quantum 65544 is absurd"), std::string::npos) << e.what();
        }
    }
}

// 3.x state: doubles tagged 10; commands name the method alone ([poss], [dpos]); the
// control-mode RPC is [set] [icmd] [cmds] (...) and answers [ok]; stateExt:o tells the
// joints' modes before and after it.
TEST(Yarp3, StateCommandsRpcAndControlModesMatchTheCaptures) {
    {
        LOAD_CAPTURE3(c, "head_state_tcp_reverse");
        MessageReader r;
        const auto msgs = read_all(c.server, 8, r);
        ASSERT_EQ(msgs.size(), 3u);
        EXPECT_EQ(decode_joint_vector(msgs[0].payload, WireVersion::Yarp3), std::vector<double>(6, 0.0));
        ASSERT_TRUE(msgs[0].envelope && msgs[1].envelope);
        EXPECT_GE(msgs[1].envelope->time_ns, msgs[0].envelope->time_ns);
    }
    struct Cmd {
        const char* capture;
        const char* after;
        std::vector<double> values;
        bool direct;
    };
    for (const Cmd& k : {Cmd{"head_cmd_poss", "head_state_after_poss", {10, 20.5, 30.25, 40.125, 50.0625, 60.03125}, false},
                         Cmd{"head_cmd_dpos", "head_state_after_dpos", {1.5, 12.75, 33.0, 0.5, 89.875, 45.25}, true}}) {
        LOAD_CAPTURE3(c, k.capture);
        const auto header = encode_connection_header(Carrier::Tcp, "/panoview/capture");
        ASSERT_EQ(sub(c.client, 0, header.size()), header) << k.capture;
        const auto payload = k.direct ? encode_position_direct(k.values, WireVersion::Yarp3)
                                      : encode_position_move(k.values, WireVersion::Yarp3);
        EXPECT_EQ(sub(c.client, header.size(), c.client.size() - header.size()), encode_message(PortCommand{'D', ""}, {payload}))
            << k.capture;
        const List l = decode_bottle(payload.data(), payload.size(), WireVersion::Yarp3);
        ASSERT_EQ(l[0].list().size(), 1u);  // the method alone
        EXPECT_EQ(std::get<Vocab>(l[0].list()[0].v).code, vocab(k.direct ? "dpos" : "poss"));
        // The 3.x head took it: its state afterwards shows exactly those values.
        LOAD_CAPTURE3(s, k.after);
        MessageReader r;
        const auto msgs = read_all(s.server, 8, r);
        ASSERT_FALSE(msgs.empty());
        EXPECT_EQ(decode_joint_vector(msgs.back().payload, WireVersion::Yarp3), k.values) << k.after;
    }
    {
        LOAD_CAPTURE3(c, "head_rpc_set_icmd_cmds_posd");
        const auto header = encode_connection_header(Carrier::Tcp, "/panoview/capture");
        const auto msg = encode_message(PortCommand{'d', ""}, {encode_set_control_mode_all(vocab("posd"), 6, WireVersion::Yarp3)});
        EXPECT_EQ(c.client, cat(header, msg));
        std::size_t used = 0;
        const List reply = decode_bottle_prefix(c.server.data() + 8, c.server.size() - 8, WireVersion::Yarp3, used);
        EXPECT_TRUE(reply_is_ok(reply));
        EXPECT_EQ(sub(c.server, 8 + used, 8), encode_yarp_int(0));  // then the ack
    }
    for (const auto& [capture, mode] : {std::pair{"head_stateExt_tcp_reverse", "pos"}, std::pair{"head_stateExt_after_posd", "posd"}}) {
        LOAD_CAPTURE3(c, capture);
        MessageReader r;
        const auto msgs = read_all(c.server, 8, r);
        ASSERT_EQ(msgs.size(), 1u);
        const auto modes = decode_state_ext_control_modes(msgs[0].payload, WireVersion::Yarp3);
        ASSERT_TRUE(modes) << capture;
        EXPECT_EQ(*modes, std::vector<std::uint32_t>(6, vocab(mode))) << capture;
    }
    EXPECT_FALSE(reply_is_ok({Value{Vocab{vocab("fail")}}}));
    EXPECT_FALSE(reply_is_ok({}));
}

// YARP 4.0's stateExt:o (a JointStateData of 24 fields) tells the joints' control modes.
TEST(YarpControlBoard, StateExtTellsTheControlModes) {
    LOAD_CAPTURE(c, "head_stateExt_tcp_reverse");
    MessageReader r;
    const auto msgs = read_all(c.server, 8, r);
    ASSERT_EQ(msgs.size(), 1u);
    const auto modes = decode_state_ext_control_modes(msgs[0].payload, WireVersion::Yarp4);
    ASSERT_TRUE(modes);
    EXPECT_EQ(*modes, std::vector<std::uint32_t>(6, vocab("pos")));
    EXPECT_THROW(decode_state_ext_control_modes(encode_bottle({Value{1.0}}, WireVersion::Yarp4), WireVersion::Yarp4), Error);
}

// A real iCub's two cameras are separate devices: their envelopes carry their own times
// (recorded at once from two fakeFrameGrabbers of one YARP 4.0 world).
TEST(YarpImages, TwoCamerasCarryTheirOwnEnvelopeTimes) {
    LOAD_CAPTURE(l, "cam_left_unsynchronised");
    LOAD_CAPTURE(rt, "cam_right_unsynchronised");
    MessageReader a, b;
    const auto left = read_all(l.server, 8, a), right = read_all(rt.server, 8, b);
    ASSERT_EQ(left.size(), 3u);
    ASSERT_EQ(right.size(), 3u);
    int apart = 0;
    for (const auto& m : left) {
        std::int64_t nearest = INT64_MAX;
        for (const auto& n : right) nearest = std::min(nearest, std::abs(m.envelope->time_ns - n.envelope->time_ns));
        apart += nearest > 1'000'000;  // more than a millisecond from every right frame
    }
    EXPECT_EQ(apart, 3);
}
