// Writes the YARP fuzzer's seed corpus (fuzz_yarp_protocol.cpp): a connection's byte stream
// with a camera image and a joint vector in envelope-carrying messages, bottles of every
// element type, images, control-mode requests and stateExt:o structs in both wire
// versions, and the texts. Each file's first byte is the
// fuzzer's steering byte (the piece size the stream is fed in). Run once; the output is
// committed under tests/fuzz/yarp_corpus/.
#include <cstdio>
#include <fstream>
#include <string>

#include "panoview/yarp/protocol.hpp"

using namespace panoview::yarp;

static void write(const std::string& dir, const std::string& name, std::uint8_t steer, const std::vector<std::uint8_t>& b) {
    std::ofstream out(dir + "/" + name, std::ios::binary);
    out.put(char(steer));
    out.write(reinterpret_cast<const char*>(b.data()), std::streamsize(b.size()));
}
static std::vector<std::uint8_t> bytes(const std::string& s) { return {s.begin(), s.end()}; }
static std::vector<std::uint8_t> cat(std::vector<std::uint8_t> a, const std::vector<std::uint8_t>& b) {
    a.insert(a.end(), b.begin(), b.end());
    return a;
}

int main(int argc, char** argv) {
    if (argc != 2) return 2;
    const std::string dir = argv[1];
    YarpImage img;
    img.width = 4;
    img.height = 2;
    img.pixels.assign(4 * 2 * 3, 77);
    const Envelope env{12, 1700000000.25, 1700000000250000000};
    const std::vector<double> joints{-10.5, 3.25, 0, 1, 2, 3};
    for (WireVersion v : {WireVersion::Yarp3, WireVersion::Yarp4}) {
        const std::string tag = v == WireVersion::Yarp4 ? "yarp4" : "yarp3";
        const std::vector<std::uint8_t> stream =
            cat(cat(encode_connection_header(Carrier::Tcp, "/icub/cam/left"), encode_data_message(encode_image(img), &env)),
                cat(encode_yarp_int(0), encode_data_message(encode_position_direct(joints, v), nullptr)));
        write(dir, "stream_" + tag + ".bin", 7, stream);
        write(dir, "stream_" + tag + "_bytewise.bin", 0, stream);
        const List mixed{Value{std::int32_t(-3)}, Value{std::int64_t(1) << 40}, Value{2.5}, Value{Float32{0.5f}},
                         Value{Vocab{vocab("ipod")}}, Value{std::string("name")}, Value{Blob{{1, 2, 3}}},
                         Value{List{Value{1.0}, Value{2.0}}}};
        write(dir, "bottle_mixed_" + tag + ".bin", 3, encode_bottle(mixed, v));
        write(dir, "bottle_joints_" + tag + ".bin", 3, encode_position_move(joints, v));
        write(dir, "control_mode_" + tag + ".bin", 3, encode_set_control_mode_all(vocab("posd"), 6, v));
        write(dir, "image_" + tag + ".bin", 3, encode_image(img, v));
        // stateExt:o's JointStateData: 22 fields, the 19th the control modes, the 20th a bool.
        List state_ext(22, Value{List{Value{0.0}, Value{0.0}}});
        state_ext[18] = Value{List{Value{std::int32_t(vocab("pos"))}, Value{std::int32_t(vocab("posd"))}}};
        state_ext[19] = Value{Vocab{vocab("ok")}};
        write(dir, "state_ext_" + tag + ".bin", 3, encode_bottle(state_ext, v));
    }
    write(dir, "image.bin", 3, encode_image(img));
    write(dir, "envelope.txt", 3, bytes("D 12 1700000000.25"));
    write(dir, "ns_reply.txt", 3,
          bytes("registration name /icub/cam/left ip 10.0.0.2 port 10002 type tcp\n*** end of message\n"));
    std::printf("wrote the YARP seed corpus to %s\n", dir.c_str());
    return 0;
}
