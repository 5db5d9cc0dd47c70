// Writes the fuzzer's seed corpus: one valid encoding of every message type (and a few
// frame messages). Run once; the output is committed under tests/fuzz/corpus/.
#include <cstdio>
#include <fstream>
#include <string>

#include "panoview/net/protocol.hpp"
#include "panoview/net/reassembly.hpp"

using namespace panoview;
using namespace panoview::net;

static void write(const std::string& dir, const std::string& name, const std::vector<std::uint8_t>& b) {
    std::ofstream(dir + "/" + name, std::ios::binary).write(reinterpret_cast<const char*>(b.data()), std::streamsize(b.size()));
}

int main(int argc, char** argv) {
    if (argc != 2) return 2;
    const std::string dir = argv[1];
    std::vector<std::uint8_t> b;
    Header h;
    h.session = 7;
    h.seq = 3;
    encode(h, Hello{5000, "operator"}, b);
    write(dir, "hello.bin", b);
    RobotDescription d;
    d.udp_port = 7800;
    d.robot_name = "icub";
    d.limits = HeadLimits::icub();
    for (auto& c : d.cameras) c.intrinsics = CameraIntrinsics::ideal(640, 480, 60);
    encode(h, d, b);
    write(dir, "description.bin", b);
    encode(h, Control{ControlCommand::WarmUp}, b);
    write(dir, "control.bin", b);
    encode(h, HeadState{1000, {1, 2, 3}}, b);
    write(dir, "head_state.bin", b);
    encode(h, HeadCommand{1000, {-10, 5, 0}}, b);
    write(dir, "head_command.bin", b);
    encode(h, ClockPing{123}, b);
    write(dir, "ping.bin", b);
    encode(h, ClockPong{1, 2, 3}, b);
    write(dir, "pong.bin", b);
    encode(h, CommandEcho{1000, 2000, 2500}, b);
    write(dir, "command_echo.bin", b);
    encode(h, ReceiverReport{150'000, 100'000'000, 12'000'000, 5'000'000'000, 160, 12}, b);
    write(dir, "receiver_report.bin", b);
    FrameMessage f;
    f.send_time_ns = 5;
    for (int e = 0; e < 2; ++e) {
        EncodedEye eye;
        eye.stamp = {Eye(e), 1, 100, {1, 2, 3}};
        eye.width = 4;
        eye.height = 2;
        eye.encoding = ImageEncoding::RawBgr;
        eye.data.assign(24, std::uint8_t(e));
        f.eyes.push_back(eye);
    }
    std::vector<std::uint8_t> frame;
    encode_frame(f, frame);
    write(dir, "frame_message.bin", frame);
    std::vector<std::vector<std::uint8_t>> dg;
    fragment_frame(frame, 9, h, dg);
    write(dir, "frame_fragment.bin", dg[0]);
    frame.resize(3000, 0);
    fragment_frame(frame, 10, h, dg);
    for (std::size_t i = 0; i < dg.size(); ++i) write(dir, "fragment_" + std::to_string(i) + ".bin", dg[i]);
    // The same frame with forward error correction: its three fragments, then recovery blocks.
    fragment_frame(frame, 11, h, dg, 0.5);
    for (std::size_t i = 3; i < dg.size(); ++i) write(dir, "recovery_" + std::to_string(i - 3) + ".bin", dg[i]);
    std::printf("wrote the seed corpus to %s\n", dir.c_str());
    return 0;
}
