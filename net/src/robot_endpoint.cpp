#include <array>
#include <atomic>
#include <thread>

#include "endpoint_common.hpp"
#include "panoview/net/fec.hpp"
#include "panoview/net/fec_control.hpp"
#include "panoview/net/depth_codec.hpp"
#include "panoview/net/jpeg_codec.hpp"
#include "panoview/net/quality_control.hpp"
#include "panoview/net/rate_control.hpp"
#include "panoview/net/reassembly.hpp"

namespace panoview::net {

using asio::ip::tcp;
using asio::ip::udp;

std::pair<std::string, std::uint16_t> parse_address(const std::string& addr) {
    const auto colon = addr.rfind(':');
    if (colon == std::string::npos || colon == 0 || colon + 1 == addr.size())
        throw Error("address '" + addr + "'", "expected HOST:PORT");
    std::string host = addr.substr(0, colon);
    if (host.size() > 2 && host.front() == '[' && host.back() == ']') host = host.substr(1, host.size() - 2);
    int port = -1;
    try {
        size_t used = 0;
        port = std::stoi(addr.substr(colon + 1), &used);
        if (used != addr.size() - colon - 1) port = -1;
    } catch (...) {
    }
    if (port < 0 || port > 65535) throw Error("address '" + addr + "'", "port must be 0..65535");
    return {host, std::uint16_t(port)};
}

const ChannelStats::Snapshot* EndpointStats::channel(const std::string& name) const {
    for (const auto& c : channels)
        if (c.name == name) return &c;
    return nullptr;
}

std::string EndpointStats::format() const {
    std::string s;
    for (const auto& c : channels) s += "\n  " + format_snapshot(c);
    s += "\n  link out: " + std::to_string(link.delivered) + " delivered, " + std::to_string(link.lost) + " lost, " +
         std::to_string(link.queue_dropped) + " queue-dropped";
    return s;
}

struct RobotEndpoint::Impl {
    Config cfg;
    asio::io_context io;
    asio::executor_work_guard<asio::io_context::executor_type> work{io.get_executor()};
    tcp::acceptor acceptor{io};
    udp::socket udp_rx{io};
    detail::UdpSender sender;
    std::thread thread;

    // The one operator connection; replaced when another connects.
    struct Connection {
        tcp::socket socket;
        std::array<std::uint8_t, kHeaderSize> header{};
        std::vector<std::uint8_t> body;
        asio::steady_timer handshake;
        bool greeted = false;
        explicit Connection(asio::io_context& io) : socket(io), handshake(io) {}
    };
    std::shared_ptr<Connection> conn;  // network thread only
    std::atomic<std::uint32_t> session{0};
    std::atomic<bool> connected{false};

    std::array<std::uint8_t, 2048> rx_buf{};
    udp::endpoint rx_from;
    NewestWins command_filter, ping_filter;

    std::atomic<std::uint32_t> state_seq{0}, pong_seq{0}, echo_seq{0};
    /// Each eye's frames are a stream of their own: ids 2n + eye (net/reassembly.hpp).
    std::atomic<std::uint32_t> eye_frames[2] = {0, 0};
    std::mutex codec_mu;
    JpegCodec codec;
    std::vector<std::uint8_t> frame_buf;
    std::vector<std::vector<std::uint8_t>> datagrams;
    // The send rate the operator's reports allow (net/rate_control.hpp).
    std::mutex rate_mu;
    RateController rate;
    QualityController quality;  // smaller frames rather than fewer (net/quality_control.hpp)
    FecController fec;          // recovery blocks for the loss reported (net/fec_control.hpp)
    double fec_logged = 0;      // the ratio last logged
    std::size_t last_frame_bytes = 0;
    NewestWins report_filter;

    std::mutex cb_mu;
    std::function<void(const HeadCommand&)> on_command;
    std::function<void(ControlCommand)> on_control;

    ChannelStats frames{"frames"}, head_state{"head-state"}, commands{"head-commands"}, control{"control"},
        clock{"clock"}, malformed{"malformed"};
    detail::RateLimitedLog log;

