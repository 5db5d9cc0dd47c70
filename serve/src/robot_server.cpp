#include "panoview/serve/robot_server.hpp"

#include <spdlog/spdlog.h>

#include <mutex>
#include <thread>

#include "panoview/core/error.hpp"
#include "panoview/core/log_limiter.hpp"
#include "panoview/robot/command_tracker.hpp"

namespace panoview::serve {

std::optional<robot::WarmUpSweep> make_sweep(const robot::RobotSource& src, const robot::RobotConfig& cfg) {
    if (!src.has_head()) return std::nullopt;
    auto s = robot::WarmUpSweep::corners(src.commanded_limits(), cfg.warm_up_fraction);
    s.dwell_ns = cfg.warm_up_dwell_ns;
    return s;
}

std::string RobotServerSummary::failure() const {
    std::string why;
    if (!ever_connected) why = "no operator connected";
    if (frames[0] + frames[1] == 0) why += std::string(why.empty() ? "" : " and ") + "the source gave no frame";
    if (why.empty()) return why;
    return why + fmt::format(" in {:.0f} s", seconds);
}

struct RobotServer::Impl {
    robot::RobotSource& source;
    RobotServerConfig cfg;
    std::unique_ptr<net::RobotEndpoint> endpoint;
    std::unique_ptr<robot::StereoDepth> stereo;  ///< with cfg.stereo_depth

    // Commands arrive on the network thread; the loop applies the newest one.
    std::mutex mu;
    std::optional<net::HeadCommand> pending;
    std::uint64_t commands = 0;
    bool warm_up_requested = false;

