#pragma once
// The real YARP byte captures in tests/data/yarp-captures/yarp4 (YARP 4.0) and yarp3
// (YARP 3.12), copied into the repository so that every clone runs them: NAME.bin is one TCP
// connection, both directions concatenated; NAME.txt's RANGE lines say which bytes went
// which way. Split here into the client's and the server's streams, in order.
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

namespace panoview::test {

struct Capture {
    std::vector<std::uint8_t> client, server;  ///< client->server and server->client bytes
    std::vector<std::pair<bool, std::vector<std::uint8_t>>> chunks;  ///< (from client?, bytes) in order
    bool loaded = false;
};

inline std::filesystem::path capture_dir(const std::string& version = "yarp4") {
    return std::filesystem::path(PANOVIEW_TEST_DATA_DIR) / "yarp-captures" / version;
}

/// Empty (loaded false) only when the file is not there: callers fail on that.
inline Capture load_capture(const std::string& name, const std::string& version = "yarp4") {
    Capture c;
    const auto dir = capture_dir(version);
    std::ifstream bin(dir / (name + ".bin"), std::ios::binary), txt(dir / (name + ".txt"));
    if (!bin || !txt) return c;
    const std::vector<std::uint8_t> all{std::istreambuf_iterator<char>(bin), std::istreambuf_iterator<char>()};
    for (std::string line; std::getline(txt, line);) {
        if (line.rfind("RANGE", 0) != 0) continue;
        std::istringstream w(line);
        std::string tag, dirn;
        std::size_t off = 0, len = 0;
        w >> tag >> off >> len >> dirn;
        if (off + len > all.size()) continue;
        std::vector<std::uint8_t> b(all.begin() + std::ptrdiff_t(off), all.begin() + std::ptrdiff_t(off + len));
        const bool from_client = dirn.rfind("client->server", 0) == 0;
        (from_client ? c.client : c.server).insert((from_client ? c.client : c.server).end(), b.begin(), b.end());
        c.chunks.emplace_back(from_client, std::move(b));
    }
    c.loaded = !c.chunks.empty();
    return c;
}

}  // namespace panoview::test
