// libFuzzer target for everything that parses bytes from the network: the message
// decoder, the frame-message decoder and the fragment reassembler (with its recovery blocks). Built with clang
// (-fsanitize=fuzzer,address,undefined) by tests/CMakeLists.txt; run for a bounded
// time on the committed seed corpus by the test suite (test fuzz.packet_decoder).
#include <cstddef>
#include <cstdint>

#include "panoview/net/protocol.hpp"
#include "panoview/net/reassembly.hpp"

using namespace panoview::net;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    static Reassembler reassembler;  // state across inputs, as on a live socket
    static panoview::TimeNs now = 0;
    now += 1'000'000;
    Header h;
    Message m;
    if (decode(data, size, h, m) == DecodeStatus::Ok) {
        std::optional<std::vector<std::uint8_t>> whole;
        if (auto* f = std::get_if<FrameFragment>(&m)) whole = reassembler.add(*f, now);
        if (auto* r = std::get_if<FrameRecovery>(&m)) whole = reassembler.add(*r, now);
        if (whole) {
            FrameMessage fm;
            decode_frame(whole->data(), whole->size(), fm);
        }
    }
    FrameMessage fm;
    decode_frame(data, size, fm);
    decode_header(data, size, h);
    return 0;
}
