// The robot side as a YARP client against a fake YARP world on loopback, built from the
// real captures: a name server, camera and head-state output ports, the head's
// command:i and RPC ports. Checks registration, reverse and pushed connections,
// stamping by interpolated encoders, the commands' bytes and limits, the watchdog
// stopping the stream, reconnection, and bad input.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <condition_variable>
#include <map>
#include <mutex>
#include <set>
#include <thread>

#include "capture.hpp"
#include "panoview/robot/icub_kinematics.hpp"
#include "panoview/robot/yarp_robot.hpp"
#include "panoview/yarp/client.hpp"

using namespace panoview;
using namespace panoview::yarp;

namespace {

// Reads a connection header ('Y' 'A' spec 'R' 'P', name length, name) and answers with
// the port number, as a YARP port does; returns header and name bytes.
std::vector<std::uint8_t> accept_connection(TcpStream& s, int port) {
    std::vector<std::uint8_t> h(12);
    s.read_exact(h.data(), 12, Ms(1000));
    const std::uint32_t len = h[8] | h[9] << 8;
    h.resize(12 + len);
    s.read_exact(h.data() + 12, len, Ms(1000));
    s.write_all(encode_yarp_int(port), Ms(1000));
    return h;
}

TimeNs wall_ns() {
    return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch()).count();
}

// The name server: text commands, a registry, and a switch to answer garbage.
class FakeNameServer {
public:
    FakeNameServer() : l_("127.0.0.1", 0), t_([this] { run(); }) {}
    ~FakeNameServer() {
        stop_ = true;
        t_.join();
    }
    int port() const { return l_.port(); }
    void add(const std::string& name, int port) {
        std::lock_guard<std::mutex> lk(mu_);
        reg_[name] = port;
    }
    void remove(const std::string& name) {
        std::lock_guard<std::mutex> lk(mu_);
        reg_.erase(name);
    }
    std::vector<std::string> log() const {
        std::lock_guard<std::mutex> lk(mu_);
        return log_;
    }
    std::atomic<bool> garbage{false};

private:
    void run() {
        while (!stop_) {
            auto s = l_.accept(Ms(50));
            if (!s) continue;
            try {
                const std::string line = s->read_until("\n", Ms(1000));
                std::istringstream w(line);
                std::string ns, cmd, name, carrier, host;
                int port = 0;
                w >> ns >> cmd >> name;
                std::string reply;
                {
                    std::lock_guard<std::mutex> lk(mu_);
                    log_.push_back(line.substr(0, line.size() - 1));
                    if (cmd == "register" && (w >> carrier >> host >> port)) reg_[name] = port;
                    if (cmd == "unregister") reg_.erase(name);
                    if (reg_.count(name) && cmd != "unregister")
                        reply = "registration name " + name + " ip 127.0.0.1 port " + std::to_string(reg_[name]) + " type tcp\r\n";
                }
                reply += "*** end of message\r\n";
                if (garbage) reply = "HTTP/1.0 500 nonsense\r\n\r\n";
                s->write_all({reply.begin(), reply.end()}, Ms(1000));
            } catch (const Error&) {
            }
        }
    }
    TcpListener l_;
    mutable std::mutex mu_;
    std::map<std::string, int> reg_;
    std::vector<std::string> log_;
    std::atomic<bool> stop_{false};
    std::thread t_;
};

