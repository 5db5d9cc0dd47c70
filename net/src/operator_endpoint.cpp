#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <deque>
#include <thread>

#include "endpoint_common.hpp"
#include "panoview/net/depth_codec.hpp"
#include "panoview/net/jpeg_codec.hpp"
#include "panoview/net/reassembly.hpp"

namespace panoview::net {

using asio::ip::tcp;
using asio::ip::udp;

struct OperatorEndpoint::Impl {
    Config cfg;
    asio::io_context io;
    asio::executor_work_guard<asio::io_context::executor_type> work{io.get_executor()};
    tcp::socket tcp_socket{io};
    udp::socket udp_rx{io};
    detail::UdpSender sender;
    asio::steady_timer ping_timer{io}, reconnect_timer{io}, report_timer{io};
    std::thread thread;
    asio::ip::address robot_addr;

    std::array<std::uint8_t, kHeaderSize> tcp_header{};
    std::vector<std::uint8_t> tcp_body;
    std::array<std::uint8_t, 2048> rx_buf{};
    udp::endpoint rx_from;

    mutable std::mutex mu;  // guards the fields below
    mutable std::condition_variable cv;
    std::optional<RobotDescription> desc;
    std::uint32_t session = 0;
    bool is_connected = false;
    std::optional<HeadState> head_state;
    std::deque<OperatorEndpoint::CommandRoundTrip> echoes;
    std::deque<HeadState> head_states;  ///< every one since the last take, for recordings
    std::array<std::deque<StampedFrame>, 2> ready;

    Reassembler reassembler;  // network thread
    // What arrived since the last receiver report (network thread).
    std::uint64_t report_bytes = 0;
    std::vector<std::pair<TimeNs, TimeNs>> report_delays;  ///< (delay, the frame's send stamp)
    TimeNs report_from = 0;
    std::uint64_t report_ended = 0, report_missing = 0;  ///< the reassembler's counts at the last report
    std::uint32_t report_seq = 0;
    NewestWins state_filter, pong_filter, echo_filter;
    std::atomic<std::uint32_t> command_seq{0}, ping_seq{0};
    std::atomic<std::uint64_t> warm_ups_done{0};
    ClockSync clock;

    // Decoding happens here, never on the network thread or the caller's.
    std::thread decoder;
    std::deque<std::pair<FrameMessage, TimeNs>> decode_queue;
    bool stopping = false;
    static constexpr std::size_t kDecodeQueue = 4;

    ChannelStats frames{"frames"}, head_state_stats{"head-state"}, commands{"head-commands"}, control{"control"},
        clock_stats{"clock"}, malformed{"malformed"};
    detail::RateLimitedLog log;

    explicit Impl(Config c) : cfg(std::move(c)), sender(io, cfg.link) {
        if (!cfg.clock) cfg.clock = monotonic_now_ns;
        if (!(cfg.ping_hz > 0 && cfg.ping_hz <= 1000)) throw Error("operator endpoint", "ping rate must be in (0, 1000] Hz");
        if (cfg.frame_queue < 1) throw Error("operator endpoint", "frame queue must hold at least one frame");
        robot_addr = detail::resolve_host(cfg.host);
        asio::error_code ec;
        // Receive datagrams on an ephemeral port of the interface that reaches the robot.
        udp_rx.open(robot_addr.is_v4() ? udp::v4() : udp::v6());
        udp_rx.bind(udp::endpoint(robot_addr.is_loopback() ? robot_addr
                                                            : (robot_addr.is_v4() ? asio::ip::address(asio::ip::address_v4::any())
                                                                                  : asio::ip::address(asio::ip::address_v6::any())),
                                  0),
                    ec);
        if (ec) throw Error("operator endpoint", "cannot bind a UDP port: " + ec.message());
        detail::enlarge_receive_buffer(udp_rx);
        sender.open(udp_rx.local_endpoint().protocol());
        decoder = std::thread([this] { decode_loop(); });
        receive();
        connect();
        ping();
        report();
        thread = std::thread([this] { io.run(); });
    }

