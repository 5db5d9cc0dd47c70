#pragma once
// Pieces both endpoints use (private to net/).
#include <spdlog/spdlog.h>

#include <asio.hpp>
#include <chrono>
#include <map>
#include <mutex>
#include <string>

#include "panoview/core/error.hpp"
#include "panoview/core/log_limiter.hpp"
#include "panoview/net/endpoints.hpp"

namespace panoview::net::detail {

/// At most one log line per key per second; the next line says how many were folded.
class RateLimitedLog {
public:
    template <typename... Args>
    void warn(const std::string& key, fmt::format_string<Args...> f, Args&&... args) {
        std::uint64_t suppressed = 0;
        if (!limit_.admit(key, monotonic_now_ns(), &suppressed)) return;
        const std::string msg = fmt::format(f, std::forward<Args>(args)...);
        if (suppressed)
            spdlog::warn("{} (and {} more like it)", msg, suppressed);
        else
            spdlog::warn("{}", msg);
    }

private:
    LogLimiter limit_{1'000'000'000};
};

/// Sends datagrams through the emulated link to a peer that may change or vanish.
class UdpSender {
public:
    UdpSender(asio::io_context& io, const LinkConfig& link)
        : socket_(io), emulator_(link, [this](const std::vector<std::uint8_t>& d) { deliver(d); }) {}
    void open(const asio::ip::udp& proto) {
        std::lock_guard<std::mutex> lk(mu_);
        if (!socket_.is_open()) socket_.open(proto);
    }
    void set_peer(std::optional<asio::ip::udp::endpoint> peer) {
        std::lock_guard<std::mutex> lk(mu_);
        peer_ = peer;
        if (peer_ && !socket_.is_open()) socket_.open(peer_->protocol());
    }
    bool has_peer() const {
        std::lock_guard<std::mutex> lk(mu_);
        return peer_.has_value();
    }
    void send(std::vector<std::uint8_t> d) { emulator_.submit(std::move(d)); }
    LinkEmulator::Counters counters() const { return emulator_.counters(); }
    void close() {
        std::lock_guard<std::mutex> lk(mu_);
        asio::error_code ec;
        socket_.close(ec);
    }

private:
    void deliver(const std::vector<std::uint8_t>& d) {
        std::lock_guard<std::mutex> lk(mu_);
        if (!peer_ || !socket_.is_open()) return;
        asio::error_code ec;  // a full buffer or unreachable peer loses the datagram, as UDP does
        socket_.send_to(asio::buffer(d), *peer_, 0, ec);
    }
    mutable std::mutex mu_;
    asio::ip::udp::socket socket_;
    std::optional<asio::ip::udp::endpoint> peer_;
    LinkEmulator emulator_;  // last: its thread stops before the socket goes
};

/// A stereo pair is a burst of a few hundred datagrams: ask for a receive buffer that
/// holds several (the kernel caps it at net.core.rmem_max; docs/network.md).
inline void enlarge_receive_buffer(asio::ip::udp::socket& s) {
    asio::error_code ec;
    s.set_option(asio::socket_base::receive_buffer_size(8 << 20), ec);
    asio::socket_base::receive_buffer_size got;
    s.get_option(got, ec);
    if (!ec && got.value() < (1 << 20))
        spdlog::warn("net: UDP receive buffer is only {} KiB (raise net.core.rmem_max); bursts may be lost",
                     got.value() / 1024);
}

/// The common gate of every received datagram: it decodes, and belongs to the current
/// session. Anything else is counted in `malformed` by reason (and logged, rate-limited).
inline bool accept_datagram(const std::uint8_t* p, std::size_t n, const asio::ip::udp::endpoint& from,
                            std::uint32_t session, Header& h, Message& m, ChannelStats& malformed,
                            RateLimitedLog& log, const char* who) {
    const DecodeStatus st = decode(p, n, h, m);
    if (st != DecodeStatus::Ok) {
        malformed.drop(decode_status_name(st));
        log.warn(std::string("udp-") + decode_status_name(st), "{}: dropped a datagram from {}: {}", who,
                 from.address().to_string(), decode_status_name(st));
        return false;
    }
    if (session == 0 || h.session != session) {
        malformed.drop("wrong session");
        return false;
    }
    return true;
}

inline asio::ip::address resolve_host(const std::string& host) {
    asio::error_code ec;
    const auto a = asio::ip::make_address(host == "localhost" ? "127.0.0.1" : host, ec);
    if (ec) throw Error("net", "'" + host + "' is not an IP address (" + ec.message() + ")");
    return a;
}

inline std::uint32_t random_session() {
    static std::mt19937 rng(std::random_device{}());
    std::uint32_t s = 0;
    while (s == 0) s = rng();
    return s;
}

}  // namespace panoview::net::detail