// An output port (camera or state:o) that serves reverse connections: header, '~r', then
// a message from `make` every `period`, reading the client's acks.
class FakeOutputPort {
public:
    using Make = std::function<std::vector<std::uint8_t>(std::int64_t seq)>;
    FakeOutputPort(FakeNameServer& ns, std::string name, Ms period, Make make)
        : ns_(ns), name_(std::move(name)), period_(period), make_(std::move(make)), l_(std::make_unique<TcpListener>("127.0.0.1", 0)) {
        ns_.add(name_, l_->port());
        t_ = std::thread([this] { run(); });
    }
    ~FakeOutputPort() {
        stop_ = true;
        t_.join();
    }
    std::atomic<int> connections{0};
    std::atomic<std::int64_t> sent{0};
    std::atomic<std::uint64_t> acks{0};
    std::atomic<bool> drop_connection{false};
    std::atomic<bool> stall{false};  ///< keep the connection, send nothing

private:
    void run() {
        while (!stop_) {
            auto s = l_->accept(Ms(50));
            if (!s) continue;
            try {
                accept_connection(*s, l_->port());
                MessageReader r;
                std::uint8_t buf[256];
                while (true) {
                    r.feed(buf, s->read_some(buf, sizeof buf, Ms(1000)));
                    if (auto m = r.next()) {
                        if (m->command.key != 'r') throw Error("fake", "expected ~r");
                        break;
                    }
                }
                s->write_all(encode_yarp_int(0), Ms(1000));
                ++connections;
                drop_connection = false;
                while (!stop_ && !drop_connection) {
                    if (stall) {
                        std::this_thread::sleep_for(Ms(10));
                        continue;
                    }
                    s->write_all(make_(sent++), Ms(1000));
                    std::uint8_t ack[8];
                    s->read_exact(ack, 8, Ms(1000));
                    ++acks;
                    std::this_thread::sleep_for(period_);
                }
            } catch (const Error&) {
            }
        }
    }
    FakeNameServer& ns_;
    std::string name_;
    Ms period_;
    Make make_;
    std::unique_ptr<TcpListener> l_;
    std::atomic<bool> stop_{false};
    std::thread t_;
};

// The head's input ports: command:i stores every message's bytes; rpc answers [ok] (or,
// with `refuse`, [fail]) and keeps the requests.
class FakeInputPort {
public:
    FakeInputPort(FakeNameServer& ns, std::string name) : l_("127.0.0.1", 0) {
        ns.add(name, l_.port());
        t_ = std::thread([this] { run(); });
    }
    ~FakeInputPort() {
        stop_ = true;
        t_.join();
    }
    std::vector<std::vector<std::uint8_t>> messages() const {
        std::lock_guard<std::mutex> lk(mu_);
        return raw_;
    }
    std::vector<std::uint8_t> header() const {
        std::lock_guard<std::mutex> lk(mu_);
        return header_;
    }
    std::vector<std::vector<std::uint8_t>> rpc_requests() const {
        std::lock_guard<std::mutex> lk(mu_);
        return rpc_raw_;
    }
    std::atomic<int> rpcs{0};
    std::atomic<bool> refuse{false};

private:
    void run() {
        while (!stop_) {
            auto s = l_.accept(Ms(50));
            if (!s) continue;
            try {
                const auto h = accept_connection(*s, l_.port());
                {
                    std::lock_guard<std::mutex> lk(mu_);
                    header_ = h;
                }
                std::vector<std::uint8_t> stream;
                std::uint8_t buf[4096];
                while (!stop_) {
                    std::size_t n = 0;
                    try {
                        n = s->read_some(buf, sizeof buf, Ms(100));
                    } catch (const Error& e) {
                        if (std::string(e.what()).find("timed out") != std::string::npos) continue;
                        throw;
                    }
                    stream.insert(stream.end(), buf, buf + n);
                    MessageReader r;
                    r.feed(stream.data(), stream.size());
                    std::size_t consumed = 0;
                    // Split the stream into whole messages, keeping their exact bytes.
                    while (stream.size() - consumed >= 18) {
                        const std::size_t blocks = stream[consumed + 8], replies = stream[consumed + 9];
                        std::size_t total = 18 + 4 * (blocks + replies);
                        if (stream.size() - consumed < total) break;
                        for (std::size_t k = 0; k < blocks; ++k) {
                            const std::uint8_t* q = stream.data() + consumed + 18 + 4 * k;
                            total += std::size_t(q[0] | q[1] << 8 | q[2] << 16 | q[3] << 24);
                        }
                        if (stream.size() - consumed < total) break;
                        std::vector<std::uint8_t> msg(stream.begin() + std::ptrdiff_t(consumed), stream.begin() + std::ptrdiff_t(consumed + total));
                        consumed += total;
                        const char key = char(msg[18 + 4 * (blocks + replies) + 5]);
                        if (key == 'd') {
                            ++rpcs;
                            {
                                std::lock_guard<std::mutex> lk(mu_);
                                rpc_raw_.push_back(msg);
                            }
                            const auto ok = encode_bottle({Value{Vocab{vocab(refuse ? "fail" : "ok")}}}, WireVersion::Yarp4);
                            s->write_all(ok, Ms(1000));
                        } else {
                            std::lock_guard<std::mutex> lk(mu_);
                            raw_.push_back(msg);
                        }
                        s->write_all(encode_yarp_int(0), Ms(1000));
                    }
                    stream.erase(stream.begin(), stream.begin() + std::ptrdiff_t(consumed));
                }
            } catch (const Error&) {
            }
        }
    }
    TcpListener l_;
    mutable std::mutex mu_;
    std::vector<std::vector<std::uint8_t>> raw_, rpc_raw_;
    std::vector<std::uint8_t> header_;
    std::atomic<bool> stop_{false};
    std::thread t_;
};

