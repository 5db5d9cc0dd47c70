// libFuzzer target for everything that parses bytes a YARP network sends: the message
// reader over a connection's byte stream (fed in pieces, as reads return them), the
// connection header words, bottles in both wire versions, images, joint vectors,
// envelopes and name-server replies. Each may refuse its input with yarp::Error (the
// documented failure); anything else that escapes, or any sanitizer report, is a bug.
// Built like fuzz_packet_decoder.cpp by tests/CMakeLists.txt, run for a bounded time on
// the committed seeds (tests/fuzz/yarp_corpus, written by panoview_make_fuzz_corpus).
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "panoview/yarp/protocol.hpp"

using namespace panoview::yarp;

namespace {
template <class F>
void refused_ok(F&& f) {
    try {
        f();
    } catch (const Error&) {
        // refused with a reason: what bad input should get
    }
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    if (size < 1) return 0;
    // The first byte steers: bits 0-2 the piece size the stream is fed in (1 << bits).
    const std::size_t piece = std::size_t(1) << (data[0] & 7);
    const std::uint8_t* p = data + 1;
    const std::size_t n = size - 1;
    const std::vector<std::uint8_t> bytes(p, p + n);
    const std::string text(reinterpret_cast<const char*>(p), n);

    refused_ok([&] {
        MessageReader reader(1u << 20);
        for (std::size_t i = 0; i < n; i += piece) {
            reader.feed(p + i, std::min(piece, n - i));
            while (auto m = reader.next()) {
                for (WireVersion v : {WireVersion::Yarp3, WireVersion::Yarp4}) {
                    refused_ok([&] { decode_bottle(m->payload.data(), m->payload.size(), v); });
                    refused_ok([&] { decode_joint_vector(m->payload, v); });
                    refused_ok([&] { decode_state_ext_control_modes(m->payload, v); });
                    refused_ok([&] { decode_image(m->payload, 1024, v); });
                }
                if (m->command.key == 0) refused_ok([&] { parse_envelope(m->command.text); });
            }
        }
    });
    if (n >= 8) {
        parse_carrier(p);
        parse_yarp_int(p);
    }
    for (WireVersion v : {WireVersion::Yarp3, WireVersion::Yarp4}) {
        refused_ok([&] { decode_bottle(p, n, v); });
        refused_ok([&] {
            std::size_t used = 0;
            decode_bottle_prefix(p, n, v, used);
            if (used > n) __builtin_trap();  // claims more than it was given
        });
        refused_ok([&] { decode_joint_vector(bytes, v); });
        refused_ok([&] { decode_state_ext_control_modes(bytes, v); });
        refused_ok([&] { reply_is_ok(decode_bottle(p, n, v)); });
        refused_ok([&] { decode_image(bytes, 1024, v); });
    }
    refused_ok([&] { parse_envelope(text); });
    refused_ok([&] { parse_ns_reply(text); });
    return 0;
}
