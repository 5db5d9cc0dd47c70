#include "panoview/yarp/protocol.hpp"

// GCC 12 reports std::variant members of moved-from Values as maybe-uninitialized (a
// false positive of its inliner on variants; the values are always constructed).
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>

namespace panoview::yarp {

const char* wire_version_name(WireVersion v) { return v == WireVersion::Yarp4 ? "YARP 4.x (FLOAT64 = 20)" : "YARP 3.x (FLOAT64 = 10)"; }

std::string vocab_text(std::uint32_t v) {
    std::string s;
    for (int i = 0; i < 4; ++i) {
        const char c = char((v >> (8 * i)) & 0xFF);
        if (!c) break;
        s += c;
    }
    return s;
}

std::optional<double> Value::number() const {
    if (auto* x = std::get_if<std::int32_t>(&v)) return double(*x);
    if (auto* x = std::get_if<std::int64_t>(&v)) return double(*x);
    if (auto* x = std::get_if<double>(&v)) return *x;
    if (auto* x = std::get_if<Float32>(&v)) return double(x->v);
    return std::nullopt;
}

// ---- Little-endian bytes --------------------------------------------------------------

namespace {

struct Out {
    std::vector<std::uint8_t>& b;
    void i32(std::int32_t v) {
        for (int i = 0; i < 4; ++i) b.push_back(std::uint8_t(std::uint32_t(v) >> (8 * i)));
    }
    void u32(std::uint32_t v) { i32(std::int32_t(v)); }
    void i64(std::int64_t v) {
        for (int i = 0; i < 8; ++i) b.push_back(std::uint8_t(std::uint64_t(v) >> (8 * i)));
    }
    void f64(double d) {
        std::uint64_t u;
        std::memcpy(&u, &d, 8);
        i64(std::int64_t(u));
    }
    void f32(float f) {
        std::uint32_t u;
        std::memcpy(&u, &f, 4);
        u32(u);
    }
    void bytes(const void* p, std::size_t n) {
        const auto* c = static_cast<const std::uint8_t*>(p);
        b.insert(b.end(), c, c + n);
    }
};

struct In {
    const std::uint8_t* p;
    std::size_t n, i = 0;
    const char* where;
    void need(std::size_t k) const {
        if (n - i < k) throw Error(where, "truncated (needs " + std::to_string(k) + " more bytes at offset " + std::to_string(i) + ")");
    }
    std::int32_t i32() {
        need(4);
        std::uint32_t v = 0;
        for (int k = 0; k < 4; ++k) v |= std::uint32_t(p[i + k]) << (8 * k);
        i += 4;
        return std::int32_t(v);
    }
    std::int64_t i64() {
        need(8);
        std::uint64_t v = 0;
        for (int k = 0; k < 8; ++k) v |= std::uint64_t(p[i + k]) << (8 * k);
        i += 8;
        return std::int64_t(v);
    }
    double f64() {
        const std::uint64_t u = std::uint64_t(i64());
        double d;
        std::memcpy(&d, &u, 8);
        return d;
    }
    float f32() {
        const std::uint32_t u = std::uint32_t(i32());
        float f;
        std::memcpy(&f, &u, 4);
        return f;
    }
};

constexpr std::size_t kMaxItems = 1u << 24;

// The tag of a primitive value (0 for a list: lists are never a specialisation).
std::int32_t tag_of(const Value& x, WireVersion ver) {
    switch (x.v.index()) {
        case 0: return tag::kInt32;
        case 1: return tag::kInt64;
        case 2: return tag::float64(ver);
        case 3: return tag::float32(ver);
        case 4: return tag::kVocab32;
        case 5: return tag::kString;
        case 6: return tag::kBlob;
        default: return 0;
    }
}

void put_list(Out& o, const List& items, WireVersion ver, bool nul_strings, bool with_outer_tag);

void put_value(Out& o, const Value& x, WireVersion ver, bool nul_strings) {
    switch (x.v.index()) {
        case 0: o.i32(std::get<0>(x.v)); break;
        case 1: o.i64(std::get<1>(x.v)); break;
        case 2: o.f64(std::get<2>(x.v)); break;
        case 3: o.f32(std::get<3>(x.v).v); break;
        case 4: o.u32(std::get<4>(x.v).code); break;
        case 5: {
            const std::string& s = std::get<5>(x.v);
            o.i32(std::int32_t(s.size() + (nul_strings ? 1 : 0)));
            o.bytes(s.data(), s.size());
            if (nul_strings) o.b.push_back(0);
            break;
        }
        case 6: {
            const auto& b = std::get<6>(x.v).bytes;
            o.i32(std::int32_t(b.size()));
            o.bytes(b.data(), b.size());
            break;
        }
        default: put_list(o, std::get<7>(x.v), ver, nul_strings, true); break;
    }
}

// A list: its tag (LIST + the common primitive tag, if any), count, elements.
void put_list(Out& o, const List& items, WireVersion ver, bool nul_strings, bool with_outer_tag) {
    std::int32_t common = items.empty() ? 0 : tag_of(items[0], ver);
    for (const auto& x : items)
        if (tag_of(x, ver) != common) common = 0;
    if (with_outer_tag) o.i32(tag::kList + common);
    o.i32(std::int32_t(items.size()));
    for (const auto& x : items) {
        if (!common) {
            // A nested list's tag is its own LIST+subcode, written by put_list itself.
            if (!x.is_list()) o.i32(tag_of(x, ver));
        }
        put_value(o, x, ver, nul_strings);
    }
}

Value get_value(In& in, std::int32_t t, WireVersion ver, int depth);

List get_list_body(In& in, std::int32_t sub, WireVersion ver, int depth) {
    if (depth > 32) throw Error(in.where, "bottle nested too deeply");
    const std::int32_t count = in.i32();
    if (count < 0 || std::size_t(count) > kMaxItems || std::size_t(count) > in.n - in.i + 1)
        throw Error(in.where, "list count " + std::to_string(count) + " is absurd for " + std::to_string(in.n - in.i) + " bytes");
    List out;
    out.reserve(std::size_t(count));
    for (std::int32_t k = 0; k < count; ++k) out.push_back(get_value(in, sub ? sub : in.i32(), ver, depth + 1));
    return out;
}

Value get_value(In& in, std::int32_t t, WireVersion ver, int depth) {
    if (t & tag::kList) return Value{get_list_body(in, t & ~tag::kList, ver, depth)};
    if (t == tag::kInt32) return Value{in.i32()};
    if (t == tag::kInt64 || t == tag::kVocab64) return Value{in.i64()};
    if (t == tag::float64(ver)) return Value{in.f64()};
    if (t == tag::float32(ver)) return Value{Float32{in.f32()}};
    if (t == tag::kVocab32) return Value{Vocab{std::uint32_t(in.i32())}};
    if (t == tag::kInt8) {
        in.need(1);
        return Value{std::int32_t(std::int8_t(in.p[in.i++]))};
    }
    if (t == tag::kInt16) {
        in.need(2);
        const std::int16_t v = std::int16_t(in.p[in.i] | (in.p[in.i + 1] << 8));
        in.i += 2;
        return Value{std::int32_t(v)};
    }
    if (t == tag::kString || t == tag::kBlob) {
        const std::int32_t len = in.i32();
        if (len < 0) throw Error(in.where, "negative string length");
        in.need(std::size_t(len));
        if (t == tag::kBlob) {
            Blob b;
            b.bytes.assign(in.p + in.i, in.p + in.i + len);
            in.i += std::size_t(len);
            return Value{b};
        }
        std::string s(reinterpret_cast<const char*>(in.p + in.i), std::size_t(len));
        in.i += std::size_t(len);
        if (!s.empty() && s.back() == '\0') s.pop_back();  // bottles count the NUL, Thrift does not
        return Value{s};
    }
    const char* hint = (t == 10 || t == 20 || t == 128) ? " (a float tag of the other YARP version? check the wire version)" : "";
    throw Error(in.where, "unknown bottle tag " + std::to_string(t) + hint);
}

}  // namespace

std::vector<std::uint8_t> encode_bottle(const List& items, WireVersion v) {
    std::vector<std::uint8_t> b;
    Out o{b};
    put_list(o, items, v, true, true);
    return b;
}

List decode_bottle_prefix(const std::uint8_t* p, std::size_t n, WireVersion v, std::size_t& used) {
    In in{p, n, 0, "yarp bottle"};
    const std::int32_t t = in.i32();
    if (!(t & tag::kList)) throw Error("yarp bottle", "does not start with a list tag (" + std::to_string(t) + ")");
    List l = get_list_body(in, t & ~tag::kList, v, 0);
    used = in.i;
    return l;
}

List decode_bottle(const std::uint8_t* p, std::size_t n, WireVersion v) {
    std::size_t used = 0;
    List l = decode_bottle_prefix(p, n, v, used);
    if (used != n) throw Error("yarp bottle", std::to_string(n - used) + " bytes after its end");
    return l;
}

// ---- Carriers and messages --------------------------------------------------------

std::vector<std::uint8_t> encode_yarp_int(std::int32_t value) {
    std::vector<std::uint8_t> b{'Y', 'A'};
    Out{b}.i32(value);
    b.push_back('R');
    b.push_back('P');
    return b;
}

std::optional<std::int32_t> parse_yarp_int(const std::uint8_t* p) {
    if (p[0] != 'Y' || p[1] != 'A' || p[6] != 'R' || p[7] != 'P') return std::nullopt;
    return std::int32_t(std::uint32_t(p[2]) | std::uint32_t(p[3]) << 8 | std::uint32_t(p[4]) << 16 | std::uint32_t(p[5]) << 24);
}

std::vector<std::uint8_t> encode_connection_header(Carrier c, const std::string& sender) {
    std::vector<std::uint8_t> b = encode_yarp_int(7777 + (c == Carrier::Tcp ? 131 : 3));
    Out o{b};
    o.i32(std::int32_t(sender.size() + 1));
    o.bytes(sender.data(), sender.size());
    b.push_back(0);
    return b;
}

std::optional<Carrier> parse_carrier(const std::uint8_t* p) {
    const auto v = parse_yarp_int(p);
    if (!v) return std::nullopt;
    if (*v == 7777 + 131) return Carrier::Tcp;
    if (*v == 7777 + 3) return Carrier::FastTcp;
    return std::nullopt;
}

std::vector<std::uint8_t> encode_message(const PortCommand& cmd, const std::vector<std::vector<std::uint8_t>>& blocks) {
    std::vector<std::uint8_t> block0;
    Out c{block0};
    const std::size_t text_len = cmd.key == 0 ? cmd.text.size() + 1 : 0;
    c.i32(std::int32_t(text_len));
    block0.push_back('~');
    block0.push_back(std::uint8_t(cmd.key));
    block0.push_back(0);
    block0.push_back(1);
    if (cmd.key == 0) {
        c.bytes(cmd.text.data(), cmd.text.size());
        block0.push_back(0);
    }
    std::vector<std::uint8_t> b = encode_yarp_int(10);
    Out o{b};
    b.push_back(std::uint8_t(1 + blocks.size()));
    b.push_back(1);
    for (int i = 0; i < 8; ++i) b.push_back(0xFF);
    o.i32(std::int32_t(block0.size()));
    for (const auto& x : blocks) o.i32(std::int32_t(x.size()));
    o.i32(0);  // reply length, unused
    b.insert(b.end(), block0.begin(), block0.end());
    for (const auto& x : blocks) b.insert(b.end(), x.begin(), x.end());
    return b;
}

std::vector<std::uint8_t> encode_data_message(const std::vector<std::uint8_t>& payload, const Envelope* env) {
    PortCommand cmd;
    if (env) {
        char t[64];
        std::snprintf(t, sizeof t, "D %lld %.15g", static_cast<long long>(env->seq), env->time_s);
        cmd.key = 0;
        cmd.text = t;
    }
    return encode_message(cmd, {payload});
}

std::optional<Envelope> parse_envelope(const std::string& text) {
    std::istringstream ss(text);
    std::string first, seq, time;
    ss >> first;
    if (first == "D" || first == "d") {
        if (!(ss >> seq >> time)) return std::nullopt;
    } else {
        seq = first;
        if (!(ss >> time)) return std::nullopt;
    }
    Envelope e;
    auto [p, ec] = std::from_chars(seq.data(), seq.data() + seq.size(), e.seq);
    if (ec != std::errc() || p != seq.data() + seq.size()) return std::nullopt;
    auto [q, ec2] = std::from_chars(time.data(), time.data() + time.size(), e.time_s);
    // Beyond int64 nanoseconds (the year 2262) a time is garbage, not a clock reading.
    if (ec2 != std::errc() || q != time.data() + time.size() || !std::isfinite(e.time_s) || e.time_s < 0 ||
        e.time_s >= 9.2e9)
        return std::nullopt;
    // Exact nanoseconds from the digits (a double loses the last microseconds of an epoch).
    const auto dot = time.find('.');
    std::int64_t whole = 0, frac = 0;
    const std::string w = time.substr(0, dot);
    auto [r, ec3] = std::from_chars(w.data(), w.data() + w.size(), whole);
    if (ec3 != std::errc() || r != w.data() + w.size()) {
        e.time_ns = std::int64_t(std::llround(e.time_s * 1e9));
        return e;
    }
    if (dot != std::string::npos) {
        std::string f = time.substr(dot + 1);
        if (f.find_first_not_of("0123456789") == std::string::npos && !f.empty()) frac = std::stoll((f + "000000000").substr(0, 9));
    }
    e.time_ns = whole * 1'000'000'000LL + frac;
    return e;
}

void MessageReader::feed(const std::uint8_t* p, std::size_t n) {
    if (pos_ > 0 && pos_ == buf_.size()) {
        buf_.clear();
        pos_ = 0;
    } else if (pos_ > (1u << 20)) {
        buf_.erase(buf_.begin(), buf_.begin() + std::ptrdiff_t(pos_));
        pos_ = 0;
    }
    buf_.insert(buf_.end(), p, p + n);
}

std::optional<Message> MessageReader::next() {
    while (true) {
        const std::size_t avail = buf_.size() - pos_;
        if (avail < 8) return std::nullopt;
        const std::uint8_t* p = buf_.data() + pos_;
        const auto word = parse_yarp_int(p);
        if (!word) throw Error("yarp message", "stream out of step (no 'YA..RP' where a message should start)");
        if (*word != 10) {
            // An ack ('Y' 'A' 0 'R' 'P') or another word with that many extra bytes.
            if (*word < 0 || std::size_t(*word) > max_) throw Error("yarp message", "absurd word " + std::to_string(*word));
            if (avail < 8 + std::size_t(*word)) return std::nullopt;
            pos_ += 8 + std::size_t(*word);
            ++acks_;
            continue;
        }
        if (avail < 18) return std::nullopt;
        const std::size_t blocks = p[8], replies = p[9];
        if (blocks == 0) throw Error("yarp message", "no blocks");
        const std::size_t head = 18 + 4 * (blocks + replies);
        if (avail < head) return std::nullopt;
        In in{p + 18, 4 * (blocks + replies), 0, "yarp message"};
        std::size_t total = 0;
        for (std::size_t k = 0; k < blocks + replies; ++k) {
            const std::int32_t len = in.i32();
            if (len < 0 || std::size_t(len) > max_) throw Error("yarp message", "block length " + std::to_string(len) + " is absurd");
            if (k < blocks) total += std::size_t(len);
        }
        if (total > max_) throw Error("yarp message", "message of " + std::to_string(total) + " bytes is larger than allowed");
        if (avail < head + total) return std::nullopt;
        const std::uint8_t* body = p + head;
        if (total < 8 || body[4] != '~') throw Error("yarp message", "first block is not a port command");
        In c{body, total, 0, "yarp port command"};
        const std::int32_t text_len = c.i32();
        if (text_len < 0 || std::size_t(text_len) + 8 > total) throw Error("yarp port command", "text length out of range");
        Message m;
        m.command.key = char(body[5]);
        if (m.command.key == 0 && text_len > 0) {
            m.command.text.assign(reinterpret_cast<const char*>(body + 8), std::size_t(text_len));
            while (!m.command.text.empty() && m.command.text.back() == '\0') m.command.text.pop_back();
            m.envelope = parse_envelope(m.command.text);
        }
        m.payload.assign(body + 8 + text_len, body + total);
        pos_ += head + total;
        return m;
    }
}

// ---- Images -------------------------------------------------------------------------

namespace {
int depth_of(std::uint32_t code) {
    if (code == kPixelRgb || code == kPixelBgr) return 3;
    if (code == kPixelMono) return 1;
    if (code == kPixelRgba) return 4;
    return 0;
}
}  // namespace

YarpImage decode_image(const std::vector<std::uint8_t>& payload, std::size_t max_side, WireVersion v) {
    const char* where = "yarp image";
    if (payload.size() < 60) throw Error(where, "payload of " + std::to_string(payload.size()) + " bytes is shorter than the 60-byte header");
    In in{payload.data(), 60, 0, where};
    std::int32_t h[15];
    for (auto& x : h) x = in.i32();
    if (h[0] != tag::kList || h[1] != 4 || h[2] != tag::kVocab32 || std::uint32_t(h[3]) != vocab("mat") ||
        h[4] != tag::kVocab32 || h[6] != tag::kList + tag::kInt32 || h[7] != 5 || h[13] != tag::kBlob)
        throw Error(where, "header is not (mat CODE (depth size quantum w h) blob)");
    YarpImage img;
    img.pixel_code = std::uint32_t(h[5]);
    img.depth = h[8];
    // 3.x: the low 16 bits are the quantum, the high ones the "top is low" flag.
    img.quantum = v == WireVersion::Yarp3 ? (h[10] & 0xFFFF) : h[10];
    img.width = h[11];
    img.height = h[12];
    const std::int32_t size = h[9], blob = h[14];
    const int want_depth = depth_of(img.pixel_code);
    if (!want_depth)
        throw Error(where, "pixel code [" + vocab_text(img.pixel_code) + "] is not one panoview reads (rgb, bgr, rgba, mono)");
    if (img.depth != want_depth) throw Error(where, "depth " + std::to_string(img.depth) + " does not match [" + vocab_text(img.pixel_code) + "]");
    if (img.width <= 0 || img.height <= 0 || std::size_t(img.width) > max_side || std::size_t(img.height) > max_side)
        throw Error(where, "size " + std::to_string(img.width) + "x" + std::to_string(img.height) + " is out of range");
    if (img.quantum <= 0 || img.quantum > 64) throw Error(where, "row quantum " + std::to_string(img.quantum) + " is absurd");
    const std::size_t row = std::size_t(img.width) * std::size_t(img.depth);
    const std::size_t padded = (row + std::size_t(img.quantum) - 1) / std::size_t(img.quantum) * std::size_t(img.quantum);
    if (size < 0 || std::size_t(size) != padded * std::size_t(img.height) || blob != size ||
        payload.size() - 60 != std::size_t(size))
        throw Error(where, "sizes disagree: header says " + std::to_string(size) + " bytes (blob " + std::to_string(blob) +
                               "), " + std::to_string(payload.size() - 60) + " arrived, " +
                               std::to_string(padded * std::size_t(img.height)) + " expected");
    img.pixels.resize(row * std::size_t(img.height));
    for (int y = 0; y < img.height; ++y) std::memcpy(img.pixels.data() + row * std::size_t(y), payload.data() + 60 + padded * std::size_t(y), row);
    return img;
}

std::vector<std::uint8_t> encode_image(const YarpImage& img, WireVersion v) {
    const std::size_t row = std::size_t(img.width) * std::size_t(img.depth);
    const std::size_t padded = (row + std::size_t(img.quantum) - 1) / std::size_t(img.quantum) * std::size_t(img.quantum);
    const std::int32_t size = std::int32_t(padded * std::size_t(img.height));
    std::vector<std::uint8_t> b;
    Out o{b};
    for (std::int32_t v : {tag::kList, 4, tag::kVocab32, std::int32_t(vocab("mat")), tag::kVocab32,
                           std::int32_t(img.pixel_code), tag::kList + tag::kInt32, 5, img.depth, size,
                           v == WireVersion::Yarp3 ? (1 << 16) | img.quantum : img.quantum,
                           img.width, img.height, tag::kBlob, size})
        o.i32(v);
    for (int y = 0; y < img.height; ++y) {
        o.bytes(img.pixels.data() + row * std::size_t(y), row);
        b.insert(b.end(), padded - row, 0);
    }
    return b;
}

// ---- Name server ----------------------------------------------------------------------

std::string ns_query_text(const std::string& port) { return "NAME_SERVER query " + port + "\n"; }
std::string ns_register_text(const std::string& port, const std::string& host, int tcp_port) {
    return "NAME_SERVER register " + port + " tcp " + host + " " + std::to_string(tcp_port) + "\n";
}
std::string ns_unregister_text(const std::string& port) { return "NAME_SERVER unregister " + port + "\n"; }

std::optional<Contact> parse_ns_reply(const std::string& reply) {
    if (reply.find("*** end of message") == std::string::npos)
        throw Error("yarp name server", "reply is not a name server's (no '*** end of message'): " + reply.substr(0, 60));
    std::istringstream lines(reply);
    for (std::string line; std::getline(lines, line);) {
        if (!line.empty() && line.back() == '\r') line.pop_back();
        if (line.rfind("registration ", 0) != 0) continue;
        std::istringstream w(line);
        std::string key, value;
        Contact c;
        w >> key;  // "registration"
        while (w >> key >> value) {
            if (key == "name") c.name = value;
            else if (key == "ip") c.host = value;
            else if (key == "port") c.port = std::atoi(value.c_str());
            else if (key == "type") c.carrier = value;
        }
        if (c.name.empty() || c.host.empty() || c.port <= 0 || c.port > 65535)
            throw Error("yarp name server", "malformed registration line: " + line);
        return c;
    }
    return std::nullopt;
}

std::optional<Contact> read_yarp_conf() {
    std::vector<std::string> paths;
    if (const char* h = std::getenv("YARP_CONFIG_HOME")) paths.push_back(std::string(h) + "/yarp.conf");
    if (const char* x = std::getenv("XDG_CONFIG_HOME")) paths.push_back(std::string(x) + "/yarp/yarp.conf");
    if (const char* home = std::getenv("HOME")) paths.push_back(std::string(home) + "/.config/yarp/yarp.conf");
    for (const auto& p : paths) {
        std::ifstream in(p);
        Contact c;
        if (in >> c.host >> c.port && c.port > 0 && c.port <= 65535) {
            c.name = "/root";
            return c;
        }
    }
    return std::nullopt;
}

// ---- Control board ------------------------------------------------------------------

namespace {
// YARP 4.0's command head names the interface and the method ([ipod] [dpos]); YARP 3.x's
// control board reads the method alone ([dpos]) and refuses the 4.0 form ("Unrecognized
// message while receiving on command port (ipod)", seen against a real 3.12).
std::vector<std::uint8_t> command_bottle(const char* a, const char* b, const std::vector<double>& j, WireVersion v) {
    List values;
    for (double x : j) values.push_back(Value{x});
    List head{Value{Vocab{vocab(b)}}};
    if (v == WireVersion::Yarp4) head.insert(head.begin(), Value{Vocab{vocab(a)}});
    return encode_bottle({Value{head}, Value{values}}, v);
}
}  // namespace

std::vector<std::uint8_t> encode_position_direct(const std::vector<double>& j, WireVersion v) {
    return command_bottle("ipod", "dpos", j, v);
}
std::vector<std::uint8_t> encode_position_move(const std::vector<double>& j, WireVersion v) {
    return command_bottle("ipos", "poss", j, v);
}

std::vector<std::uint8_t> encode_set_control_modes(const std::vector<std::uint32_t>& m, WireVersion v) {
    if (v == WireVersion::Yarp3) {
        // The control board's vocab protocol: [set] [icmd] [cmds] ([mode] ...).
        List modes;
        for (std::uint32_t x : m) modes.push_back(Value{Vocab{x}});
        return encode_bottle({Value{Vocab{vocab("set")}}, Value{Vocab{vocab("icmd")}}, Value{Vocab{vocab("cmds")}}, Value{modes}}, v);
    }
    // Thrift-generated RPC: the method name as a string without NUL, then the modes as
    // a list of int32 (the vocab's code).
    List modes;
    for (std::uint32_t x : m) modes.push_back(Value{std::int32_t(x)});
    std::vector<std::uint8_t> b;
    Out o{b};
    o.i32(tag::kList);
    o.i32(2);
    o.i32(tag::kString);
    const std::string name = "setControlModeAllRPC";
    o.i32(std::int32_t(name.size()));
    o.bytes(name.data(), name.size());
    const auto list = encode_bottle(modes, v);
    b.insert(b.end(), list.begin(), list.end());
    return b;
}

std::vector<std::uint8_t> encode_set_control_mode_all(std::uint32_t mode, int joints, WireVersion v) {
    return encode_set_control_modes(std::vector<std::uint32_t>(std::size_t(std::max(0, joints)), mode), v);
}

bool reply_is_ok(const List& reply) {
    return !reply.empty() && std::holds_alternative<Vocab>(reply[0].v) && std::get<Vocab>(reply[0].v).code == vocab("ok");
}

std::optional<std::vector<std::uint32_t>> decode_state_ext_control_modes(const std::vector<std::uint8_t>& payload,
                                                                         WireVersion v) {
    const char* where = "yarp stateExt:o";
    const List l = decode_bottle(payload.data(), payload.size(), v);
    // JointStateData: 22 fields in 3.x, 24 in 4.0; controlMode is the 19th, a VectorOfInt
    // (a list of int32), and controlMode_isValid the 20th.
    if (l.size() < 20 || !l[18].is_list()) throw Error(where, "is not a JointStateData (no control-mode list as its 19th field)");
    // Thrift writes a bool as the vocab [ok] (true) or another ([fail]); 3.x as an int.
    const Value& valid = l[19];
    if (const auto* c = std::get_if<Vocab>(&valid.v); c && c->code != vocab("ok")) return std::nullopt;
    if (const auto n = valid.number(); n && *n == 0) return std::nullopt;
    std::vector<std::uint32_t> modes;
    for (const Value& x : l[18].list()) {
        if (auto* i = std::get_if<std::int32_t>(&x.v)) modes.push_back(std::uint32_t(*i));
        else if (auto* c = std::get_if<Vocab>(&x.v)) modes.push_back(c->code);
        else throw Error(where, "a control mode that is not an int32");
    }
    return modes;
}

std::vector<double> decode_joint_vector(const std::vector<std::uint8_t>& payload, WireVersion v) {
    const List l = decode_bottle(payload.data(), payload.size(), v);
    std::vector<double> out;
    for (const auto& x : l) {
        const auto d = x.number();
        if (!d || !std::isfinite(*d)) throw Error("yarp joint vector", "holds something that is not a finite number");
        out.push_back(*d);
    }
    return out;
}

}  // namespace panoview::yarp