// The fake frame grabber's 32x24 image from the real capture (a red line), re-encoded.
YarpImage capture_image() {
    const auto c = test::load_capture("cam_left_tcp_reverse");
    YarpImage img;
    if (c.loaded) {
        MessageReader r;
        r.feed(c.server.data() + 8, c.server.size() - 8);
        if (auto m = r.next()) return decode_image(m->payload);
    }
    img.width = 32;
    img.height = 24;
    img.pixels.assign(32 * 24 * 3, 0);
    for (int x = 0; x < 32; ++x) img.pixels[std::size_t(3 * (32 * 3 + x))] = 255;
    return img;
}

std::vector<std::uint8_t> image_message(const YarpImage& img, std::int64_t seq, TimeNs wall) {
    char text[64];
    std::snprintf(text, sizeof text, "D %lld %.15g", (long long)seq, double(wall) * 1e-9);
    const auto enc = encode_image(img);
    return encode_message(PortCommand{0, text}, {{enc.begin(), enc.begin() + 60}, {enc.begin() + 60, enc.end()}});
}

// The head's joints as a function of wall time: a yaw ramp of 10 deg/s from t0.
struct Ramp {
    TimeNs t0;
    double yaw(TimeNs t) const { return 10.0 * double(t - t0) * 1e-9; }
};

// Encoder samples on a 10 ms grid of wall time.
TimeNs encoder_grid_now() { return (wall_ns() / 10'000'000) * 10'000'000; }

// A state:o message: the joints with an envelope at wall time t.
std::vector<std::uint8_t> state_message(std::int64_t seq, TimeNs t, const std::vector<double>& q) {
    List l;
    for (double v : q) l.push_back(Value{v});
    char text[64];
    std::snprintf(text, sizeof text, "D %lld %.15g", (long long)seq, double(t) * 1e-9);
    return encode_message(PortCommand{0, text}, {encode_bottle(l, WireVersion::Yarp4)});
}

// The robot's loop for a while, as panoview robot runs it (every 5 ms), with `each` first.
void run_robot_for(robot::YarpRobot& robot, Ms d, std::vector<StampedFrame>& frames, std::vector<robot::EncoderSample>& states,
                   const std::function<void(TimeNs)>& each = {}) {
    const auto end = std::chrono::steady_clock::now() + d;
    while (std::chrono::steady_clock::now() < end) {
        const TimeNs now = monotonic_now_ns();
        if (each) each(now);
        robot.advance_to(now, frames, states);
        std::this_thread::sleep_for(Ms(5));
    }
}

}  // namespace

