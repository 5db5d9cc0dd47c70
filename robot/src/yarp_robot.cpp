#include "panoview/robot/yarp_robot.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cmath>

#include "panoview/core/error.hpp"
#include "panoview/robot/icub_kinematics.hpp"

namespace panoview::robot {

namespace {

constexpr TimeNs kWaitNs = 200'000'000, kHoldNs = 20'000'000;

TimeNs wall_now_ns() {
    return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch()).count();
}

yarp::NameServer name_server(const std::string& hostport) {
    if (hostport.empty()) return yarp::NameServer::from_config();
    const auto colon = hostport.rfind(':');
    if (colon == std::string::npos) throw Error("--yarp-name-server", "'" + hostport + "' is not HOST:PORT");
    const int port = std::atoi(hostport.substr(colon + 1).c_str());
    if (port <= 0 || port > 65535) throw Error("--yarp-name-server", "'" + hostport + "' has no valid port");
    return yarp::NameServer(hostport.substr(0, colon), port);
}

// Eye images arrive as rgb/bgr/mono: panoview frames are BGR.
std::shared_ptr<Image> to_bgr(const yarp::YarpImage& y) {
    auto img = std::make_shared<Image>(y.width, y.height, PixelFormat::Bgr8);
    std::uint8_t* d = img->pixels.data();
    const std::uint8_t* s = y.pixels.data();
    const std::size_t n = std::size_t(y.width) * std::size_t(y.height);
    for (std::size_t i = 0; i < n; ++i, d += 3) {
        if (y.pixel_code == yarp::kPixelMono) {
            d[0] = d[1] = d[2] = s[i];
        } else {
            const std::uint8_t* p = s + i * std::size_t(y.depth);
            const bool rgb = y.pixel_code != yarp::kPixelBgr;
            d[0] = rgb ? p[2] : p[0];
            d[1] = p[1];
            d[2] = rgb ? p[0] : p[2];
        }
    }
    return img;
}

}  // namespace

YarpRobot::YarpRobot(const YarpRobotConfig& cfg, TimeNs start_ns) : cfg_(cfg), guard_(cfg.guard) {
    (void)start_ns;
    cfg_.guard.validate("yarp robot");
    if (!(cfg_.command_hz > 0 && cfg_.command_hz <= 1000)) throw Error("yarp robot", "command rate must be in (0, 1000] Hz");
    if (cfg_.joint_count < cfg_.joints.joints_needed())
        throw Error("yarp robot", "the head has " + std::to_string(cfg_.joint_count) + " joints, the joint map needs " +
                                      std::to_string(cfg_.joints.joints_needed()));
    // Envelopes carry wall-clock seconds; everything here runs on the monotonic clock.
    wall_to_mono_ns_ = monotonic_now_ns() - wall_now_ns();
    const yarp::NameServer ns = name_server(cfg_.name_server);
    spdlog::info("yarp: name server {}, wire {}, carrier {}, {} mode, commands as {} at {} Hz", ns.address(),
                 yarp::wire_version_name(cfg_.wire), cfg_.carrier == yarp::Carrier::Tcp ? "tcp" : "fast_tcp",
                 cfg_.read_mode == yarp::PortReader::Mode::Reverse ? "reverse-connection" : "listening",
                 cfg_.position_direct ? "position direct [ipod][dpos]" : "position moves [ipos][poss]", cfg_.command_hz);
    auto reader = [&](const std::string& remote, const std::string& local, std::deque<Received>& inbox,
                      const std::string& kind) {
        yarp::PortReader::Options o;
        o.remote = remote;
        o.local = local;
        o.mode = cfg_.read_mode;
        o.carrier = cfg_.carrier;
        return std::make_unique<yarp::PortReader>(
            ns, o,
            [this, &inbox](yarp::Message&& m) {
                std::lock_guard<std::mutex> lk(mu_);
                inbox.push_back({m.envelope, std::move(m.payload)});
                while (inbox.size() > 64) {
                    inbox.pop_front();  // the caller is behind: newest wins
                    ++n_.frames_dropped;
                }
            },
            [this, kind](bool problem, const std::string& e) {
                if (problem) log(kind, e);
                else spdlog::info("yarp {}: {}", kind, e);
            });
    };
    cams_[0] = reader(cfg_.robot + "/cam/left", cfg_.local + "/cam/left:i", inbox_cam_[0], "left camera");
    cams_[1] = reader(cfg_.robot + "/cam/right", cfg_.local + "/cam/right:i", inbox_cam_[1], "right camera");
    state_ = reader(cfg_.robot + "/head/state:o", cfg_.local + "/head/state:i", inbox_state_, "head state");
    yarp::PortWriter::Options w;
    w.remote = cfg_.robot + "/head/command:i";
    w.local = cfg_.local + "/head/command:o";
    w.carrier = yarp::Carrier::Tcp;  // commands want their acks
    cmd_ = std::make_unique<yarp::PortWriter>(ns, w);
    rpc_port_ = std::make_unique<yarp::PortWriter>(ns, yarp::PortWriter::Options{cfg_.robot + cfg_.rpc_port, cfg_.local + "/head/rpc:o",
                                                                                  yarp::Carrier::Tcp, yarp::Ms(1000), yarp::Ms(5000)});
}

