#pragma once
// YARP over real TCP sockets (POSIX, with poll() timeouts so nothing blocks forever):
// the name server, reading an output port (by a reverse connection, or by registering a
// listening port that YARP connects to), writing to an input port, and RPC. Readers run
// their own thread, reconnect with back-off when a port disappears, stalls or sends
// garbage, and report through a callback (the caller rate-limits its logging).
#include <atomic>
#include <chrono>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "panoview/yarp/protocol.hpp"

namespace panoview::yarp {

using Ms = std::chrono::milliseconds;

/// A connected TCP stream; every call has a deadline. Throws yarp::Error naming the peer.
class TcpStream {
public:
    static TcpStream connect(const std::string& host, int port, Ms timeout);
    explicit TcpStream(int fd, std::string peer) : fd_(fd), peer_(std::move(peer)) {}
    TcpStream(TcpStream&& o) noexcept : fd_(o.fd_), peer_(std::move(o.peer_)) { o.fd_ = -1; }
    TcpStream& operator=(TcpStream&& o) noexcept;
    ~TcpStream();
    void write_all(const std::vector<std::uint8_t>& b, Ms timeout);
    /// Some bytes (at least one), or throws on timeout, EOF ("closed") or error.
    std::size_t read_some(std::uint8_t* p, std::size_t n, Ms timeout);
    void read_exact(std::uint8_t* p, std::size_t n, Ms timeout);
    /// Text up to and including `marker` (bounded).
    std::string read_until(const std::string& marker, Ms timeout, std::size_t max_bytes = 1 << 16);
    void close();
    const std::string& peer() const { return peer_; }
    bool open() const { return fd_ >= 0; }

private:
    int fd_ = -1;
    std::string peer_;
};

class TcpListener {
public:
    /// Port 0 picks a free one.
    TcpListener(const std::string& host, int port);
    ~TcpListener();
    int port() const { return port_; }
    /// A connection within the timeout, or nullopt.
    std::optional<TcpStream> accept(Ms timeout);

private:
    int fd_ = -1;
    int port_ = 0;
};

class NameServer {
public:
    NameServer(std::string host, int port, Ms timeout = Ms(2000)) : host_(std::move(host)), port_(port), timeout_(timeout) {}
    /// The name server from yarp.conf, else 127.0.0.1:10000.
    static NameServer from_config();
    /// nullopt: not registered. Throws yarp::Error when the server is down or answers garbage.
    std::optional<Contact> query(const std::string& port) const;
    void register_port(const std::string& port, const std::string& host, int tcp_port) const;
    void unregister_port(const std::string& port) const;
    std::string address() const { return host_ + ":" + std::to_string(port_); }

private:
    std::string command(const std::string& text) const;
    std::string host_;
    int port_;
    Ms timeout_;
};

/// Reads an output port (a camera, a state:o) on its own thread.
class PortReader {
public:
    enum class Mode {
        Reverse,  ///< connect to the output port and send '~r' (needs nothing registered)
        Listen,   ///< register `local` with the name server and accept YARP's connections
    };
    struct Options {
        std::string remote;              ///< e.g. /icub/cam/left
        std::string local;               ///< our name, e.g. /panoview/cam/left:i
        Mode mode = Mode::Reverse;
        Carrier carrier = Carrier::Tcp;
        std::string listen_host = "127.0.0.1";  ///< Listen mode: the address registered
        Ms stall = Ms(3000);             ///< no message for this long: reconnect
        Ms backoff_min = Ms(200), backoff_max = Ms(5000);
        std::size_t max_message = 64u << 20;
    };
    using OnMessage = std::function<void(Message&&)>;
    /// Called on the reader's thread for every event worth a log line: `problem` false for
    /// "reading ... at ..." and the like, true for "...; retrying in 400 ms". May be empty.
    using OnEvent = std::function<void(bool problem, const std::string&)>;
    PortReader(NameServer ns, Options o, OnMessage on_message, OnEvent on_event = {});
    ~PortReader();  ///< stops the thread, unregisters in Listen mode
    bool connected() const { return connected_; }
    std::uint64_t messages() const { return messages_; }
    std::uint64_t reconnects() const { return reconnects_; }

private:
    void run();
    void serve(TcpStream& s, bool acks);
    NameServer ns_;
    Options o_;
    OnMessage on_message_;
    OnEvent on_event_;
    std::atomic<bool> stop_{false}, connected_{false};
    std::atomic<std::uint64_t> messages_{0}, reconnects_{0};
    std::unique_ptr<TcpListener> listener_;
    std::thread thread_;
};

/// Writes to an input port (command:i): connects lazily, reconnects on failure, and
/// never blocks the caller for longer than the timeout. With tcp it reads the acks.
class PortWriter {
public:
    struct Options {
        std::string remote;  ///< e.g. /icub/head/command:i
        std::string local;   ///< our name
        Carrier carrier = Carrier::Tcp;
        Ms timeout = Ms(500);
        Ms backoff_max = Ms(5000);
    };
    PortWriter(NameServer ns, Options o) : ns_(std::move(ns)), o_(std::move(o)) {}
    /// One data message. False (with `why`) when it could not be delivered; a later call
    /// reconnects (after the back-off).
    bool write(const std::vector<std::uint8_t>& payload, std::string* why = nullptr);
    /// RPC ('d'): the reply bottle. Throws yarp::Error.
    List call(const std::vector<std::uint8_t>& request, WireVersion v);
    bool connected() const { return stream_.has_value(); }
    /// Connections made so far: a change means the port was reached anew (a restarted
    /// device, whose state, such as its joints' control modes, starts over).
    std::uint64_t connections() const { return connections_; }

private:
    void ensure_connected();
    NameServer ns_;
    Options o_;
    std::optional<TcpStream> stream_;
    std::chrono::steady_clock::time_point retry_at_{};
    Ms backoff_{0};
    std::size_t unacked_ = 0;
    std::uint64_t connections_ = 0;
};

}  // namespace panoview::yarp