// A listening port: registered with the name server, YARP connects and pushes (as in the
// cam_left_tcp_push_yarp_connect capture), unregistered at the end.
TEST(YarpLoopback, ListeningPortRegistersAndReceivesPushedMessages) {
    FakeNameServer ns;
    std::atomic<int> got{0};
    {
        PortReader::Options o;
        o.remote = "/icub/cam/left";
        o.local = "/panoview/cam/left:i";
        o.mode = PortReader::Mode::Listen;
        PortReader reader(NameServer("127.0.0.1", ns.port()), o, [&](Message&& m) {
            if (m.envelope && decode_image(m.payload).width == 32) ++got;
        });
        std::optional<Contact> c;
        for (int i = 0; i < 100 && !c; ++i) {
            std::this_thread::sleep_for(Ms(10));
            c = NameServer("127.0.0.1", ns.port()).query("/panoview/cam/left:i");
        }
        ASSERT_TRUE(c);
        // Push like YARP's own output port does: header with its name, then messages.
        TcpStream s = TcpStream::connect(c->host, c->port, Ms(1000));
        s.write_all(encode_connection_header(Carrier::Tcp, "/icub/cam/left"), Ms(1000));
        std::uint8_t reply[8];
        s.read_exact(reply, 8, Ms(1000));
        EXPECT_EQ(parse_yarp_int(reply), c->port);
        const YarpImage img = capture_image();
        for (int i = 0; i < 3; ++i) {
            s.write_all(image_message(img, 13 + i, wall_ns()), Ms(1000));
            std::uint8_t ack[8];
            s.read_exact(ack, 8, Ms(1000));
            EXPECT_EQ(parse_yarp_int(ack), 0);
        }
        for (int i = 0; i < 100 && got < 3; ++i) std::this_thread::sleep_for(Ms(10));
        EXPECT_EQ(got.load(), 3);
    }
    const auto log = ns.log();
    bool reg = false, unreg = false;
    for (const auto& l : log) {
        reg |= l.rfind("NAME_SERVER register /panoview/cam/left:i tcp 127.0.0.1 ", 0) == 0;
        unreg |= l == "NAME_SERVER unregister /panoview/cam/left:i";
    }
    EXPECT_TRUE(reg);
    EXPECT_TRUE(unreg);
}