YarpRobot::~YarpRobot() {
    // The readers' threads call back into this object: stop them before anything else goes.
    for (auto& c : cams_) c.reset();
    state_.reset();
}

void YarpRobot::log(const std::string& kind, const std::string& text) {
    const TimeNs now = monotonic_now_ns();
    std::lock_guard<std::mutex> lk(log_mu_);
    auto& last = last_log_[kind];
    if (last != 0 && now - last < TimeNs(cfg_.log_interval.count()) * 1'000'000) {
        ++suppressed_[kind];
        return;
    }
    const std::uint64_t s = suppressed_[kind];
    suppressed_[kind] = 0;
    last = now;
    spdlog::warn("yarp {}: {}{}", kind, text, s ? fmt::format(" ({} more like it)", s) : "");
}

bool YarpRobot::command(const YprDeg& target, TimeNs now) {
    // Streaming starts with the first command the guard accepts: a refused first command
    // must not send the head to the guard's initial setpoint.
    const bool ok = guard_.command(target, now);
    have_command_ = have_command_ || ok;
    return ok;
}

std::optional<std::vector<double>> YarpRobot::joints_at(TimeNs t, TimeNs* gap) const {
    if (history_.empty()) return std::nullopt;
    const auto b = std::lower_bound(history_.begin(), history_.end(), t, [](const Joints& j, TimeNs x) { return j.t < x; });
    if (b == history_.begin() || b == history_.end()) {
        const Joints& j = b == history_.begin() ? history_.front() : history_.back();
        *gap = std::abs(j.t - t);
        return j.q;
    }
    const Joints& a = *(b - 1);
    *gap = std::min(t - a.t, b->t - t);
    const double f = double(t - a.t) / double(b->t - a.t);
    std::vector<double> q(a.q.size());
    for (std::size_t k = 0; k < q.size(); ++k) q[k] = a.q[k] + f * (b->q[k] - a.q[k]);
    return q;
}

