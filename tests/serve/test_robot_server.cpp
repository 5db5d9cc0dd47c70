// The robot's serving loop over real loopback sockets, with a scripted source: frames
// and head states reach an operator, commands reach the source, the warm-up sweep hands
// over, errors from the source are survived, and a stop request ends it.
#include <gtest/gtest.h>

#include <atomic>
#include <mutex>
#include <thread>

#include "panoview/serve/robot_server.hpp"
#include "test_frames.hpp"

using namespace panoview;

namespace {

// Both eyes at 30 Hz and the head at 100 Hz, in real time; commands move the head at once.
class ScriptedSource : public robot::RobotSource {
public:
    explicit ScriptedSource(TimeNs start) : next_frame_(start), next_state_(start) {
        image_ = std::make_shared<Image>(test::smooth_texture(640, 480, 7));
    }
    std::string name() const override { return "scripted"; }
    std::array<CameraModel, 2> cameras() const override { return {test::icub_camera(0, false), test::icub_camera(1, false)}; }
    HeadLimits limits() const override { return HeadLimits::icub(); }
    bool has_head() const override { return true; }
    double frame_rate_hz() const override { return 30; }
    double encoder_rate_hz() const override { return 100; }
    bool command(const YprDeg& target, TimeNs) override {
        std::lock_guard<std::mutex> lk(mu);
        head = target;
        commanded.push_back(target);
        return true;
    }
    void advance_to(TimeNs now, std::vector<StampedFrame>& frames, std::vector<robot::EncoderSample>& states) override {
        if (fail_every > 0 && ++calls % fail_every == 0) throw std::runtime_error("camera hiccup");
        std::lock_guard<std::mutex> lk(mu);
        for (; next_state_ <= now; next_state_ += 10'000'000) states.push_back({next_state_, head});
        for (; next_frame_ <= now; next_frame_ += 33'333'333, ++seq_)
            for (Eye e : {Eye::Left, Eye::Right}) {
                StampedFrame f;
                f.stamp = {e, seq_, next_frame_, head};
                f.image = image_;
                frames.push_back(f);
            }
    }
    std::mutex mu;
    YprDeg head;
    std::vector<YprDeg> commanded;
    int fail_every = 0;

private:
    std::shared_ptr<const Image> image_;
    TimeNs next_frame_, next_state_;
    std::uint64_t seq_ = 0;
    int calls = 0;
};

serve::RobotServerConfig loopback() {
    serve::RobotServerConfig cfg;
    cfg.endpoint.host = "127.0.0.1";
    cfg.endpoint.port = 0;
    return cfg;
}

// Runs the server on a thread until stopped; returns its summary.
struct Running {
    serve::RobotServer& server;
    std::stop_source stop;
    serve::RobotServerSummary summary;
    std::thread thread;
    explicit Running(serve::RobotServer& s) : server(s), thread([this] { summary = server.run(stop.get_token()); }) {}
    serve::RobotServerSummary finish() {
        stop.request_stop();
        thread.join();
        return summary;
    }
};

template <typename Pred>
bool wait_until(Pred p, TimeNs timeout_ns = 20'000'000'000) {
    const TimeNs end = monotonic_now_ns() + timeout_ns;
    while (!p()) {
        if (monotonic_now_ns() > end) return false;
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return true;
}


// An operator connected to `server` over loopback; null if it did not connect in 20 s.
std::unique_ptr<net::OperatorEndpoint> connect_to(const serve::RobotServer& server) {
    net::OperatorEndpoint::Config oc;
    oc.port = server.port();
    auto op = std::make_unique<net::OperatorEndpoint>(oc);
    if (!op->wait_connected(20'000'000'000)) return nullptr;
    return op;
}

}  // namespace

TEST(RobotServer, ServesBothEyesAndAppliesCommands) {
    ScriptedSource src(monotonic_now_ns());
    serve::RobotServer server(src, loopback());
    Running run(server);
    auto connection = connect_to(server);
    ASSERT_TRUE(connection);
    net::OperatorEndpoint& op = *connection;
    EXPECT_EQ(op.description()->robot_name, "scripted");
    std::uint64_t eyes[2] = {0, 0};
    ASSERT_TRUE(wait_until([&] {
        for (const auto& f : op.take_frames()) ++eyes[int(f.stamp.eye)];
        op.send_head_command(YprDeg{12, -4, 0});
        return eyes[0] >= 5 && eyes[1] >= 5 && op.latest_head_state() &&
               std::abs(op.latest_head_state()->ypr.yaw - 12) < 1e-6;
    })) << eyes[0] << "+" << eyes[1] << " frames";
    const auto sum = run.finish();
    EXPECT_TRUE(sum.ever_connected);
    EXPECT_GE(sum.frames[0], 5u);
    EXPECT_GE(sum.frames[1], 5u);
    EXPECT_GE(sum.head_commands, 1u);
    EXPECT_EQ(sum.failure(), "");
}

TEST(RobotServer, WarmUpSweepsTheWaypointsThenHandsOver) {
    ScriptedSource src(monotonic_now_ns());
    auto cfg = loopback();
    robot::RobotConfig rc;
    cfg.sweep = serve::make_sweep(src, rc);
    ASSERT_TRUE(cfg.sweep);
    cfg.waypoint_ns = 50'000'000;  // a short sweep
    serve::RobotServer server(src, cfg);
    Running run(server);
    auto connection = connect_to(server);
    ASSERT_TRUE(connection);
    net::OperatorEndpoint& op = *connection;
    op.send_control(net::ControlCommand::WarmUp);
    ASSERT_TRUE(wait_until([&] { return op.warm_ups_done() >= 1; }));
    run.finish();
    // Every waypoint was commanded, in order.
    std::lock_guard<std::mutex> lk(src.mu);
    std::size_t w = 0;
    for (const auto& c : src.commanded)
        if (w < cfg.sweep->waypoints.size() && rotation_angle_deg(c, cfg.sweep->waypoints[w]) < 1e-9) ++w;
    EXPECT_EQ(w, cfg.sweep->waypoints.size());
}

TEST(RobotServer, SurvivesASourceThatThrows) {
    ScriptedSource src(monotonic_now_ns());
    src.fail_every = 3;  // every third pass fails
    serve::RobotServer server(src, loopback());
    Running run(server);
    auto connection = connect_to(server);
    ASSERT_TRUE(connection);
    net::OperatorEndpoint& op = *connection;
    std::uint64_t received = 0;
    ASSERT_TRUE(wait_until([&] { return (received += op.take_frames().size()) >= 10; }));
    const auto sum = run.finish();
    EXPECT_GT(sum.errors, 0u);
    EXPECT_EQ(sum.failure(), "");
}

TEST(RobotServer, SaysWhyARunServedNobody) {
    ScriptedSource src(monotonic_now_ns());
    auto cfg = loopback();
    cfg.duration_ns = 200'000'000;
    serve::RobotServer server(src, cfg);
    const auto sum = server.run({});  // ends by itself after the duration
    EXPECT_FALSE(sum.ever_connected);
    EXPECT_GT(sum.frames[0], 0u);
    EXPECT_NE(sum.failure().find("no operator connected"), std::string::npos) << sum.failure();
    serve::RobotServerSummary none;
    EXPECT_NE(none.failure().find("no operator connected and the source gave no frame"), std::string::npos);
}

TEST(RobotServer, NoSweepForASourceWithoutAHead) {
    struct Rig : ScriptedSource {
        using ScriptedSource::ScriptedSource;
        bool has_head() const override { return false; }
    } rig(0);
    EXPECT_FALSE(serve::make_sweep(rig, robot::RobotConfig{}));
}

TEST(RobotServer, ServingOnceEndsWhenTheOperatorLeaves) {
    ScriptedSource src(monotonic_now_ns());
    auto cfg = loopback();
    cfg.once = true;
    cfg.duration_ns = 120'000'000'000;  // the deadline, not the end
    serve::RobotServer server(src, cfg);
    serve::RobotServerSummary sum;
    std::thread run([&] { sum = server.run({}); });  // no stop request: it must end by itself
    {
        auto connection = connect_to(server);
        ASSERT_TRUE(connection);
        net::OperatorEndpoint& op = *connection;
        std::uint64_t received = 0;
        ASSERT_TRUE(wait_until([&] { return (received += op.take_frames().size()) >= 4; }));
    }  // the operator leaves
    run.join();
    EXPECT_TRUE(sum.ever_connected);
    EXPECT_LT(sum.seconds, 100.0);
    EXPECT_EQ(sum.failure(), "");
}