    explicit Impl(Config c) : cfg(std::move(c)), sender(io, cfg.link) {
        if (!cfg.clock) cfg.clock = monotonic_now_ns;
        if (cfg.jpeg_quality < 1 || cfg.jpeg_quality > 100) throw Error("robot endpoint", "jpeg quality must be 1..100");
        if (cfg.min_jpeg_quality < 1 || cfg.min_jpeg_quality > 100)
            throw Error("robot endpoint", "minimum jpeg quality must be 1..100");
        QualityController::Config q;
        q.max_quality = cfg.jpeg_quality;
        q.min_quality = std::min(cfg.min_jpeg_quality, cfg.jpeg_quality);
        quality = QualityController(q);
        if (!(cfg.fec_ratio >= 0 && cfg.fec_ratio <= kMaxFecRatio))
            throw Error("robot endpoint", "error-correction ratio must be in [0, 1] (recovery blocks per fragment)");
        if (!(cfg.fec_max_ratio >= 0 && cfg.fec_max_ratio <= kMaxFecRatio))
            throw Error("robot endpoint", "error-correction ceiling must be in [0, 1] (recovery blocks per fragment)");
        FecController::Config fc;
        fc.min_ratio = cfg.fec_ratio;
        fc.max_ratio = cfg.fec_ratio > 0 ? std::max(cfg.fec_ratio, cfg.fec_max_ratio) : 0.0;  // 0: none, ever
        fec = FecController(fc);
        fec_logged = fec.ratio();
        const auto addr = detail::resolve_host(cfg.host);
        asio::error_code ec;
        const tcp::endpoint tep(addr, cfg.port);
        acceptor.open(tep.protocol());
        acceptor.set_option(tcp::acceptor::reuse_address(true));
        acceptor.bind(tep, ec);
        if (ec) throw Error("robot endpoint", "cannot listen on " + cfg.host + ":" + std::to_string(cfg.port) + ": " + ec.message());
        acceptor.listen();
        const std::uint16_t port = acceptor.local_endpoint().port();
        udp_rx.open(udp::endpoint(addr, port).protocol());
        udp_rx.bind(udp::endpoint(addr, port), ec);
        if (ec) throw Error("robot endpoint", "cannot bind UDP port " + std::to_string(port) + ": " + ec.message());
        detail::enlarge_receive_buffer(udp_rx);
        cfg.description.udp_port = port;
        sender.open(udp_rx.local_endpoint().protocol());
        accept();
        receive();
        thread = std::thread([this] { io.run(); });
    }

    ~Impl() {
        work.reset();
        io.stop();
        if (thread.joinable()) thread.join();
        // The network thread is gone: nothing else touches the sockets now.
        asio::error_code ec;
        acceptor.close(ec);
        udp_rx.close(ec);
        if (conn) conn->socket.close(ec);
        sender.close();
    }

    void accept() {
        auto c = std::make_shared<Connection>(io);
        acceptor.async_accept(c->socket, [this, c](const asio::error_code& ec) {
            if (ec) {
                if (ec != asio::error::operation_aborted) accept();
                return;
            }
            if (conn) {
                spdlog::info("robot: a new operator connects; dropping the previous one");
                drop_connection("replaced");
            }
            conn = c;
            c->socket.set_option(tcp::no_delay(true));
            c->handshake.expires_after(std::chrono::nanoseconds(cfg.handshake_timeout_ns));
            c->handshake.async_wait([this, c](const asio::error_code& e) {
                if (!e && conn == c && !c->greeted) {
                    log.warn("handshake", "robot: no hello from {} within the handshake timeout; closing",
                             c->socket.remote_endpoint().address().to_string());
                    drop_connection("handshake timeout");
                }
            });
            read_message(c);
            accept();
        });
    }

    void drop_connection(const char* why) {
        if (!conn) return;
        asio::error_code ec;
        conn->handshake.cancel();
        conn->socket.close(ec);
        conn.reset();
        connected = false;
        session = 0;
        sender.set_peer(std::nullopt);
        control.drop(why);
    }

