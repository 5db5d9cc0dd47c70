#include "panoview/yarp/client.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace panoview::yarp {

namespace {

using Clock = std::chrono::steady_clock;

int ms_left(Clock::time_point deadline) {
    const auto left = std::chrono::duration_cast<Ms>(deadline - Clock::now()).count();
    return left < 0 ? 0 : int(left);
}

bool wait_fd(int fd, short events, Clock::time_point deadline) {
    pollfd p{fd, events, 0};
    while (true) {
        const int r = ::poll(&p, 1, ms_left(deadline));
        if (r > 0) return true;
        if (r == 0) return false;
        if (errno != EINTR) return false;
    }
}

std::string errno_text() { return std::strerror(errno); }

}  // namespace

// ---- TcpStream ------------------------------------------------------------------------

TcpStream TcpStream::connect(const std::string& host, int port, Ms timeout) {
    const std::string peer = host + ":" + std::to_string(port);
    addrinfo hints{}, *res = nullptr;
    hints.ai_family = AF_INET;
    hints.ai_socktype = SOCK_STREAM;
    if (::getaddrinfo(host.c_str(), std::to_string(port).c_str(), &hints, &res) != 0 || !res)
        throw Error("yarp tcp " + peer, "cannot resolve the host");
    const int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
    if (fd < 0) {
        ::freeaddrinfo(res);
        throw Error("yarp tcp " + peer, "socket: " + errno_text());
    }
    TcpStream s(fd, peer);
    const int r = ::connect(fd, res->ai_addr, res->ai_addrlen);
    ::freeaddrinfo(res);
    if (r != 0 && errno != EINPROGRESS) throw Error("yarp tcp " + peer, "connect: " + errno_text());
    if (r != 0) {
        if (!wait_fd(fd, POLLOUT, Clock::now() + timeout)) throw Error("yarp tcp " + peer, "connect timed out");
        int err = 0;
        socklen_t len = sizeof err;
        ::getsockopt(fd, SOL_SOCKET, SO_ERROR, &err, &len);
        if (err) throw Error("yarp tcp " + peer, std::string("connect: ") + std::strerror(err));
    }
    const int one = 1;
    ::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);  // commands are small and urgent
    return s;
}

TcpStream& TcpStream::operator=(TcpStream&& o) noexcept {
    if (this != &o) {
        close();
        fd_ = o.fd_;
        peer_ = std::move(o.peer_);
        o.fd_ = -1;
    }
    return *this;
}

TcpStream::~TcpStream() { close(); }

void TcpStream::close() {
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
}

void TcpStream::write_all(const std::vector<std::uint8_t>& b, Ms timeout) {
    const auto deadline = Clock::now() + timeout;
    std::size_t done = 0;
    while (done < b.size()) {
        const ssize_t n = ::send(fd_, b.data() + done, b.size() - done, MSG_NOSIGNAL);
        if (n > 0) {
            done += std::size_t(n);
            continue;
        }
        if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR)) {
            if (!wait_fd(fd_, POLLOUT, deadline)) throw Error("yarp tcp " + peer_, "write stalled");
            continue;
        }
        throw Error("yarp tcp " + peer_, "write: " + errno_text());
    }
}

std::size_t TcpStream::read_some(std::uint8_t* p, std::size_t n, Ms timeout) {
    const auto deadline = Clock::now() + timeout;
    while (true) {
        const ssize_t r = ::recv(fd_, p, n, 0);
        if (r > 0) return std::size_t(r);
        if (r == 0) throw Error("yarp tcp " + peer_, "closed by the peer");
        if (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR) {
            if (!wait_fd(fd_, POLLIN, deadline)) throw Error("yarp tcp " + peer_, "read timed out");
            continue;
        }
        throw Error("yarp tcp " + peer_, "read: " + errno_text());
    }
}

void TcpStream::read_exact(std::uint8_t* p, std::size_t n, Ms timeout) {
    const auto deadline = Clock::now() + timeout;
    for (std::size_t done = 0; done < n;) done += read_some(p + done, n - done, Ms(std::max(1, ms_left(deadline))));
}

std::string TcpStream::read_until(const std::string& marker, Ms timeout, std::size_t max_bytes) {
    const auto deadline = Clock::now() + timeout;
    std::string s;
    std::uint8_t buf[512];
    while (s.find(marker) == std::string::npos) {
        if (s.size() > max_bytes) throw Error("yarp tcp " + peer_, "no '" + marker + "' in " + std::to_string(s.size()) + " bytes");
        const std::size_t n = read_some(buf, sizeof buf, Ms(std::max(1, ms_left(deadline))));
        s.append(reinterpret_cast<const char*>(buf), n);
    }
    return s;
}

// ---- TcpListener ---------------------------------------------------------------------