void YarpRobot::advance_to(TimeNs now, std::vector<StereoFrame>& frames, std::vector<EncoderSample>& states) {
    std::deque<Received> cam[2], st;
    {
        std::lock_guard<std::mutex> lk(mu_);
        for (int e = 0; e < 2; ++e) {
            cam[e].swap(waiting_[e]);  // frames that waited for encoders, first
            for (auto& r : inbox_cam_[e]) cam[e].push_back(std::move(r));
            inbox_cam_[e].clear();
        }
        st.swap(inbox_state_);
    }
    // Head state first, so the frames that arrived with it can be stamped.
    for (auto& r : st) {
        try {
            if (!r.env) throw Error("head state", "has no envelope (time stamp); is it /head/state:o?");
            std::vector<double> q = yarp::decode_joint_vector(r.payload, cfg_.wire);
            if (int(q.size()) < cfg_.joints.joints_needed())
                throw Error("head state", "has " + std::to_string(q.size()) + " joints, " +
                                              std::to_string(cfg_.joints.joints_needed()) + " needed");
            const TimeNs t = wall_to_monotonic(r.env->time_ns);
            if (!history_.empty() && t <= history_.back().t) throw Error("head state", "time stamp does not increase");
            history_.push_back({t, q});
            while (history_.size() > 2 && history_.front().t < t - 10'000'000'000) history_.pop_front();
            states.push_back({t, icub_neck_orientation(q, cfg_.joints)});
            ++n_.states;
            if (cfg_.hold_eyes && !eyes_checked_ && history_.size() > 20) {
                eyes_checked_ = true;
                const double worst = std::max({std::abs(q[std::size_t(std::max(0, cfg_.joints.eyes_tilt))]),
                                               std::abs(q[std::size_t(std::max(0, cfg_.joints.eyes_version))]),
                                               std::abs(q[std::size_t(std::max(0, cfg_.joints.eyes_vergence))])});
                if (worst > 1.0)
                    log("eyes", fmt::format("the eyes are not at zero ({:.1f} deg off) although commanded there; stamps "
                                            "compose their measured joints",
                                            worst));
                else
                    spdlog::info("yarp: eyes held at zero (within {:.2f} deg)", worst);
            }
        } catch (const std::exception& e) {
            ++n_.states_dropped;
            log("head state", e.what());
        }
    }
    // Camera frames, each stamped with its own eye's orientation at its own time.
    std::vector<StampedFrame> got[2];
    for (int e = 0; e < 2; ++e)
        for (auto& r : cam[e]) {
            try {
                if (!r.env) throw Error(eye_name(Eye(e)), "frame has no envelope (time stamp)");
                const yarp::YarpImage y = yarp::decode_image(r.payload);
                const auto& K = cfg_.cameras[e].intrinsics;
                if (y.width != K.width || y.height != K.height)
                    throw Error(std::string(eye_name(Eye(e))) + " camera", fmt::format("sends {}x{} but is calibrated for {}x{}",
                                                                                       y.width, y.height, K.width, K.height));
                const TimeNs t = wall_to_monotonic(r.env->time_ns) + cfg_.stamp_offset_ns;
                // Stamped from encoder samples on both sides of it: a frame newer than the
                // newest sample waits for the next one (up to kWaitNs), one older than the
                // history is dropped; only within kHoldNs of an end is the end value held.
                if (history_.empty() || t > history_.back().t) {
                    if (monotonic_now_ns() - t < kWaitNs) {
                        waiting_[e].push_back(std::move(r));
                        continue;
                    }
                    if (history_.empty() || t - history_.back().t > kHoldNs)
                        throw Error(eye_name(Eye(e)), "no head state after the frame's time: cannot stamp it");
                }
                if (t < history_.front().t - kHoldNs)
                    throw Error(eye_name(Eye(e)), "frame older than the head-state history: cannot stamp it");
                TimeNs gap = 0;
                const auto q = joints_at(t, &gap);
                StampedFrame f;
                f.stamp.eye = Eye(e);
                f.stamp.sequence = seq_[e]++;
                f.stamp.capture_time_ns = t;
                f.stamp.head = icub_eye_orientation(*q, Eye(e), cfg_.joints);
                f.image = to_bgr(y);
                got[e].push_back(std::move(f));
                ++n_.frames[e];
            } catch (const std::exception& ex) {
                ++n_.frames_dropped;
                log(std::string(eye_name(Eye(e))) + " camera", ex.what());
            }
        }
    // Pair the eyes by time (each keeps its own stamp); an unpaired eye waits a while.
    for (int e = 0; e < 2; ++e)
        for (auto& f : got[e]) pending_[e].push_back(std::move(f));
    const TimeNs half_period = TimeNs(0.5e9 / cfg_.fps);
    while (!pending_[0].empty() && !pending_[1].empty()) {
        StampedFrame& l = pending_[0].front();
        StampedFrame& r = pending_[1].front();
        const TimeNs d = l.stamp.capture_time_ns - r.stamp.capture_time_ns;
        if (std::abs(d) <= half_period) {
            frames.push_back({{std::move(l), std::move(r)}});
            pending_[0].pop_front();
            pending_[1].pop_front();
        } else {
            // The older one has no partner: drop it (its partner was lost).
            pending_[d < 0 ? 0 : 1].pop_front();
            ++n_.frames_dropped;
        }
    }
    for (auto& q : pending_)
        while (q.size() > 8) {
            q.pop_front();
            ++n_.frames_dropped;
        }

    // Commands: the guard's setpoint, streamed while there is something to follow.
    const double dt = last_step_ < 0 ? 0 : double(now - last_step_) * 1e-9;
    last_step_ = now;
    guard_.step(now, std::min(dt, 0.1));
    if (!have_command_ || now < next_command_) return;
    next_command_ = now + TimeNs(1e9 / cfg_.command_hz);
    const YprDeg sp = guard_.setpoint();
    const bool moving = !last_sent_ || std::abs(sp.yaw - last_sent_->yaw) > 1e-6 || std::abs(sp.pitch - last_sent_->pitch) > 1e-6 ||
                        std::abs(sp.roll - last_sent_->roll) > 1e-6;
    if (guard_.watchdog_engaged() && !moving) return;  // the operator stopped: the head holds
    if (cfg_.position_direct && !rpc_done_) {
        // Position direct needs the joints in that mode (setControlModeAllRPC [posd]).
        try {
            const auto reply = rpc_port_->call(yarp::encode_set_control_mode_all(yarp::vocab("posd"), cfg_.joint_count, cfg_.wire), cfg_.wire);
            rpc_done_ = true;
            const bool ok = !reply.empty() && std::holds_alternative<yarp::Vocab>(reply[0].v) &&
                            std::get<yarp::Vocab>(reply[0].v).code == yarp::vocab("ok");
            if (ok) spdlog::info("yarp: head joints in position-direct mode");
            else log("rpc", "setControlModeAllRPC [posd] was not acknowledged with [ok]");
        } catch (const std::exception& e) {
            log("rpc", std::string(e.what()) + " (position-direct mode not set; retrying)");
            return;
        }
    }
    std::vector<double> q(std::size_t(cfg_.joint_count), 0.0);
    const auto& m = cfg_.joints;
    // The guard's setpoint is inside the limits by construction; checked again here,
    // because nothing outside them may ever reach the robot.
    if (!guard_.safe_limits().contains(sp)) {
        log("command", "setpoint outside the limits: not sent");
        return;
    }
    if (!cfg_.hold_eyes && !history_.empty())  // leave the eyes where they are
        for (int j : {m.eyes_tilt, m.eyes_version, m.eyes_vergence})
            if (j >= 0 && std::size_t(j) < history_.back().q.size()) q[std::size_t(j)] = history_.back().q[std::size_t(j)];
    // The neck's joints for that orientation (it turns pitch first, yaw last), clamped
    // into the joint limits: the limits are the joints', and nothing beyond them is sent.
    auto nj = icub_neck_joints_from_ypr(sp);
    const HeadLimits s = guard_.safe_limits();
    const double jp = std::clamp(nj[0], s.pitch_min, s.pitch_max), jr = std::clamp(nj[1], s.roll_min, s.roll_max),
                 jy = std::clamp(nj[2], s.yaw_min, s.yaw_max);
    if (jp != nj[0] || jr != nj[1] || jy != nj[2]) ++n_.joints_clamped;
    q[std::size_t(m.neck_pitch)] = jp / m.pitch_sign;
    q[std::size_t(m.neck_roll)] = jr / m.roll_sign;
    q[std::size_t(m.neck_yaw)] = jy / m.yaw_sign;
    std::string why;
    const auto payload = cfg_.position_direct ? yarp::encode_position_direct(q, cfg_.wire) : yarp::encode_position_move(q, cfg_.wire);
    if (cmd_->write(payload, &why)) {
        ++n_.commands_sent;
        last_sent_ = sp;
    } else {
        ++n_.commands_failed;
        log("command", why);
    }
}

YarpRobot::Counters YarpRobot::counters() const {
    Counters c = n_;
    c.reconnects = cams_[0]->reconnects() + cams_[1]->reconnects() + state_->reconnects();
    return c;
}

}  // namespace panoview::robot
