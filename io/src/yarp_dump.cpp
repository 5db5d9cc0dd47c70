#include "panoview/io/yarp_dump.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>

#include "panoview/core/error.hpp"

namespace panoview::io {

namespace fs = std::filesystem;

namespace {

bool to_double(const std::string& s, double& v) {
    auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
    return ec == std::errc() && p == s.data() + s.size() && std::isfinite(v);
}

// "1797050119.842420" -> ns without going through a double (which keeps ~16 digits; an
// epoch time in ns has 19).
bool to_ns(const std::string& s, std::int64_t& ns) {
    const auto dot = s.find('.');
    std::int64_t whole = 0;
    const std::string w = s.substr(0, dot);
    auto [p, ec] = std::from_chars(w.data(), w.data() + w.size(), whole);
    if (ec != std::errc() || p != w.data() + w.size() || whole < 0 || whole > 9'000'000'000LL) return false;
    std::int64_t frac = 0;
    if (dot != std::string::npos) {
        std::string f = s.substr(dot + 1);
        if (f.empty() || f.find_first_not_of("0123456789") != std::string::npos) return false;
        f = (f + "000000000").substr(0, 9);
        frac = std::stoll(f);
    }
    ns = whole * 1'000'000'000LL + frac;
    return true;
}

}  // namespace

DumpLog read_yarp_dump(const fs::path& dir) {
    DumpLog d;
    d.dir = dir;
    const fs::path data = dir / "data.log", info = dir / "info.log";
    bool two_stamps = false;  // "Stamp: tx+rx;": a second time follows the first
    std::ifstream in(data);
    if (!in) throw Error("yarp dump " + dir.string(), "cannot open data.log");
    {
        std::ifstream i(info);
        std::string first, second;
        if (i && std::getline(i, first)) d.images = first.find("Image") != std::string::npos;
        if (i && std::getline(i, second)) two_stamps = second.find("tx+rx") != std::string::npos;
    }
    std::string raw;
    int n = 0;
    while (std::getline(in, raw)) {
        ++n;
        if (!raw.empty() && raw.back() == '\r') raw.pop_back();
        if (raw.find_first_not_of(" \t") == std::string::npos) continue;
        const std::string where = data.string() + ":" + std::to_string(n);
        std::istringstream ss(raw);
        std::vector<std::string> tok;
        for (std::string t; ss >> t;) tok.push_back(t);
        DumpEntry e;
        e.line = n;
        double seq = 0;
        if (tok.size() < (two_stamps ? 4u : 3u) || !to_double(tok[0], seq) || seq < 0 || seq != std::floor(seq) || !to_double(tok[1], e.time_s) ||
            !to_ns(tok[1], e.time_ns)) {
            d.problems.push_back(where + ": malformed (expected '<seq> <time> <data>'): " + raw.substr(0, 80));
            ++d.malformed;
            continue;
        }
        e.seq = std::uint64_t(seq);
        std::size_t first_payload = two_stamps ? 3 : 2;
        if (d.images) {
            // "<file> [<code>]", possibly after a second time stamp.
            if (double t2 = 0; tok.size() >= 4 && to_double(tok[2], t2)) first_payload = 3;
            if (first_payload >= tok.size()) {
                d.problems.push_back(where + ": malformed image line: " + raw.substr(0, 80));
                ++d.malformed;
                continue;
            }
            const std::string& file = tok[first_payload];
            e.image = dir / file;
            if (first_payload + 1 < tok.size()) {
                std::string code = tok[first_payload + 1];
                if (code.size() >= 2 && code.front() == '[' && code.back() == ']') code = code.substr(1, code.size() - 2);
                e.pixel_code = code;
            }
            std::error_code ec;
            if (!fs::is_regular_file(e.image, ec)) {
                d.problems.push_back(where + ": image " + e.image.string() + " is missing");
                ++d.missing;
                continue;
            }
        } else {
            bool ok = true;
            for (std::size_t i = first_payload; i < tok.size(); ++i) {
                double v = 0;
                if (!to_double(tok[i], v)) {
                    ok = false;
                    break;
                }
                e.values.push_back(v);
            }
            if (!ok) {
                d.problems.push_back(where + ": malformed bottle (not all numbers): " + raw.substr(0, 80));
                ++d.malformed;
                continue;
            }
        }
        if (!d.entries.empty()) {
            const DumpEntry& p = d.entries.back();
            if (e.seq == p.seq || e.time_ns == p.time_ns) {
                d.problems.push_back(where + ": duplicated stamp (seq " + std::to_string(e.seq) + ", time " +
                                     std::to_string(e.time_s) + ") of line " + std::to_string(p.line) + ": dropped");
                ++d.duplicates;
                continue;
            }
            if (e.time_ns < p.time_ns) {
                d.problems.push_back(where + ": time goes backwards from line " + std::to_string(p.line) + ": dropped");
                ++d.malformed;
                continue;
            }
            if (e.seq > p.seq + 1) {
                d.problems.push_back(where + ": gap: " + std::to_string(e.seq - p.seq - 1) +
                                     " messages missing after seq " + std::to_string(p.seq));
                ++d.gaps;
            }
        }
        d.entries.push_back(std::move(e));
    }
    return d;
}

}  // namespace panoview::io