    void read_message(const std::shared_ptr<Connection>& c) {
        asio::async_read(c->socket, asio::buffer(c->header), [this, c](const asio::error_code& ec, std::size_t) {
            if (conn != c) return;
            if (ec) {
                if (ec != asio::error::operation_aborted) {
                    spdlog::info("robot: operator disconnected ({})", ec.message());
                    drop_connection("disconnected");
                }
                return;
            }
            Header h;
            const DecodeStatus st = decode_header(c->header.data(), c->header.size(), h);
            if (st != DecodeStatus::Ok) {
                log.warn("tcp-bad", "robot: bad control message ({}); closing the connection", decode_status_name(st));
                drop_connection(decode_status_name(st));
                return;
            }
            c->body.resize(kHeaderSize + h.length);
            std::copy(c->header.begin(), c->header.end(), c->body.begin());
            asio::async_read(c->socket, asio::buffer(c->body.data() + kHeaderSize, h.length),
                             [this, c](const asio::error_code& e2, std::size_t) {
                                 if (conn != c) return;
                                 if (e2) {
                                     drop_connection("disconnected");
                                     return;
                                 }
                                 handle_tcp(c);
                                 if (conn == c) read_message(c);
                             });
        });
    }

    void handle_tcp(const std::shared_ptr<Connection>& c) {
        Header h;
        Message m;
        const DecodeStatus st = decode(c->body.data(), c->body.size(), h, m);
        if (st != DecodeStatus::Ok) {
            log.warn("tcp-bad", "robot: bad {} message ({}); closing", msg_type_name(h.type), decode_status_name(st));
            drop_connection(decode_status_name(st));
            return;
        }
        control.packet(c->body.size());
        if (auto* hello = std::get_if<Hello>(&m)) {
            if (c->greeted) return;
            c->greeted = true;
            c->handshake.cancel();
            const std::uint32_t s = detail::random_session();
            session = s;
            command_filter.reset();
            ping_filter.reset();
            report_filter.reset();
            {
                std::lock_guard<std::mutex> lk(rate_mu);
                rate.reset();  // a new operator, perhaps over another link
                quality.reset();
                fec.reset();
                fec_logged = fec.ratio();
            }
            const auto remote = c->socket.remote_endpoint().address();
            sender.set_peer(udp::endpoint(remote, hello->udp_port));
            Header rh;
            rh.session = s;
            std::vector<std::uint8_t> out;
            encode(rh, cfg.description, out);
            asio::error_code ec;
            asio::write(c->socket, asio::buffer(out), ec);  // small; ordering matters here
            if (ec) {
                drop_connection("disconnected");
                return;
            }
            connected = true;
            spdlog::info("robot: operator '{}' connected from {} (session {:08x}, its UDP port {})", hello->name,
                         remote.to_string(), s, hello->udp_port);
        } else if (auto* ctl = std::get_if<Control>(&m)) {
            if (!c->greeted || h.session != session) {
                control.drop("before hello");
                return;
            }
            std::function<void(ControlCommand)> cb;
            {
                std::lock_guard<std::mutex> lk(cb_mu);
                cb = on_control;
            }
            if (cb) cb(ctl->command);
        } else {
            control.drop("unexpected on TCP");
        }
    }

    void receive() {
        udp_rx.async_receive_from(asio::buffer(rx_buf), rx_from, [this](const asio::error_code& ec, std::size_t n) {
            if (ec == asio::error::operation_aborted) return;
            const TimeNs now = cfg.clock();
            if (!ec) handle_datagram(n, now);
            receive();
        });
    }