// The whole robot side: frames stamped from interpolated encoders, guarded commands in
// the captured byte layout, streaming that stops with the operator, reconnection after a
// port vanishes, and bad images and states survived.
TEST(YarpLoopback, RobotStampsFramesAndStreamsGuardedCommands) {
    FakeNameServer ns;
    const Ramp ramp{wall_ns()};
    const YarpImage img = capture_image();
    std::atomic<bool> bad_image{false}, short_state{false};
    // Encoder samples on a 10 ms grid of wall time; frames 5 ms off it: always between two.
    auto state = [&](std::int64_t seq) {
        const TimeNs t = encoder_grid_now();
        std::vector<double> q{2.0, 0, ramp.yaw(t), 0, 0, 0};
        if (short_state) q.resize(3);
        return state_message(seq, t, q);
    };
    auto frame = [&](std::int64_t seq) {
        const TimeNs t = encoder_grid_now() - 25'000'000;  // 25 ms old: encoders on both sides
        YarpImage i = img;
        if (bad_image) i.pixel_code = vocab("yuv");
        return image_message(i, seq, t);
    };
    auto left = std::make_unique<FakeOutputPort>(ns, "/icub/cam/left", Ms(50), frame);
    FakeOutputPort right(ns, "/icub/cam/right", Ms(50), frame);
    FakeOutputPort head(ns, "/icub/head/state:o", Ms(10), state);
    FakeInputPort command(ns, "/icub/head/command:i"), rpc(ns, "/icub/head/nws/rpc:i");

    robot::YarpRobotConfig cfg;
    cfg.name_server = "127.0.0.1:" + std::to_string(ns.port());
    CameraModel cam;
    cam.intrinsics = CameraIntrinsics::ideal(32, 24, 60);
    cfg.cameras = {cam, cam};
    cfg.fps = 20;
    cfg.modes_wait_ns = 0;  // this fake head has no stateExt:o to tell its modes
    robot::YarpRobot robot(cfg, monotonic_now_ns());

    std::vector<StampedFrame> frames;
    std::vector<robot::EncoderSample> states;
    auto run_for = [&](Ms d, const std::function<void(TimeNs)>& each = {}) { run_robot_for(robot, d, frames, states, each); };
    // A refused (NaN) command is not a reason to move: nothing streams yet.
    run_for(Ms(300), [&](TimeNs now) { EXPECT_FALSE(robot.command({std::nan(""), 0, 0}, now)); });
    EXPECT_TRUE(command.messages().empty());
    // The operator looks far left and up: beyond the iCub's limits.
    run_for(Ms(1500), [&](TimeNs now) { robot.command({80, 40, 0}, now); });
    ASSERT_GT(frames.size(), 5u);
    ASSERT_GT(states.size(), 50u);
    // Each frame's stamp: the ramp at its own capture time, from interpolated encoders.
    // Frames from before the first encoder sample (the ports connect in any order; under
    // load the cameras' first frames can precede it) hold its value, within 20 ms, by
    // design: only the frames between two samples are exact.
    std::size_t checked = 0;
    for (const auto& e : frames) {
        if (e.stamp.capture_time_ns < states.front().time_ns || e.stamp.capture_time_ns > states.back().time_ns) {
            EXPECT_GT(e.stamp.capture_time_ns, states.front().time_ns - 20'000'000);
            continue;
        }
        ++checked;
        const TimeNs wall = e.stamp.capture_time_ns - robot.wall_to_monotonic(0);
        const YprDeg want = robot::icub_eye_ypr({2.0, 0, ramp.yaw(wall), 0, 0, 0}, e.stamp.eye);
        EXPECT_NEAR(e.stamp.head.yaw, want.yaw, 1e-6);
        EXPECT_NEAR(e.stamp.head.pitch, want.pitch, 1e-6);
        EXPECT_EQ(e.image->width, 32);
        EXPECT_EQ(e.image->row(3)[2], 255);  // the red line, now BGR
    }
    EXPECT_GT(checked, 8u);
    EXPECT_NEAR(states.back().ypr.yaw,
                robot::icub_neck_ypr_from_joints(2.0, 0, ramp.yaw(states.back().time_ns - robot.wall_to_monotonic(0))).yaw, 1e-6);

    // Commands: position direct after the control-mode RPC, each message laid out as the
    // captured [ipod][dpos] command, every value inside the limits.
    EXPECT_EQ(rpc.rpcs.load(), 1);
    const auto sent = command.messages();
    ASSERT_GT(sent.size(), 10u);
    const auto hdr = command.header();
    EXPECT_EQ(std::vector<std::uint8_t>(hdr.begin(), hdr.begin() + 8), std::vector<std::uint8_t>({0x59, 0x41, 0xe4, 0x1e, 0, 0, 0x52, 0x50}));
    const HeadLimits L = HeadLimits::icub();
    double max_yaw = 0;
    for (const auto& m : sent) {
        MessageReader r;
        r.feed(m.data(), m.size());
        const auto msg = r.next();
        ASSERT_TRUE(msg);
        const List l = decode_bottle(msg->payload.data(), msg->payload.size(), WireVersion::Yarp4);
        ASSERT_EQ(l.size(), 2u);
        EXPECT_EQ(std::get<Vocab>(l[0].list()[0].v).code, vocab("ipod"));
        std::vector<double> q;
        for (const auto& v : l[1].list()) q.push_back(*v.number());
        ASSERT_EQ(q.size(), 6u);
        EXPECT_EQ(m, encode_message(PortCommand{'D', ""}, {encode_position_direct(q, WireVersion::Yarp4)}));
        EXPECT_TRUE(L.contains({q[2], q[0], q[1]})) << q[2] << "," << q[0];
        EXPECT_EQ(q[3], 0.0);  // the eyes held at zero
        max_yaw = std::max(max_yaw, q[2]);
    }
    EXPECT_GT(max_yaw, 10);  // it did move towards the target

    // The operator stops: after the watchdog the head holds and streaming stops.
    run_for(Ms(1200));
    const std::size_t after_stop = command.messages().size();
    run_for(Ms(400));
    EXPECT_EQ(command.messages().size(), after_stop);

    // The left camera vanishes and comes back on another port: the reader reconnects.
    left.reset();
    ns.remove("/icub/cam/left");
    run_for(Ms(300));
    left = std::make_unique<FakeOutputPort>(ns, "/icub/cam/left", Ms(50), frame);
    const std::size_t before = frames.size();
    run_for(Ms(2500));
    EXPECT_GT(frames.size(), before);
    EXPECT_GT(robot.counters().reconnects, 0u);

    // Bad input: an image with an unknown pixel code, a state with three joints.
    const auto c0 = robot.counters();
    bad_image = true;
    short_state = true;
    run_for(Ms(500));
    const auto c1 = robot.counters();
    EXPECT_GT(c1.frames_dropped, c0.frames_dropped);
    EXPECT_GT(c1.states_dropped, c0.states_dropped);
}