    ~Impl() {
        work.reset();
        io.stop();
        if (thread.joinable()) thread.join();
        {
            std::lock_guard<std::mutex> lk(mu);
            stopping = true;
        }
        cv.notify_all();
        if (decoder.joinable()) decoder.join();
        asio::error_code ec;
        tcp_socket.close(ec);
        udp_rx.close(ec);
        sender.close();
    }

    /// The session datagrams and control messages go out under; 0 while not connected.
    std::uint32_t live_session() const {
        std::lock_guard<std::mutex> lk(mu);
        return is_connected ? session : 0;
    }

    void set_disconnected(const std::string& why) {
        {
            std::lock_guard<std::mutex> lk(mu);
            if (is_connected) spdlog::info("operator: connection to the robot lost ({}); reconnecting", why);
            is_connected = false;
            session = 0;
        }
        asio::error_code ec;
        tcp_socket.close(ec);
        sender.set_peer(std::nullopt);
        reconnect_timer.expires_after(std::chrono::nanoseconds(cfg.reconnect_ns));
        reconnect_timer.async_wait([this](const asio::error_code& e) {
            if (!e) connect();
        });
    }

    void connect() {
        tcp_socket = tcp::socket(io);
        tcp_socket.async_connect(tcp::endpoint(robot_addr, cfg.port), [this](const asio::error_code& ec) {
            if (ec) {
                log.warn("connect", "operator: cannot reach the robot at {}:{} ({}); retrying", robot_addr.to_string(),
                         cfg.port, ec.message());
                set_disconnected(ec.message());
                return;
            }
            tcp_socket.set_option(tcp::no_delay(true));
            Hello hello{udp_rx.local_endpoint().port(), cfg.name};
            std::vector<std::uint8_t> out;
            encode(Header{}, hello, out);
            asio::error_code wec;
            asio::write(tcp_socket, asio::buffer(out), wec);
            if (wec) {
                set_disconnected(wec.message());
                return;
            }
            read_tcp();
        });
    }

    void read_tcp() {
        asio::async_read(tcp_socket, asio::buffer(tcp_header), [this](const asio::error_code& ec, std::size_t) {
            if (ec == asio::error::operation_aborted) return;
            if (ec) {
                set_disconnected(ec.message());
                return;
            }
            Header h;
            const DecodeStatus st = decode_header(tcp_header.data(), tcp_header.size(), h);
            if (st != DecodeStatus::Ok) {
                log.warn("tcp-bad", "operator: bad message from the robot ({}); reconnecting", decode_status_name(st));
                set_disconnected(decode_status_name(st));
                return;
            }
            tcp_body.resize(kHeaderSize + h.length);
            std::copy(tcp_header.begin(), tcp_header.end(), tcp_body.begin());
            asio::async_read(tcp_socket, asio::buffer(tcp_body.data() + kHeaderSize, h.length),
                             [this](const asio::error_code& e2, std::size_t) {
                                 if (e2 == asio::error::operation_aborted) return;
                                 if (e2) {
                                     set_disconnected(e2.message());
                                     return;
                                 }
                                 if (handle_tcp()) read_tcp();
                             });
        });
    }