    void handle_datagram(std::size_t n, TimeNs now) {
        Header h;
        Message m;
        if (!detail::accept_datagram(rx_buf.data(), n, rx_from, session, h, m, malformed, log, "robot")) return;
        if (auto* cmd = std::get_if<HeadCommand>(&m)) {
            commands.packet(n);
            if (!command_filter.accept(h.seq)) {
                commands.drop("old or duplicate");
                return;
            }
            std::function<void(const HeadCommand&)> cb;
            {
                std::lock_guard<std::mutex> lk(cb_mu);
                cb = on_command;
            }
            if (cb) cb(*cmd);
        } else if (auto* ping = std::get_if<ClockPing>(&m)) {
            clock.packet(n);
            if (!ping_filter.accept(h.seq)) {
                clock.drop("old or duplicate");
                return;
            }
            Header ph;
            ph.session = session;
            ph.seq = ++pong_seq;
            ClockPong pong{ping->t1, now, cfg.clock()};
            std::vector<std::uint8_t> out;
            encode(ph, pong, out);
            sender.send(std::move(out));
        } else if (auto* rr = std::get_if<ReceiverReport>(&m)) {
            frames.event("receiver reports");
            if (!report_filter.accept(h.seq)) return;
            std::lock_guard<std::mutex> lk(rate_mu);
            fec.on_report(now, rr->fragments_ended, rr->fragments_missing);
            if (fec.ratio() > fec_logged + 0.049) {
                log.warn("fec", "robot: {:.1f} % of frame fragments lost: error correction raised to {:.2f}",
                         100 * fec.missing(), fec.ratio());
                fec_logged = fec.ratio();
            } else if (fec.ratio() < fec_logged) {
                fec_logged = fec.ratio();
            }
            if (!cfg.rate_control) return;
            const std::uint64_t cuts = rate.decreases();
            rate.on_report(now, *rr);
            if (rate.decreases() > cuts)
                log.warn("rate", "robot: the link is queueing ({:.0f} ms; it carries {:.1f} Mbit/s): sending at most {:.1f} Mbit/s",
                         rate.queue_ms(), rate.link_mbps(), rate.rate_mbps());
        } else {
            malformed.drop("unexpected on UDP");
        }
    }
};

RobotEndpoint::RobotEndpoint(Config cfg) : impl_(std::make_unique<Impl>(std::move(cfg))) {}
RobotEndpoint::~RobotEndpoint() = default;

std::uint16_t RobotEndpoint::port() const { return impl_->cfg.description.udp_port; }
bool RobotEndpoint::operator_connected() const { return impl_->connected; }
std::uint32_t RobotEndpoint::session() const { return impl_->session; }

void RobotEndpoint::send_frame(const StampedFrame& f) {
    Impl& I = *impl_;
    if (!f.image || f.image->empty()) throw Error("robot send_frame", "frame has no image");
    if (!f.stamp.head.is_finite()) throw Error("robot send_frame", "head orientation is not finite");
    if (f.stamp.capture_time_ns < 0) throw Error("robot send_frame", "capture time is negative");
    if (f.image->width > kMaxImageSide || f.image->height > kMaxImageSide)
        throw Error("robot send_frame", "image larger than 8192 pixels per side");
    FrameMessage msg;
    msg.eyes.resize(1);
    EncodedEye& e = msg.eyes[0];
    e.stamp = f.stamp;
    e.width = std::uint16_t(f.image->width);
    e.height = std::uint16_t(f.image->height);
    e.encoding = I.cfg.encoding;
    if (!I.connected) {
        I.frames.drop("no operator");
        return;
    }
    int quality = I.cfg.jpeg_quality;
    if (I.cfg.rate_control) {
        // Over a queueing link a frame sent now would only arrive late: skip it (newest
        // wins), before spending the encoding on it.
        std::lock_guard<std::mutex> rl(I.rate_mu);
        const bool admitted = I.rate.admit(I.cfg.clock(), I.last_frame_bytes);
        const int before = I.quality.quality();
        I.quality.on_frame(I.cfg.clock(), admitted);
        quality = I.quality.quality();
        if (quality < before) {
            I.frames.event("JPEG quality lowered");
            I.log.warn("quality", "robot: the link carries too few frames: JPEG quality lowered to {}", quality);
        } else if (quality > before) {
            I.frames.event("JPEG quality raised");
        }
        if (!admitted) {
            I.frames.drop("link rate");
            return;
        }
    }
    std::lock_guard<std::mutex> lk(I.codec_mu);
    if (e.encoding == ImageEncoding::Jpeg) {
        I.codec.encode(*f.image, quality, e.data);
    } else {
        if (f.image->format != PixelFormat::Bgr8) throw Error("robot send_frame", "raw frames must be BGR8");
        e.data = f.image->pixels;
    }
    if (f.depth && !f.depth->empty()) {
        const std::string problem = depth_image_problem(*f.depth, f.image->width, f.image->height);
        if (!problem.empty()) throw Error("robot send_frame", problem);
        encode_depth(*f.depth, e.depth_data);
        e.depth_width = std::uint16_t(f.depth->width);
        e.depth_height = std::uint16_t(f.depth->height);
    }
    msg.send_time_ns = I.cfg.clock();
    I.frames.latency("capture->send", msg.send_time_ns - e.stamp.capture_time_ns);
    encode_frame(msg, I.frame_buf);
    Header h;
    h.session = I.session;
    h.seq = (++I.eye_frames[int(f.stamp.eye) & 1] << 1) | std::uint32_t(int(f.stamp.eye) & 1);
    double fec_ratio;
    {
        std::lock_guard<std::mutex> rl(I.rate_mu);
        fec_ratio = I.fec.ratio();
    }
    fragment_frame(I.frame_buf, h.seq, h, I.datagrams, fec_ratio);
    const std::size_t data_fragments = fragment_count(std::uint32_t(I.frame_buf.size()));
    if (I.datagrams.size() > data_fragments) I.frames.event("recovery blocks sent", I.datagrams.size() - data_fragments);
    std::size_t bytes = 0;
    for (auto& d : I.datagrams) {
        bytes += d.size();
        I.frames.packet(d.size());
        I.sender.send(std::move(d));
    }
    std::lock_guard<std::mutex> rl(I.rate_mu);
    I.last_frame_bytes = bytes;
    I.rate.on_sent(msg.send_time_ns, bytes);
}

namespace {
// One newest-wins datagram to the operator, numbered on its own sequence.
template <class Impl>
void send_datagram(Impl& I, const Message& m, std::atomic<std::uint32_t>& seq, ChannelStats& stats) {
    if (!I.connected) return;
    Header h;
    h.session = I.session;
    h.seq = ++seq;
    std::vector<std::uint8_t> out;
    encode(h, m, out);
    stats.packet(out.size());
    I.sender.send(std::move(out));
}
}  // namespace

void RobotEndpoint::send_head_state(TimeNs t, const YprDeg& ypr) {
    send_datagram(*impl_, HeadState{t, ypr}, impl_->state_seq, impl_->head_state);
}

void RobotEndpoint::send_command_echo(const CommandEcho& e) {
    send_datagram(*impl_, e, impl_->echo_seq, impl_->head_state);
}

void RobotEndpoint::on_head_command(std::function<void(const HeadCommand&)> cb) {
    std::lock_guard<std::mutex> lk(impl_->cb_mu);
    impl_->on_command = std::move(cb);
}

void RobotEndpoint::send_control(ControlCommand cmd) {
    Impl& I = *impl_;
    asio::post(I.io, [&I, cmd] {
        if (!I.conn || !I.conn->greeted) {
            I.control.drop("no operator");
            return;
        }
        Header h;
        h.session = I.session;
        std::vector<std::uint8_t> out;
        encode(h, Control{cmd}, out);
        asio::error_code ec;
        asio::write(I.conn->socket, asio::buffer(out), ec);
        if (ec) I.drop_connection("disconnected");
    });
}

void RobotEndpoint::on_control(std::function<void(ControlCommand)> cb) {
    std::lock_guard<std::mutex> lk(impl_->cb_mu);
    impl_->on_control = std::move(cb);
}

EndpointStats RobotEndpoint::stats() const {
    const Impl& I = *impl_;
    return {{I.frames.snapshot(), I.head_state.snapshot(), I.commands.snapshot(), I.control.snapshot(),
             I.clock.snapshot(), I.malformed.snapshot()},
            I.sender.counters()};
}

}  // namespace panoview::net