    Impl(robot::RobotSource& s, RobotServerConfig c) : source(s), cfg(std::move(c)) {
        auto& d = cfg.endpoint.description;
        d.robot_name = source.name();
        d.limits = source.limits();
        d.cameras = source.cameras();
        d.frame_rate_hz = source.frame_rate_hz();
        d.encoder_rate_hz = source.encoder_rate_hz();
        if (cfg.stereo_depth) {
            stereo = std::make_unique<robot::StereoDepth>(d.cameras, *cfg.stereo_depth);
            spdlog::info("robot: stereo depth on ({:.1f} mm baseline, ranges from {:.2f} m)", 1000 * stereo->baseline_m(),
                         cfg.stereo_depth->near_m);
        }
        endpoint = std::make_unique<net::RobotEndpoint>(cfg.endpoint);
        warm_up_requested = cfg.warm_up;
        endpoint->on_head_command([this](const net::HeadCommand& c) {
            std::lock_guard<std::mutex> lk(mu);
            pending = c;
            ++commands;
        });
        endpoint->on_control([this](net::ControlCommand c) {
            spdlog::info("robot: control command {}", int(c));
            std::lock_guard<std::mutex> lk(mu);
            if (c == net::ControlCommand::WarmUp) warm_up_requested = true;
            if (c == net::ControlCommand::Recenter) pending = net::HeadCommand{-1, YprDeg{0, 0, 0}};
        });
    }
};

RobotServer::RobotServer(robot::RobotSource& source, RobotServerConfig cfg)
    : impl_(std::make_unique<Impl>(source, std::move(cfg))) {
    spdlog::info("robot: {} listening on {}:{} (TCP and UDP)", source.name(), impl_->cfg.endpoint.host, port());
    if (impl_->cfg.on_listening) impl_->cfg.on_listening(port());
}

RobotServer::~RobotServer() = default;

std::uint16_t RobotServer::port() const { return impl_->endpoint->port(); }

RobotServerSummary RobotServer::run(std::stop_token stop) {
    Impl& m = *impl_;
    auto& src = m.source;
    auto& endpoint = *m.endpoint;
    const TimeNs start = monotonic_now_ns();
    RobotServerSummary sum;
    std::vector<StampedFrame> frames;
    std::vector<robot::EncoderSample> states;
    std::optional<robot::WarmUpSweep> sweep;
    std::size_t waypoint = 0;
    TimeNs waypoint_until = 0;
    std::vector<StampedFrame> warm_frames;
    robot::CommandTracker tracker(src.commanded_limits());
    TimeNs next_report = start + m.cfg.report_every_ns;
    LogLimiter errors(2'000'000'000);
    auto survive = [&](const std::string& where, auto&& step) {
        try {
            step();
        } catch (const std::exception& e) {
            ++sum.errors;
            std::uint64_t suppressed = 0;
            if (errors.admit(where, monotonic_now_ns(), &suppressed))
                spdlog::error("robot {}: {}{}", where, e.what(), suppressed ? fmt::format(" ({} more like it)", suppressed) : "");
        }
    };
    const auto cameras = src.cameras();
    robot::StereoDepth* stereo = m.stereo.get();
    while (!stop.stop_requested() && (m.cfg.duration_ns <= 0 || monotonic_now_ns() - start < m.cfg.duration_ns)) {
        const TimeNs now = monotonic_now_ns();
        const bool connected = endpoint.operator_connected();
        if (m.cfg.once && sum.ever_connected && !connected) {
            spdlog::info("robot: the operator left; serving once, so stopping");
            break;
        }
        sum.ever_connected = sum.ever_connected || connected;
        {
            std::lock_guard<std::mutex> lk(m.mu);
            if (m.warm_up_requested && !sweep && (sweep = m.cfg.sweep)) {
                spdlog::info("robot: warm-up sweep over {} waypoints", sweep->waypoints.size());
                waypoint = 0;
                waypoint_until = now + m.cfg.waypoint_ns;
                warm_frames.clear();
            }
            m.warm_up_requested = false;
            if (sweep) {
                src.command(sweep->waypoints[waypoint], now);  // the operator waits
                if (now >= waypoint_until && ++waypoint < sweep->waypoints.size()) waypoint_until = now + m.cfg.waypoint_ns;
                if (waypoint >= sweep->waypoints.size()) {
                    spdlog::info("robot: warm-up done, {:.1f}% of the reachable field covered; control to the operator",
                                 100 * robot::reachable_coverage(warm_frames, cameras[0], src.limits()));
                    sweep.reset();
                    endpoint.send_control(net::ControlCommand::WarmUpDone);
                }
            } else if (m.pending) {
                // Remembered for Δt1 (not the recentre, which carries no operator time).
                if (src.command(m.pending->target, now) && m.pending->operator_time_ns >= 0)
                    tracker.applied(m.pending->operator_time_ns, m.pending->target, now);
                m.pending.reset();
            }
        }
        frames.clear();
        states.clear();
        survive("source", [&] { src.advance_to(now, frames, states); });
        // Stereo depth for the newest pair (the matcher's own time: it is the robot side's
        // work, not the operator's).
        if (stereo) survive("stereo depth", [&] { sum.depth_pairs += std::uint64_t(stereo->attach(frames)); });
        if (m.cfg.on_truth)
            if (const auto truth = src.true_head()) m.cfg.on_truth(truth->time_ns, truth->ypr);
        for (const auto& f : frames) {
            ++sum.frames[std::size_t(f.stamp.eye)];
            survive("frame", [&] { endpoint.send_frame(f); });
            if (sweep) warm_frames.push_back(f);
        }
        for (const auto& s : states)
            survive("head state", [&] {
                endpoint.send_head_state(s.time_ns, s.ypr);
                for (const auto& e : tracker.sample(s.time_ns, s.ypr))
                    endpoint.send_command_echo({e.operator_time_ns, e.applied_ns, e.reached_ns});
            });
        if (now >= next_report) {
            std::uint64_t commands = 0;
            {
                std::lock_guard<std::mutex> lk(m.mu);
                commands = m.commands;
            }
            const std::string st = src.status();
            spdlog::info("robot: operator {}, {} head commands, {}+{} eye frames{}{}",
                         endpoint.operator_connected() ? "connected" : "not connected", commands, sum.frames[0],
                         sum.frames[1], st.empty() ? "" : "; " + st, endpoint.stats().format());
            next_report += m.cfg.report_every_ns;
        }
        std::this_thread::sleep_for(std::chrono::nanoseconds(m.cfg.pass_sleep_ns));
    }
    {
        std::lock_guard<std::mutex> lk(m.mu);
        sum.head_commands = m.commands;
    }
    sum.seconds = double(monotonic_now_ns() - start) * 1e-9;
    spdlog::info("robot: stopping{}", endpoint.stats().format());
    if (sum.frames[0] + sum.frames[1] > 0 && (sum.frames[0] == 0 || sum.frames[1] == 0))
        spdlog::warn("robot: the {} camera gave no frame in the whole run", sum.frames[0] == 0 ? "left" : "right");
    return sum;
}

}  // namespace panoview::serve