// No name server, or one answering garbage: the robot side keeps trying, never throws.
TEST(YarpLoopback, NameServerDownOrGarbageIsSurvived) {
    FakeNameServer ns;
    ns.garbage = true;
    EXPECT_THROW(NameServer("127.0.0.1", ns.port()).query("/icub/cam/left"), Error);
    EXPECT_THROW(NameServer("127.0.0.1", 1).query("/icub/cam/left"), Error);  // nothing listens on port 1
    robot::YarpRobotConfig cfg;
    cfg.name_server = "127.0.0.1:" + std::to_string(ns.port());
    CameraModel cam;
    cam.intrinsics = CameraIntrinsics::ideal(32, 24, 60);
    cfg.cameras = {cam, cam};
    robot::YarpRobot robot(cfg, monotonic_now_ns());
    std::vector<StampedFrame> frames;
    std::vector<robot::EncoderSample> states;
    for (int i = 0; i < 40; ++i) {
        robot.command({10, 0, 0}, monotonic_now_ns());
        robot.advance_to(monotonic_now_ns(), frames, states);
        std::this_thread::sleep_for(Ms(10));
    }
    EXPECT_TRUE(frames.empty());
    EXPECT_EQ(robot.counters().commands_sent, 0u);
    EXPECT_GT(robot.counters().reconnects, 0u);
}

// A port that stops sending but keeps its connection open: the reader notices the stall
// and connects again (here after 300 ms), and messages flow once the port recovers.
TEST(YarpLoopback, StalledConnectionIsDroppedAndReopened) {
    FakeNameServer ns;
    const YarpImage img = capture_image();
    FakeOutputPort cam(ns, "/icub/cam/left", Ms(20), [&](std::int64_t seq) { return image_message(img, seq, wall_ns()); });
    std::atomic<int> got{0};
    std::atomic<int> problems{0};
    PortReader::Options o;
    o.remote = "/icub/cam/left";
    o.local = "/panoview/test:i";
    o.stall = Ms(300);
    PortReader reader(NameServer("127.0.0.1", ns.port()), o, [&](Message&&) { ++got; },
                      [&](bool problem, const std::string&) { problems += problem; });
    for (int i = 0; i < 100 && got < 5; ++i) std::this_thread::sleep_for(Ms(10));
    ASSERT_GE(got.load(), 5);
    EXPECT_EQ(cam.connections.load(), 1);
    cam.stall = true;
    for (int i = 0; i < 200 && reader.reconnects() == 0; ++i) std::this_thread::sleep_for(Ms(10));
    EXPECT_GT(reader.reconnects(), 0u);
    EXPECT_GT(problems.load(), 0);
    cam.stall = false;
    cam.drop_connection = true;  // the old connection goes; the reader's new one is served
    const int before = got;
    for (int i = 0; i < 300 && got < before + 5; ++i) std::this_thread::sleep_for(Ms(10));
    EXPECT_GE(got.load(), before + 5);
    EXPECT_GE(cam.connections.load(), 2);
}

namespace {

// A head standing still at fixed joints, its state on a 10 ms grid of wall time.
std::function<std::vector<std::uint8_t>(std::int64_t)> still_head(std::vector<double> q) {
    return [q](std::int64_t seq) { return state_message(seq, encoder_grid_now(), q); };
}

std::vector<double> joints_of(const std::vector<std::uint8_t>& m) {
    MessageReader r;
    r.feed(m.data(), m.size());
    const auto msg = r.next();
    if (!msg) return {};
    const List l = decode_bottle(msg->payload.data(), msg->payload.size(), WireVersion::Yarp4);
    std::vector<double> q;
    for (const auto& v : l[1].list()) q.push_back(*v.number());
    return q;
}

struct FakeHead {
    FakeNameServer ns;
    FakeOutputPort state;
    FakeInputPort command, rpc;
    explicit FakeHead(std::vector<double> q)
        : state(ns, "/icub/head/state:o", Ms(10), still_head(std::move(q))), command(ns, "/icub/head/command:i"),
          rpc(ns, "/icub/head/nws/rpc:i") {}
    robot::YarpRobotConfig config() const {
        robot::YarpRobotConfig cfg;
        cfg.name_server = "127.0.0.1:" + std::to_string(ns.port());
        CameraModel cam;
        cam.intrinsics = CameraIntrinsics::ideal(32, 24, 60);
        cfg.cameras = {cam, cam};
        cfg.modes_wait_ns = 0;  // no stateExt:o here
        return cfg;
    }
};

// The loop, for tests that look only at what reached the head.
void run_robot_for(robot::YarpRobot& robot, Ms d, const std::function<void(TimeNs)>& each = {}) {
    std::vector<StampedFrame> frames;
    std::vector<robot::EncoderSample> states;
    run_robot_for(robot, d, frames, states, each);
}

}  // namespace