    bool handle_tcp() {
        Header h;
        Message m;
        const DecodeStatus st = decode(tcp_body.data(), tcp_body.size(), h, m);
        if (st != DecodeStatus::Ok) {
            log.warn("tcp-bad", "operator: bad {} from the robot ({}); reconnecting", msg_type_name(h.type),
                     decode_status_name(st));
            set_disconnected(decode_status_name(st));
            return false;
        }
        control.packet(tcp_body.size());
        if (auto* d = std::get_if<RobotDescription>(&m)) {
            Reassembler::Limits lim;
            std::size_t raw = 0;
            for (const auto& c : d->cameras) raw += std::size_t(c.intrinsics.width) * c.intrinsics.height * 3;
            lim.max_frame_bytes = raw + 4096;  // both eyes raw: nothing legitimate is larger
            reassembler = Reassembler(lim);
            report_ended = report_missing = 0;
            state_filter.reset();
            pong_filter.reset();
            echo_filter.reset();
            clock.reset();
            sender.set_peer(udp::endpoint(robot_addr, d->udp_port));
            {
                std::lock_guard<std::mutex> lk(mu);
                desc = *d;
                session = h.session;
                is_connected = true;
                head_state.reset();
            }
            cv.notify_all();
            spdlog::info("operator: connected to robot '{}' (session {:08x}; {}x{} cameras at {} Hz)", d->robot_name,
                         h.session, d->cameras[0].intrinsics.width, d->cameras[0].intrinsics.height, d->frame_rate_hz);
        } else if (auto* c = std::get_if<Control>(&m)) {
            if (c->command == ControlCommand::WarmUpDone && h.session == session) {
                ++warm_ups_done;
                spdlog::info("operator: the robot's warm-up is done; control passes to the operator");
            } else {
                control.drop("unexpected control");
            }
        } else {
            control.drop("unexpected on TCP");
        }
        return true;
    }

    void ping() {
        ping_timer.expires_after(std::chrono::nanoseconds(TimeNs(1e9 / cfg.ping_hz)));
        ping_timer.async_wait([this](const asio::error_code& ec) {
            if (ec) return;
            if (const std::uint32_t s = live_session()) {
                Header h;
                h.session = s;
                h.seq = ++ping_seq;
                std::vector<std::uint8_t> out;
                encode(h, ClockPing{cfg.clock()}, out);
                clock_stats.packet(out.size());
                sender.send(std::move(out));
            }
            reassembler.expire(cfg.clock());
            ping();
        });
    }