TcpListener::TcpListener(const std::string& host, int port) {
    fd_ = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
    if (fd_ < 0) throw Error("yarp listen", "socket: " + errno_text());
    const int one = 1;
    ::setsockopt(fd_, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(std::uint16_t(port));
    if (::inet_pton(AF_INET, host.c_str(), &a.sin_addr) != 1) throw Error("yarp listen", "'" + host + "' is not an IPv4 address");
    if (::bind(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 || ::listen(fd_, 8) != 0) {
        const std::string e = errno_text();
        ::close(fd_);
        throw Error("yarp listen " + host + ":" + std::to_string(port), e);
    }
    socklen_t len = sizeof a;
    ::getsockname(fd_, reinterpret_cast<sockaddr*>(&a), &len);
    port_ = ntohs(a.sin_port);
}

TcpListener::~TcpListener() {
    if (fd_ >= 0) ::close(fd_);
}

std::optional<TcpStream> TcpListener::accept(Ms timeout) {
    if (!wait_fd(fd_, POLLIN, Clock::now() + timeout)) return std::nullopt;
    sockaddr_in a{};
    socklen_t len = sizeof a;
    const int fd = ::accept4(fd_, reinterpret_cast<sockaddr*>(&a), &len, SOCK_CLOEXEC | SOCK_NONBLOCK);
    if (fd < 0) return std::nullopt;
    char ip[INET_ADDRSTRLEN] = "?";
    ::inet_ntop(AF_INET, &a.sin_addr, ip, sizeof ip);
    return TcpStream(fd, std::string(ip) + ":" + std::to_string(ntohs(a.sin_port)));
}

// ---- NameServer ------------------------------------------------------------------------

NameServer NameServer::from_config() {
    if (const auto c = read_yarp_conf()) return NameServer(c->host, c->port);
    return NameServer("127.0.0.1", 10000);
}

std::string NameServer::command(const std::string& text) const {
    try {
        TcpStream s = TcpStream::connect(host_, port_, timeout_);
        const std::vector<std::uint8_t> b(text.begin(), text.end());
        s.write_all(b, timeout_);
        return s.read_until("*** end of message", timeout_);
    } catch (const Error& e) {
        throw Error("yarp name server " + address(), e.what());
    }
}

std::optional<Contact> NameServer::query(const std::string& port) const {
    const std::string reply = command(ns_query_text(port));
    try {
        return parse_ns_reply(reply);
    } catch (const Error& e) {
        throw Error("yarp name server " + address(), e.what());
    }
}

void NameServer::register_port(const std::string& port, const std::string& host, int tcp_port) const {
    const auto c = parse_ns_reply(command(ns_register_text(port, host, tcp_port)));
    if (!c || c->port != tcp_port) throw Error("yarp name server " + address(), "did not register " + port);
}

void NameServer::unregister_port(const std::string& port) const { command(ns_unregister_text(port)); }

// ---- PortReader ------------------------------------------------------------------------

PortReader::PortReader(NameServer ns, Options o, OnMessage on_message, OnEvent on_event)
    : ns_(std::move(ns)), o_(std::move(o)), on_message_(std::move(on_message)), on_event_(std::move(on_event)) {
    if (o_.mode == Mode::Listen) listener_ = std::make_unique<TcpListener>(o_.listen_host, 0);
    thread_ = std::thread([this] { run(); });
}

PortReader::~PortReader() {
    stop_ = true;
    thread_.join();
    if (o_.mode == Mode::Listen) {
        try {
            ns_.unregister_port(o_.local);
        } catch (const Error&) {
            // the name server may be gone already; nothing to undo then
        }
    }
}

void PortReader::serve(TcpStream& s, bool acks) {
    MessageReader reader(o_.max_message);
    std::vector<std::uint8_t> buf(1 << 16);
    const auto ack = encode_yarp_int(0);
    auto last = Clock::now();
    while (!stop_) {
        std::size_t n = 0;
        try {
            n = s.read_some(buf.data(), buf.size(), Ms(200));
        } catch (const Error& e) {
            if (std::string(e.what()).find("timed out") == std::string::npos) throw;
            if (Clock::now() - last > o_.stall) throw Error("yarp " + o_.remote, "stalled: nothing for " + std::to_string(o_.stall.count()) + " ms");
            continue;
        }
        reader.feed(buf.data(), n);
        while (auto m = reader.next()) {
            last = Clock::now();
            if (acks) s.write_all(ack, Ms(1000));
            if (m->command.key == 'q') throw Error("yarp " + o_.remote, "the port closed the connection");
            ++messages_;
            if (on_message_) on_message_(std::move(*m));
        }
    }
}

void PortReader::run() {
    Ms backoff = o_.backoff_min;
    bool registered = false;
    while (!stop_) {
        try {
            if (o_.mode == Mode::Reverse) {
                const auto c = ns_.query(o_.remote);
                if (!c) throw Error("yarp " + o_.remote, "is not registered with the name server " + ns_.address());
                TcpStream s = TcpStream::connect(c->host, c->port, Ms(2000));
                s.write_all(encode_connection_header(o_.carrier, o_.local), Ms(1000));
                std::uint8_t reply[8];
                s.read_exact(reply, 8, Ms(2000));
                if (!parse_yarp_int(reply)) throw Error("yarp " + o_.remote, "answered the connection header with something else");
                s.write_all(encode_message(PortCommand{'r', ""}, {}), Ms(1000));
                connected_ = true;
                if (on_event_) on_event_(false, "reading " + o_.remote + " at " + s.peer() + " (reverse connection)");
                backoff = o_.backoff_min;
                serve(s, o_.carrier == Carrier::Tcp);
            } else {
                if (!registered) {
                    ns_.register_port(o_.local, o_.listen_host, listener_->port());
                    registered = true;
                    if (on_event_) on_event_(false, "registered " + o_.local + " at " + o_.listen_host + ":" + std::to_string(listener_->port()) +
                                             "; connect it with: yarp connect " + o_.remote + " " + o_.local);
                }
                auto s = listener_->accept(Ms(200));
                if (!s) continue;
                std::uint8_t head[12];
                s->read_exact(head, 12, Ms(2000));
                const auto carrier = parse_carrier(head);
                if (!carrier) throw Error("yarp " + o_.local, "a connection that is not tcp or fast_tcp");
                const std::uint32_t name_len = std::uint32_t(head[8]) | std::uint32_t(head[9]) << 8 |
                                               std::uint32_t(head[10]) << 16 | std::uint32_t(head[11]) << 24;
                if (name_len == 0 || name_len > 1024) throw Error("yarp " + o_.local, "sender name length is absurd");
                std::vector<std::uint8_t> name(name_len);
                s->read_exact(name.data(), name_len, Ms(2000));
                s->write_all(encode_yarp_int(listener_->port()), Ms(1000));
                connected_ = true;
                const std::string sender(name.begin(), name.end() - 1);
                if (on_event_) on_event_(false, "connected from " + sender + " (" + s->peer() + ")");
                backoff = o_.backoff_min;
                serve(*s, *carrier == Carrier::Tcp);
            }
        } catch (const std::exception& e) {
            connected_ = false;
            if (stop_) break;
            ++reconnects_;
            if (on_event_) on_event_(true, std::string(e.what()) + "; retrying in " + std::to_string(backoff.count()) + " ms");
            const auto until = Clock::now() + backoff;
            while (!stop_ && Clock::now() < until) std::this_thread::sleep_for(Ms(20));
            backoff = std::min(o_.backoff_max, backoff * 2);
        }
    }
    connected_ = false;
}

// ---- PortWriter ------------------------------------------------------------------------

void PortWriter::ensure_connected() {
    if (stream_) return;
    if (Clock::now() < retry_at_) throw Error("yarp " + o_.remote, "waiting to reconnect");
    try {
        const auto c = ns_.query(o_.remote);
        if (!c) throw Error("yarp " + o_.remote, "is not registered with the name server " + ns_.address());
        TcpStream s = TcpStream::connect(c->host, c->port, o_.timeout);
        s.write_all(encode_connection_header(o_.carrier, o_.local), o_.timeout);
        std::uint8_t reply[8];
        s.read_exact(reply, 8, o_.timeout);
        if (!parse_yarp_int(reply)) throw Error("yarp " + o_.remote, "answered the connection header with something else");
        stream_ = std::move(s);
        backoff_ = Ms(0);
        ++connections_;
    } catch (const Error&) {
        backoff_ = std::min(o_.backoff_max, backoff_.count() ? backoff_ * 2 : Ms(200));
        retry_at_ = Clock::now() + backoff_;
        throw;
    }
}

bool PortWriter::write(const std::vector<std::uint8_t>& payload, std::string* why) {
    try {
        ensure_connected();
        stream_->write_all(encode_message(PortCommand{'D', ""}, {payload}), o_.timeout);
        if (o_.carrier == Carrier::Tcp) {
            std::uint8_t ack[8];
            stream_->read_exact(ack, 8, o_.timeout);
            if (parse_yarp_int(ack) != 0) throw Error("yarp " + o_.remote, "answered a message with something other than an ack");
        }
        return true;
    } catch (const Error& e) {
        if (stream_) {
            stream_.reset();
            backoff_ = std::min(o_.backoff_max, backoff_.count() ? backoff_ * 2 : Ms(200));
            retry_at_ = Clock::now() + backoff_;
        }
        if (why) *why = e.what();
        return false;
    }
}

List PortWriter::call(const std::vector<std::uint8_t>& request, WireVersion v) {
    ensure_connected();
    try {
        stream_->write_all(encode_message(PortCommand{'d', ""}, {request}), o_.timeout);
        // The reply is a bare bottle, then the ack.
        std::vector<std::uint8_t> got;
        std::uint8_t buf[4096];
        while (true) {
            const std::size_t n = stream_->read_some(buf, sizeof buf, o_.timeout);
            got.insert(got.end(), buf, buf + n);
            std::size_t used = 0;
            try {
                List reply = decode_bottle_prefix(got.data(), got.size(), v, used);
                if (got.size() >= used + 8 || o_.carrier != Carrier::Tcp) return reply;
            } catch (const Error& e) {
                if (std::string(e.what()).find("truncated") == std::string::npos) throw;
            }
            if (got.size() > (1u << 20)) throw Error("yarp " + o_.remote, "RPC reply too large");
        }
    } catch (const Error&) {
        stream_.reset();
        throw;
    }
}

}  // namespace panoview::yarp