// The head stands away from zero (neck pitch 5, yaw 25) and stays there (this fake does not
// follow): the first command is where it stands, the next ones walk from there at the
// guard's rate, and none ever leads the measured joints by more than max_lead (10 deg).
TEST(YarpLoopback, FirstContactStartsWhereTheHeadStands) {
    FakeHead head({5, 0, 25, 0, 0, 0});
    robot::YarpRobot robot(head.config(), monotonic_now_ns());
    run_robot_for(robot, Ms(300));  // state flows, nothing commanded yet
    EXPECT_TRUE(head.command.messages().empty());
    run_robot_for(robot, Ms(1200), [&](TimeNs now) { robot.command({0, 0, 0}, now); });
    const auto sent = head.command.messages();
    ASSERT_GT(sent.size(), 10u);
    std::vector<double> prev = joints_of(sent[0]);
    EXPECT_EQ(prev, (std::vector<double>{5, 0, 25, 0, 0, 0}));  // the mode switch starts at the measured joints
    double lowest_yaw = 1e9;
    for (std::size_t i = 1; i < sent.size(); ++i) {
        const auto q = joints_of(sent[i]);
        ASSERT_EQ(q.size(), 6u);
        // The guard walks at 120 deg/s (2.4 deg a command at 50 Hz; more if this machine
        // stalls the loop); the hard bound is the lead: a step from 25 to 0 would be 25.
        for (int j : {0, 2}) EXPECT_LE(std::abs(q[std::size_t(j)] - prev[std::size_t(j)]), 10.0 + 1e-6) << i;
        lowest_yaw = std::min(lowest_yaw, q[2]);
        prev = q;
    }
    EXPECT_NEAR(lowest_yaw, 15, 1e-6);  // led, never further than 10 deg from where it stands
    EXPECT_GT(robot.counters().lead_clamped, 0u);
}

// state:o goes quiet: commands stop within the stale time, and start again (from where the
// head stands) when it comes back.
TEST(YarpLoopback, StaleStateStopsCommands) {
    FakeHead head({0, 0, 10, 0, 0, 0});
    auto cfg = head.config();
    robot::YarpRobot robot(cfg, monotonic_now_ns());
    auto follow = [&](TimeNs now) { robot.command({20, 0, 0}, now); };
    run_robot_for(robot, Ms(800), follow);
    ASSERT_GT(head.command.messages().size(), 5u);
    head.state.stall = true;
    run_robot_for(robot, Ms(cfg.state_stale_ns / 1'000'000 + 200), follow);
    const std::size_t quiet = head.command.messages().size();
    run_robot_for(robot, Ms(600), follow);
    EXPECT_EQ(head.command.messages().size(), quiet);
    EXPECT_TRUE(robot.counters().stale);
    head.state.stall = false;
    run_robot_for(robot, Ms(800), follow);
    EXPECT_GT(head.command.messages().size(), quiet);
}

// The head refuses position-direct mode: nothing streams (the starting reference at the
// measured joints aside, which outside that mode is ignored), and it keeps asking.
TEST(YarpLoopback, ARefusedControlModeMeansNoStreaming) {
    FakeHead head({0, 0, 10, 0, 0, 0});
    head.rpc.refuse = true;
    robot::YarpRobot robot(head.config(), monotonic_now_ns());
    run_robot_for(robot, Ms(2600), [&](TimeNs now) { robot.command({20, 0, 0}, now); });
    for (const auto& m : head.command.messages()) EXPECT_EQ(joints_of(m), (std::vector<double>{0, 0, 10, 0, 0, 0}));
    const auto c = robot.counters();
    EXPECT_GE(c.rpc_refused, 2u);  // asked again after 2 s
    EXPECT_FALSE(c.mode_ok);
    EXPECT_FALSE(c.streaming);
}