    // Every 100 ms: what arrived of the frames, for the robot's send rate.
    void report() {
        report_timer.expires_after(std::chrono::milliseconds(100));
        report_timer.async_wait([this](const asio::error_code& ec) {
            if (ec) return;
            const TimeNs now = cfg.clock();
            if (const std::uint32_t s = live_session(); s && report_from > 0) {
                ReceiverReport rr;
                rr.bytes = report_bytes;
                rr.interval_ns = std::clamp<TimeNs>(now - report_from, 1, 10'000'000'000);
                // The smallest: a queue delays every frame, jitter only some.
                if (!report_delays.empty()) {
                    const auto smallest = *std::min_element(report_delays.begin(), report_delays.end());
                    rr.delay_ns = std::clamp(smallest.first, -ReceiverReport::kMaxDelayMagnitude,
                                             ReceiverReport::kMaxDelayMagnitude);
                    rr.frame_send_ns = smallest.second;
                }
                // Lost, not late: the reassembler counts a completed frame's missing
                // fragments once its late ones have had time to come.
                reassembler.expire(now);
                const auto& c = reassembler.counters();
                rr.fragments_ended = std::uint32_t(std::min<std::uint64_t>(c.ended_fragments - report_ended, 0xffffffffu));
                rr.fragments_missing =
                    std::uint32_t(std::min<std::uint64_t>(c.missing_fragments - report_missing, rr.fragments_ended));
                Header h;
                h.session = s;
                h.seq = ++report_seq;
                std::vector<std::uint8_t> out;
                encode(h, rr, out);
                frames.event("receiver reports sent");
                sender.send(std::move(out));
            }
            report_bytes = 0;
            report_delays.clear();
            report_ended = reassembler.counters().ended_fragments;
            report_missing = reassembler.counters().missing_fragments;
            report_from = now;
            report();
        });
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
        std::uint32_t s;
        {
            std::lock_guard<std::mutex> lk(mu);
            s = session;
        }
        Header h;
        Message m;
        if (!detail::accept_datagram(rx_buf.data(), n, rx_from, s, h, m, malformed, log, "operator")) return;
        auto* fragment = std::get_if<FrameFragment>(&m);
        auto* recovery = std::get_if<FrameRecovery>(&m);
        if (fragment || recovery) {
            frames.packet(n);
            report_bytes += n;
            const auto before = reassembler.counters();
            auto whole = fragment ? reassembler.add(*fragment, now) : reassembler.add(*recovery, now);
            const auto& after = reassembler.counters();
            if (after.recovered > before.recovered) frames.event("rebuilt by error correction");
            if (after.unneeded_recovery > before.unneeded_recovery) frames.event("recovery blocks unneeded");
            if (after.unneeded_fragments > before.unneeded_fragments) frames.event("fragments after their frame was rebuilt");
            if (after.stale > before.stale) frames.drop("stale");
            if (after.duplicate_fragments > before.duplicate_fragments) frames.drop("duplicate fragment");
            if (after.inconsistent > before.inconsistent) frames.drop("inconsistent fragments");
            if (after.evicted > before.evicted) frames.drop("incomplete (evicted)");
            if (after.timed_out > before.timed_out) frames.drop("incomplete (timed out)");
            if (after.oversized > before.oversized) frames.drop("oversized");
            if (!whole) return;
            FrameMessage fm;
            const DecodeStatus fs = decode_frame(whole->data(), whole->size(), fm);
            if (fs != DecodeStatus::Ok) {
                frames.drop(std::string("bad frame: ") + decode_status_name(fs));
                log.warn("frame-bad", "operator: dropped a frame: {}", decode_status_name(fs));
                return;
            }
            // Raw clocks, not the offset estimate: see ReceiverReport::delay_ns. (A stamp from
            // far away must not overflow.)
            if (TimeNs d; !__builtin_sub_overflow(reassembler.last_completed_first_ns(), fm.send_time_ns, &d))
                report_delays.emplace_back(d, fm.send_time_ns);
            std::unique_lock<std::mutex> lk(mu);
            if (decode_queue.size() >= kDecodeQueue) {
                decode_queue.pop_front();
                frames.drop("decoder behind");
            }
            decode_queue.emplace_back(std::move(fm), now);
            lk.unlock();
            cv.notify_all();
        } else if (auto* hs = std::get_if<HeadState>(&m)) {
            head_state_stats.packet(n);
            if (!state_filter.accept(h.seq)) {
                head_state_stats.drop("old or duplicate");
                return;
            }
            HeadState mapped{clock.to_operator(hs->time_ns), hs->ypr};
            head_state_stats.latency("sample->receive", now - mapped.time_ns);
            std::lock_guard<std::mutex> lk(mu);
            head_state = mapped;
            head_states.push_back(mapped);
            while (head_states.size() > 4096) head_states.pop_front();
        } else if (auto* echo = std::get_if<CommandEcho>(&m)) {
            commands.packet(n);
            if (!echo_filter.accept(h.seq)) {
                commands.drop("old or duplicate echo");
                return;
            }
            if (!clock.estimate().valid) {
                commands.drop("echo before clock sync");
                return;
            }
            const OperatorEndpoint::CommandRoundTrip rt{echo->operator_time_ns, clock.to_operator(echo->applied_ns),
                                                        clock.to_operator(echo->reached_ns)};
            commands.latency("sample->applied", rt.applied_ns - rt.sampled_ns);
            commands.latency("sample->reached", rt.reached_ns - rt.sampled_ns);
            std::lock_guard<std::mutex> lk(mu);
            echoes.push_back(rt);
            while (echoes.size() > 256) echoes.pop_front();
        } else if (auto* pong = std::get_if<ClockPong>(&m)) {
            clock_stats.packet(n);
            if (!pong_filter.accept(h.seq)) {
                clock_stats.drop("old or duplicate");
                return;
            }
            if (!clock.add(pong->t1, pong->t2, pong->t3, now)) clock_stats.drop("inconsistent");
            else clock_stats.latency("round trip", now - pong->t1 - (pong->t3 - pong->t2));
        } else {
            malformed.drop("unexpected on UDP");
        }
    }

    void decode_loop() {
        JpegCodec codec;
        std::unique_lock<std::mutex> lk(mu);
        while (true) {
            cv.wait(lk, [this] { return stopping || !decode_queue.empty(); });
            if (stopping) return;
            auto [fm, received] = std::move(decode_queue.front());
            decode_queue.pop_front();
            lk.unlock();
            std::vector<StampedFrame> out;
            for (EncodedEye& e : fm.eyes) {
                StampedFrame f;
                f.stamp = e.stamp;
                try {
                    if (e.encoding == ImageEncoding::Jpeg) {
                        // RGBA, the eye texture's own layout: its upload is then a copy
                        // (BGR needs a swizzle per pixel: 0.15 against 0.41-0.57 ms per
                        // 640x480 frame on llvmpipe, docs/performance.md).
                        f.image = std::make_shared<Image>(
                            codec.decode(e.data.data(), e.data.size(), e.width, e.height, PixelFormat::Rgba8));
                        auto enc = std::make_shared<EncodedImage>();
                        enc->bytes = std::move(e.data);  // kept for recordings: no re-encode
                        f.encoded = std::move(enc);
                    } else {
                        auto img = std::make_shared<Image>(e.width, e.height, PixelFormat::Bgr8);
                        img->pixels = std::move(e.data);
                        f.image = img;
                    }
                } catch (const Error& err) {
                    frames.drop("undecodable image");
                    log.warn("jpeg", "operator: dropped an image: {}", err.what());
                    continue;
                }
                if (!e.depth_data.empty()) {
                    // A range image that does not inflate is dropped, not the frame: the
                    // frame is spliced on the sphere (docs/depth.md).
                    try {
                        f.depth = std::make_shared<DepthImage>(
                            decode_depth(e.depth_data.data(), e.depth_data.size(), e.depth_width, e.depth_height));
                    } catch (const Error& err) {
                        frames.event("undecodable range image (spliced without)");
                        log.warn("depth", "operator: a frame's range image is unusable, splicing it on the sphere: {}",
                                 err.what());
                    }
                }
                const TimeNs decoded = cfg.clock();
                const TimeNs capture = clock.to_operator(e.stamp.capture_time_ns);
                const TimeNs sent = clock.to_operator(fm.send_time_ns);
                f.stamp.capture_time_ns = capture;
                f.times = {sent, received, decoded};
                if (clock.estimate().valid && decoded - capture > cfg.max_frame_age_ns) {
                    frames.drop("late");
                    continue;
                }
                frames.latency("capture->send", fm.send_time_ns - e.stamp.capture_time_ns);
                frames.latency("send->receive", received - sent);
                frames.latency("receive->decoded", decoded - received);
                frames.latency("capture->decoded", decoded - capture);
                out.push_back(std::move(f));
            }
            lk.lock();
            for (auto& f : out) {
                auto& q = ready[int(f.stamp.eye)];
                if (q.size() >= cfg.frame_queue) {
                    q.pop_front();
                    frames.drop("not taken in time");
                }
                q.push_back(std::move(f));
            }
            cv.notify_all();
        }
    }
};

OperatorEndpoint::OperatorEndpoint(Config cfg) : impl_(std::make_unique<Impl>(std::move(cfg))) {}
OperatorEndpoint::~OperatorEndpoint() = default;

bool OperatorEndpoint::connected() const {
    std::lock_guard<std::mutex> lk(impl_->mu);
    return impl_->is_connected;
}

bool OperatorEndpoint::wait_connected(TimeNs timeout) const {
    std::unique_lock<std::mutex> lk(impl_->mu);
    return impl_->cv.wait_for(lk, std::chrono::nanoseconds(timeout), [this] { return impl_->is_connected; });
}

std::uint16_t OperatorEndpoint::udp_port() const { return impl_->udp_rx.local_endpoint().port(); }

std::optional<RobotDescription> OperatorEndpoint::description() const {
    std::lock_guard<std::mutex> lk(impl_->mu);
    return impl_->desc;
}

void OperatorEndpoint::send_head_command(const YprDeg& target, TimeNs sampled_ns) {
    Impl& I = *impl_;
    HeadCommand c{sampled_ns >= 0 ? sampled_ns : I.cfg.clock(), target};
    const std::uint32_t s = I.live_session();
    if (!s) {
        I.commands.drop("not connected");
        return;
    }
    Header h;
    h.session = s;
    h.seq = ++I.command_seq;
    std::vector<std::uint8_t> out;
    encode(h, c, out);
    I.commands.packet(out.size());
    I.sender.send(std::move(out));
}

void OperatorEndpoint::send_control(ControlCommand cmd) {
    Impl& I = *impl_;
    asio::post(I.io, [&I, cmd] {
        const std::uint32_t s = I.live_session();
        if (!s) {
            I.control.drop("not connected");
            return;
        }
        Header h;
        h.session = s;
        std::vector<std::uint8_t> out;
        encode(h, Control{cmd}, out);
        asio::error_code ec;
        asio::write(I.tcp_socket, asio::buffer(out), ec);
        if (ec) I.set_disconnected(ec.message());
    });
}

std::uint64_t OperatorEndpoint::warm_ups_done() const { return impl_->warm_ups_done; }

std::vector<StampedFrame> OperatorEndpoint::take_frames() {
    std::vector<StampedFrame> out;
    std::lock_guard<std::mutex> lk(impl_->mu);
    for (auto& q : impl_->ready) {
        for (auto& f : q) out.push_back(std::move(f));
        q.clear();
    }
    std::stable_sort(out.begin(), out.end(), [](const StampedFrame& a, const StampedFrame& b) {
        return a.stamp.capture_time_ns < b.stamp.capture_time_ns;
    });
    return out;
}

bool OperatorEndpoint::wait_for_frames(TimeNs timeout) const {
    std::unique_lock<std::mutex> lk(impl_->mu);
    return impl_->cv.wait_for(lk, std::chrono::nanoseconds(timeout),
                              [this] { return !impl_->ready[0].empty() || !impl_->ready[1].empty(); });
}

std::vector<OperatorEndpoint::CommandRoundTrip> OperatorEndpoint::take_command_echoes() {
    std::lock_guard<std::mutex> lk(impl_->mu);
    std::vector<CommandRoundTrip> out(impl_->echoes.begin(), impl_->echoes.end());
    impl_->echoes.clear();
    return out;
}

std::vector<HeadState> OperatorEndpoint::take_head_states() {
    std::lock_guard<std::mutex> lk(impl_->mu);
    std::vector<HeadState> out(impl_->head_states.begin(), impl_->head_states.end());
    impl_->head_states.clear();
    return out;
}

std::optional<HeadState> OperatorEndpoint::latest_head_state() const {
    std::lock_guard<std::mutex> lk(impl_->mu);
    return impl_->head_state;
}

ClockSync::Estimate OperatorEndpoint::clock_estimate() const { return impl_->clock.estimate(); }
TimeNs OperatorEndpoint::now_ns() const { return impl_->cfg.clock(); }

EndpointStats OperatorEndpoint::stats() const {
    const Impl& I = *impl_;
    return {{I.frames.snapshot(), I.head_state_stats.snapshot(), I.commands.snapshot(), I.control.snapshot(),
             I.clock_stats.snapshot(), I.malformed.snapshot()},
            I.sender.counters()};
}

}  // namespace panoview::net
