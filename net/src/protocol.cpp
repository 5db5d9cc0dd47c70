#include "panoview/net/protocol.hpp"

#include "panoview/net/fec.hpp"

#include <cmath>

#include "panoview/net/wire.hpp"

namespace panoview::net {

namespace {

constexpr std::size_t kMaxName = 256;

void put_ypr(Writer& w, const YprDeg& o) {
    w.f64(o.yaw);
    w.f64(o.pitch);
    w.f64(o.roll);
}

YprDeg get_ypr(Reader& r) {
    YprDeg o;
    o.yaw = r.f64();
    o.pitch = r.f64();
    o.roll = r.f64();
    return o;
}

// Orientation sanity at the wire: finite and within the angle ranges of the convention.
// Joint limits are the robot's safety guard's business, not the decoder's.
bool valid_ypr(const YprDeg& o) {
    return o.is_finite() && std::abs(o.yaw) <= 180 && std::abs(o.pitch) <= 90 && std::abs(o.roll) <= 180;
}

void put_camera(Writer& w, const CameraModel& c) {
    const auto& K = c.intrinsics;
    w.u32(std::uint32_t(K.width));
    w.u32(std::uint32_t(K.height));
    for (double v : {K.fx, K.fy, K.cx, K.cy, K.k1, K.k2, K.p1, K.p2, K.k3}) w.f64(v);
    for (int i = 0; i < 3; ++i) w.f64(c.extrinsics.t_head_eye_m[i]);
    put_ypr(w, c.extrinsics.R_head_eye_deg);
}

bool get_camera(Reader& r, CameraModel& c) {
    auto& K = c.intrinsics;
    const std::uint32_t w = r.u32(), h = r.u32();
    if (w == 0 || h == 0 || w > kMaxImageSide || h > kMaxImageSide) return false;
    K.width = int(w);
    K.height = int(h);
    for (double* v : {&K.fx, &K.fy, &K.cx, &K.cy, &K.k1, &K.k2, &K.p1, &K.p2, &K.k3}) *v = r.f64();
    for (int i = 0; i < 3; ++i) c.extrinsics.t_head_eye_m[i] = r.f64();
    c.extrinsics.R_head_eye_deg = get_ypr(r);
    try {
        K.validate("wire");
    } catch (...) {
        return false;
    }
    return r.ok() && c.extrinsics.t_head_eye_m.allFinite() && c.extrinsics.t_head_eye_m.norm() < 10 &&
           valid_ypr(c.extrinsics.R_head_eye_deg);
}

struct PayloadWriter {
    Writer& w;
    void operator()(const Hello& m) {
        w.u16(m.udp_port);
        w.str(m.name.substr(0, kMaxName));
    }
    void operator()(const RobotDescription& m) {
        w.u16(m.udp_port);
        w.str(m.robot_name.substr(0, kMaxName));
        for (double v : {m.limits.yaw_min, m.limits.yaw_max, m.limits.pitch_min, m.limits.pitch_max,
                         m.limits.roll_min, m.limits.roll_max})
            w.f64(v);
        put_camera(w, m.cameras[0]);
        put_camera(w, m.cameras[1]);
        w.f64(m.frame_rate_hz);
        w.f64(m.encoder_rate_hz);
    }
    void operator()(const Control& m) { w.u8(std::uint8_t(m.command)); }
    void operator()(const FrameFragment& m) {
        w.u32(m.frame_id);
        w.u16(m.index);
        w.u16(m.count);
        w.u32(m.total_size);
        w.u32(m.offset);
        w.bytes(m.data, m.data_size);
    }
    void operator()(const FrameRecovery& m) {
        w.u32(m.frame_id);
        w.u16(m.count);
        w.u32(m.total_size);
        w.u16(m.groups);
        w.u16(m.group);
        w.u8(m.index);
        w.u8(m.recovery_count);
        w.bytes(m.data, m.data_size);
    }
    void operator()(const ReceiverReport& m) {
        w.u64(m.bytes);
        w.i64(m.interval_ns);
        w.i64(m.delay_ns);
        w.i64(m.frame_send_ns);
        w.u32(m.fragments_ended);
        w.u32(m.fragments_missing);
    }
    void operator()(const HeadState& m) {
        w.i64(m.time_ns);
        put_ypr(w, m.ypr);
    }
    void operator()(const HeadCommand& m) {
        w.i64(m.operator_time_ns);
        put_ypr(w, m.target);
    }
    void operator()(const ClockPing& m) { w.i64(m.t1); }
    void operator()(const ClockPong& m) {
        w.i64(m.t1);
        w.i64(m.t2);
        w.i64(m.t3);
    }
    void operator()(const CommandEcho& m) {
        w.i64(m.operator_time_ns);
        w.i64(m.applied_ns);
        w.i64(m.reached_ns);
    }
};

MsgType type_of(const Message& m) {
    static constexpr MsgType kTypes[] = {MsgType::Hello,         MsgType::RobotDescription, MsgType::Control,
                                         MsgType::FrameFragment, MsgType::HeadState,        MsgType::HeadCommand,
                                         MsgType::ClockPing,     MsgType::ClockPong,        MsgType::CommandEcho,
                                         MsgType::FrameRecovery, MsgType::ReceiverReport};
    static_assert(std::size(kTypes) == std::variant_size_v<Message>);
    return kTypes[m.index()];
}

}  // namespace

const char* msg_type_name(MsgType t) {
    switch (t) {
        case MsgType::Hello: return "hello";
        case MsgType::RobotDescription: return "robot-description";
        case MsgType::Control: return "control";
        case MsgType::FrameFragment: return "frame-fragment";
        case MsgType::HeadState: return "head-state";
        case MsgType::HeadCommand: return "head-command";
        case MsgType::ClockPing: return "clock-ping";
        case MsgType::ClockPong: return "clock-pong";
        case MsgType::CommandEcho: return "command-echo";
        case MsgType::FrameRecovery: return "frame-recovery";
        case MsgType::ReceiverReport: return "receiver-report";
    }
    return "unknown";
}

const char* decode_status_name(DecodeStatus s) {
    switch (s) {
        case DecodeStatus::Ok: return "ok";
        case DecodeStatus::Truncated: return "truncated";
        case DecodeStatus::BadMagic: return "bad magic";
        case DecodeStatus::BadVersion: return "wrong protocol version";
        case DecodeStatus::UnknownType: return "unknown message type";
        case DecodeStatus::LengthMismatch: return "length mismatch";
        case DecodeStatus::Oversized: return "oversized";
        case DecodeStatus::BadValue: return "bad value";
    }
    return "?";
}

void encode(const Header& h, const Message& m, std::vector<std::uint8_t>& out) {
    out.clear();
    Writer w(out);
    w.u32(kMagic);
    w.u16(kProtocolVersion);
    w.u8(std::uint8_t(type_of(m)));
    w.u8(h.flags);
    const std::size_t len_at = w.size();
    w.u32(0);
    w.u32(h.session);
    w.u32(h.seq);
    std::visit(PayloadWriter{w}, m);
    w.patch_u32(len_at, std::uint32_t(out.size() - kHeaderSize));
}

DecodeStatus decode_header(const std::uint8_t* p, std::size_t n, Header& h) {
    if (n < kHeaderSize) return DecodeStatus::Truncated;
    Reader r(p, kHeaderSize);
    if (r.u32() != kMagic) return DecodeStatus::BadMagic;
    if (r.u16() != kProtocolVersion) return DecodeStatus::BadVersion;
    const std::uint8_t t = r.u8();
    switch (MsgType(t)) {
        case MsgType::Hello:
        case MsgType::RobotDescription:
        case MsgType::Control:
        case MsgType::FrameFragment:
        case MsgType::HeadState:
        case MsgType::HeadCommand:
        case MsgType::ClockPing:
        case MsgType::ClockPong:
        case MsgType::CommandEcho:
        case MsgType::FrameRecovery:
        case MsgType::ReceiverReport: break;
        default: return DecodeStatus::UnknownType;
    }
    h.type = MsgType(t);
    h.flags = r.u8();
    h.length = r.u32();
    h.session = r.u32();
    h.seq = r.u32();
    if (h.length > kMaxControlMessage) return DecodeStatus::Oversized;
    return DecodeStatus::Ok;
}

DecodeStatus decode(const std::uint8_t* p, std::size_t n, Header& h, Message& m) {
    const DecodeStatus hs = decode_header(p, n, h);
    if (hs != DecodeStatus::Ok) return hs;
    if (h.length != n - kHeaderSize) return n - kHeaderSize < h.length ? DecodeStatus::Truncated : DecodeStatus::LengthMismatch;
    Reader r(p + kHeaderSize, h.length);
    auto finish = [&](bool valid) {
        if (!r.ok()) return DecodeStatus::Truncated;
        if (r.remaining() != 0) return DecodeStatus::LengthMismatch;
        return valid ? DecodeStatus::Ok : DecodeStatus::BadValue;
    };
    switch (h.type) {
        case MsgType::Hello: {
            Hello x;
            x.udp_port = r.u16();
            x.name = r.str(kMaxName);
            m = x;
            return finish(x.udp_port != 0);
        }
        case MsgType::RobotDescription: {
            RobotDescription x;
            x.udp_port = r.u16();
            x.robot_name = r.str(kMaxName);
            auto& L = x.limits;
            for (double* v : {&L.yaw_min, &L.yaw_max, &L.pitch_min, &L.pitch_max, &L.roll_min, &L.roll_max}) *v = r.f64();
            bool ok = L.is_valid() && x.udp_port != 0;
            ok = get_camera(r, x.cameras[0]) && ok;
            ok = get_camera(r, x.cameras[1]) && ok;
            x.frame_rate_hz = r.f64();
            x.encoder_rate_hz = r.f64();
            ok = ok && x.frame_rate_hz > 0 && x.frame_rate_hz <= 1000 && x.encoder_rate_hz > 0 &&
                 x.encoder_rate_hz <= 10000;
            m = x;
            return finish(ok);
        }
        case MsgType::Control: {
            Control x;
            const std::uint8_t c = r.u8();
            x.command = ControlCommand(c);
            m = x;
            return finish(c >= 1 && c <= 5);
        }
        case MsgType::FrameFragment: {
            FrameFragment x;
            x.frame_id = r.u32();
            x.index = r.u16();
            x.count = r.u16();
            x.total_size = r.u32();
            x.offset = r.u32();
            x.data_size = std::uint16_t(std::min<std::size_t>(r.remaining(), 0xffff));
            x.data = r.view(x.data_size);
            m = x;
            if (x.total_size > kMaxFrameBytes) return DecodeStatus::Oversized;
            const bool ok = x.count > 0 && x.index < x.count && x.data_size > 0 &&
                            std::uint64_t(x.offset) + x.data_size <= x.total_size &&
                            std::uint64_t(x.count) * kMaxFragmentData >= x.total_size;
            return finish(ok);
        }
        case MsgType::FrameRecovery: {
            FrameRecovery x;
            x.frame_id = r.u32();
            x.count = r.u16();
            x.total_size = r.u32();
            x.groups = r.u16();
            x.group = r.u16();
            x.index = r.u8();
            x.recovery_count = r.u8();
            x.data_size = std::uint16_t(std::min<std::size_t>(r.remaining(), 0xffff));
            x.data = r.view(x.data_size);
            m = x;
            if (x.total_size > kMaxFrameBytes) return DecodeStatus::Oversized;
            return finish(fec_layout_valid(x.count, x.total_size, x.groups, x.group, x.recovery_count) &&
                          x.index < x.recovery_count && x.data_size == kMaxFragmentData);
        }
        case MsgType::ReceiverReport: {
            ReceiverReport x;
            x.bytes = r.u64();
            x.interval_ns = r.i64();
            x.delay_ns = r.i64();
            x.frame_send_ns = r.i64();
            x.fragments_ended = r.u32();
            x.fragments_missing = r.u32();
            m = x;
            return finish(x.interval_ns > 0 && x.interval_ns <= 10'000'000'000 && (x.delay_ns == ReceiverReport::kNoDelay || (x.delay_ns >= -ReceiverReport::kMaxDelayMagnitude && x.delay_ns <= ReceiverReport::kMaxDelayMagnitude)) &&
                          x.bytes <= (std::uint64_t(1) << 40) && x.fragments_missing <= x.fragments_ended);
        }
        case MsgType::HeadState: {
            HeadState x;
            x.time_ns = r.i64();
            x.ypr = get_ypr(r);
            m = x;
            return finish(valid_ypr(x.ypr) && x.time_ns >= 0);
        }
        case MsgType::HeadCommand: {
            HeadCommand x;
            x.operator_time_ns = r.i64();
            x.target = get_ypr(r);
            m = x;
            return finish(valid_ypr(x.target) && x.operator_time_ns >= 0);
        }
        case MsgType::ClockPing: {
            ClockPing x;
            x.t1 = r.i64();
            m = x;
            return finish(true);
        }
        case MsgType::ClockPong: {
            ClockPong x;
            x.t1 = r.i64();
            x.t2 = r.i64();
            x.t3 = r.i64();
            m = x;
            return finish(x.t3 >= x.t2);
        }
        case MsgType::CommandEcho: {
            CommandEcho x;
            x.operator_time_ns = r.i64();
            x.applied_ns = r.i64();
            x.reached_ns = r.i64();
            m = x;
            return finish(x.operator_time_ns >= 0 && x.applied_ns >= 0 && x.reached_ns >= x.applied_ns);
        }
    }
    return DecodeStatus::UnknownType;
}

void encode_frame(const FrameMessage& f, std::vector<std::uint8_t>& out) {
    out.clear();
    Writer w(out);
    w.i64(f.send_time_ns);
    w.u8(std::uint8_t(f.eyes.size()));
    for (const EncodedEye& e : f.eyes) {
        w.u8(std::uint8_t(e.stamp.eye));
        w.u64(e.stamp.sequence);
        w.i64(e.stamp.capture_time_ns);
        put_ypr(w, e.stamp.head);
        const bool depth = e.depth_width > 0 && e.depth_height > 0;
        w.u8(std::uint8_t(std::uint8_t(e.encoding) | (depth ? kEncodingHasDepth : 0)));
        w.u16(e.width);
        w.u16(e.height);
        w.u32(std::uint32_t(e.data.size()));
        w.bytes(e.data.data(), e.data.size());
        if (depth) {
            w.u16(e.depth_width);
            w.u16(e.depth_height);
            w.u32(std::uint32_t(e.depth_data.size()));
            w.bytes(e.depth_data.data(), e.depth_data.size());
        }
    }
}

DecodeStatus decode_frame(const std::uint8_t* p, std::size_t n, FrameMessage& f) {
    if (n > kMaxFrameBytes) return DecodeStatus::Oversized;
    Reader r(p, n);
    f.send_time_ns = r.i64();
    const std::uint8_t count = r.u8();
    if (!r.ok()) return DecodeStatus::Truncated;
    if (count < 1 || count > 2) return DecodeStatus::BadValue;
    f.eyes.resize(count);
    for (EncodedEye& e : f.eyes) {
        const std::uint8_t eye = r.u8();
        e.stamp.eye = Eye(eye);
        e.stamp.sequence = r.u64();
        e.stamp.capture_time_ns = r.i64();
        e.stamp.head = get_ypr(r);
        const std::uint8_t enc_byte = r.u8();
        const bool has_depth = (enc_byte & kEncodingHasDepth) != 0;
        const std::uint8_t enc = std::uint8_t(enc_byte & ~kEncodingHasDepth);
        e.encoding = ImageEncoding(enc);
        e.width = r.u16();
        e.height = r.u16();
        const std::uint32_t size = r.u32();
        if (!r.ok()) return DecodeStatus::Truncated;
        if (eye > 1 || (enc != 1 && enc != 2) || !valid_ypr(e.stamp.head) || e.stamp.capture_time_ns < 0)
            return DecodeStatus::BadValue;
        if (e.width == 0 || e.height == 0 || e.width > kMaxImageSide || e.height > kMaxImageSide)
            return DecodeStatus::Oversized;
        if (e.encoding == ImageEncoding::RawBgr && std::uint64_t(size) != std::uint64_t(e.width) * e.height * 3)
            return DecodeStatus::BadValue;
        const std::uint8_t* d = r.view(size);  // checked against the bytes present: no blind allocation
        if (!d) return DecodeStatus::Truncated;
        e.data.assign(d, d + size);
        e.depth_width = e.depth_height = 0;
        e.depth_data.clear();
        if (has_depth) {
            e.depth_width = r.u16();
            e.depth_height = r.u16();
            const std::uint32_t dsize = r.u32();
            if (!r.ok()) return DecodeStatus::Truncated;
            // The range image divides its image by 1, 2 or 4 (core depth_downscale).
            bool fits = false;
            for (int f : {1, 2, 4}) fits = fits || (e.depth_width * f == e.width && e.depth_height * f == e.height);
            if (!fits || dsize == 0) return DecodeStatus::BadValue;
            const std::uint8_t* dd = r.view(dsize);
            if (!dd) return DecodeStatus::Truncated;
            e.depth_data.assign(dd, dd + dsize);
        }
    }
    if (r.remaining() != 0) return DecodeStatus::LengthMismatch;
    // Two eyes in one message are two eyes, each with its own stamp (its own capture time).
    if (count == 2 && f.eyes[0].stamp.eye == f.eyes[1].stamp.eye) return DecodeStatus::BadValue;
    return DecodeStatus::Ok;
}

}  // namespace panoview::net