// At exit the joints get back the control mode they had (position mode where stateExt:o
// did not tell): the last RPC sets [pos] for all six.
TEST(YarpLoopback, TheControlModeIsRestoredAtExit) {
    FakeHead head({0, 0, 0, 0, 0, 0});
    {
        robot::YarpRobot robot(head.config(), monotonic_now_ns());
        run_robot_for(robot, Ms(800), [&](TimeNs now) { robot.command({5, 0, 0}, now); });
        EXPECT_EQ(head.rpc.rpcs.load(), 1);
    }
    const auto rpcs = head.rpc.rpc_requests();
    ASSERT_EQ(rpcs.size(), 2u);
    EXPECT_EQ(rpcs[0], encode_message(PortCommand{'d', ""}, {encode_set_control_mode_all(vocab("posd"), 6, WireVersion::Yarp4)}));
    EXPECT_EQ(rpcs[1], encode_message(PortCommand{'d', ""}, {encode_set_control_mode_all(vocab("pos"), 6, WireVersion::Yarp4)}));
}

// Read-only: frames and state come in, nothing goes out, whatever the operator asks.
TEST(YarpLoopback, ReadOnlyNeverCommands) {
    FakeHead head({0, 0, 0, 0, 0, 0});
    const YarpImage img = capture_image();
    FakeOutputPort left(head.ns, "/icub/cam/left", Ms(50), [&](std::int64_t seq) {
        return image_message(img, seq, encoder_grid_now() - 25'000'000);
    });
    auto cfg = head.config();
    cfg.read_only = true;
    robot::YarpRobot robot(cfg, monotonic_now_ns());
    std::vector<StampedFrame> frames;
    std::vector<robot::EncoderSample> states;
    run_robot_for(robot, Ms(1500), frames, states, [&](TimeNs now) { robot.command({20, 5, 0}, now); });
    EXPECT_GT(frames.size(), 5u);
    EXPECT_GT(states.size(), 50u);
    EXPECT_TRUE(head.command.messages().empty());
    EXPECT_EQ(head.rpc.rpcs.load(), 0);
}

// Two unsynchronised cameras (the right one 13 ms after the left, as real envelopes are):
// every frame keeps its own capture time and its own eye's orientation; nothing pairs them.
TEST(YarpLoopback, UnsynchronisedCamerasGiveEachEyeItsOwnStamp) {
    FakeNameServer ns;
    const Ramp ramp{wall_ns()};
    auto state = [&](std::int64_t seq) {
        const TimeNs t = encoder_grid_now();
        return state_message(seq, t, {0.0, 0.0, ramp.yaw(t), 0.0, 0.0, 0.0});
    };
    const YarpImage img = capture_image();
    auto cam = [&](TimeNs offset) {
        return [&img, offset](std::int64_t seq) {
            return image_message(img, seq, encoder_grid_now() - 45'000'000 + offset);
        };
    };
    FakeOutputPort head(ns, "/icub/head/state:o", Ms(10), state), left(ns, "/icub/cam/left", Ms(33), cam(0)),
        right(ns, "/icub/cam/right", Ms(33), cam(13'000'000));
    robot::YarpRobotConfig cfg;
    cfg.name_server = "127.0.0.1:" + std::to_string(ns.port());
    CameraModel c;
    c.intrinsics = CameraIntrinsics::ideal(32, 24, 60);
    cfg.cameras = {c, c};
    cfg.read_only = true;
    robot::YarpRobot robot(cfg, monotonic_now_ns());
    std::vector<StampedFrame> frames;
    std::vector<robot::EncoderSample> states;
    run_robot_for(robot, Ms(1500), frames, states);
    int n[2] = {0, 0};
    std::set<TimeNs> left_times;
    for (const auto& f : frames) {
        if (f.stamp.eye == Eye::Left) left_times.insert(f.stamp.capture_time_ns);
    }
    for (const auto& f : frames) {
        ++n[int(f.stamp.eye)];
        if (f.stamp.eye == Eye::Right) {
            EXPECT_FALSE(left_times.count(f.stamp.capture_time_ns));  // its own time
        }
        const TimeNs wall = f.stamp.capture_time_ns - robot.wall_to_monotonic(0);
        EXPECT_NEAR(f.stamp.head.yaw, robot::icub_eye_ypr({0, 0, ramp.yaw(wall), 0, 0, 0}, f.stamp.eye).yaw, 1e-6);
    }
    EXPECT_GT(n[0], 10);
    EXPECT_GT(n[1], 10);
}
