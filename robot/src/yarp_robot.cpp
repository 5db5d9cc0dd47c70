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
constexpr auto kRpcRetry = std::chrono::milliseconds(2000);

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

// Joints at time t, linear between the samples around it (the nearest end outside them).
template <class H>
std::vector<double> joints_at(const H& history, TimeNs t, TimeNs* gap) {
    const auto b = std::lower_bound(history.begin(), history.end(), t, [](const auto& j, TimeNs x) { return j.t < x; });
    if (b == history.begin() || b == history.end()) {
        const auto& j = b == history.begin() ? history.front() : history.back();
        if (gap) *gap = std::abs(j.t - t);
        return j.q;
    }
    const auto& a = *(b - 1);
    if (gap) *gap = std::min(t - a.t, b->t - t);
    const double f = double(t - a.t) / double(b->t - a.t);
    std::vector<double> q(a.q.size());
    for (std::size_t k = 0; k < q.size(); ++k) q[k] = a.q[k] + f * (b->q[k] - a.q[k]);
    return q;
}

std::string modes_text(const std::vector<std::uint32_t>& m) {
    std::string s;
    for (std::uint32_t x : m) s += (s.empty() ? "[" : " [") + yarp::vocab_text(x) + "]";
    return s;
}

}  // namespace

void YarpRobotConfig::validate(const std::string& where) const {
    guard.validate(where);
    if (!(command_hz > 0 && command_hz <= 1000)) throw Error(where, "command rate must be in (0, 1000] Hz");
    if (joint_count < joints.joints_needed() || joint_count > 64)
        throw Error(where, "the head has " + std::to_string(joint_count) + " joints, the joint map needs " +
                               std::to_string(joints.joints_needed()));
    if (!(max_lead_deg > 0 && max_lead_deg <= 30)) throw Error(where, "the command's lead over the joints must be in (0, 30] degrees");
    if (!(eye_velocity_deg_s > 0 && eye_velocity_deg_s <= 200)) throw Error(where, "eye velocity must be in (0, 200] deg/s");
    if (state_stale_ns <= 0) throw Error(where, "the stale-state time must be positive");
}

YarpRobot::YarpRobot(const YarpRobotConfig& cfg, TimeNs start_ns)
    : cfg_(cfg), guard_(cfg.guard), log_limit_(TimeNs(cfg.log_interval.count()) * 1'000'000) {
    (void)start_ns;
    cfg_.validate("yarp robot");
    // Envelopes carry wall-clock seconds; everything here runs on the monotonic clock.
    wall_to_mono_ns_ = monotonic_now_ns() - wall_now_ns();
    const yarp::NameServer ns = name_server(cfg_.name_server);
    spdlog::info("yarp: name server {}, wire {}, carrier {}, {} mode, {}", ns.address(), yarp::wire_version_name(cfg_.wire),
                 cfg_.carrier == yarp::Carrier::Tcp ? "tcp" : "fast_tcp",
                 cfg_.read_mode == yarp::PortReader::Mode::Reverse ? "reverse-connection" : "listening",
                 cfg_.read_only ? std::string("read-only: the head is never commanded")
                                : fmt::format("commands as {} at {} Hz",
                                              cfg_.position_direct ? "position direct [ipod][dpos]" : "position moves [ipos][poss]",
                                              cfg_.command_hz));
    auto reader = [&](const std::string& remote, const std::string& local, std::deque<Received>* inbox, const std::string& kind) {
        yarp::PortReader::Options o;
        o.remote = remote;
        o.local = local;
        o.mode = cfg_.read_mode;
        o.carrier = cfg_.carrier;
        const bool torso = kind == "torso state";
        return std::make_unique<yarp::PortReader>(
            ns, o,
            [this, inbox](yarp::Message&& m) {
                std::lock_guard<std::mutex> lk(mu_);
                if (!inbox) {  // stateExt:o: only the newest matters
                    state_ext_newest_ = std::move(m.payload);
                    return;
                }
                inbox->push_back({m.envelope, std::move(m.payload), monotonic_now_ns()});
                while (inbox->size() > 64) {
                    inbox->pop_front();  // the caller is behind: newest wins
                    ++inbox_dropped_;
                }
            },
            [this, kind, torso, remote](bool problem, const std::string& e) {
                if (torso && problem && e.find("is not registered") != std::string::npos) {
                    // A robot without a torso part (or one not running): said once.
                    if (!torso_absent_logged_.exchange(true))
                        spdlog::info("yarp: no {} ({}): the torso is taken as still", remote, e.substr(0, e.find(';')));
                    return;
                }
                if (problem) log(kind, e);
                else spdlog::info("yarp {}: {}", kind, e);
            });
    };
    cams_[0] = reader(cfg_.robot + "/cam/left", cfg_.local + "/cam/left:i", &inbox_cam_[0], "left camera");
    cams_[1] = reader(cfg_.robot + "/cam/right", cfg_.local + "/cam/right:i", &inbox_cam_[1], "right camera");
    state_ = reader(cfg_.robot + "/head/state:o", cfg_.local + "/head/state:i", &inbox_state_, "head state");
    if (cfg_.torso) torso_ = reader(cfg_.robot + "/torso/state:o", cfg_.local + "/torso/state:i", &inbox_torso_, "torso state");
    if (cfg_.read_only) return;  // nothing that writes
    if (cfg_.position_direct)
        state_ext_ = reader(cfg_.robot + "/head/stateExt:o", cfg_.local + "/head/stateExt:i", nullptr, "head extended state");
    writer_ = std::thread([this] { writer_loop(); });
}

YarpRobot::~YarpRobot() {
    {
        std::lock_guard<std::mutex> lk(io_mu_);
        io_stop_ = true;
        pending_.reset();
    }
    io_cv_.notify_all();
    if (writer_.joinable()) writer_.join();  // restores the control modes on its way out
    // The readers' threads call back into this object: stop them before anything else goes.
    for (auto& c : cams_) c.reset();
    state_.reset();
    state_ext_.reset();
    torso_.reset();
}

void YarpRobot::log(const std::string& kind, const std::string& text) {
    std::uint64_t s = 0;
    if (!log_limit_.admit(kind, monotonic_now_ns(), &s)) return;
    spdlog::warn("yarp {}: {}{}", kind, text, s ? fmt::format(" ({} more like it)", s) : "");
}

bool YarpRobot::command(const YprDeg& target, TimeNs now) {
    // Streaming starts with the first command the guard accepts: a refused first command
    // must not move the head.
    const bool ok = guard_.command(target, now);
    have_command_ = have_command_ || ok;
    return ok;
}

// ---- The writer thread: RPCs and commands, never on the caller's loop ----------------

void YarpRobot::writer_loop() {
    const yarp::NameServer ns = name_server(cfg_.name_server);
    yarp::PortWriter::Options w;
    w.remote = cfg_.robot + "/head/command:i";
    w.local = cfg_.local + "/head/command:o";
    w.carrier = yarp::Carrier::Tcp;  // commands want their acks
    yarp::PortWriter cmd(ns, w);
    yarp::PortWriter rpc(ns, yarp::PortWriter::Options{cfg_.robot + cfg_.rpc_port, cfg_.local + "/head/rpc:o", yarp::Carrier::Tcp,
                                                       yarp::Ms(1000), yarp::Ms(5000)});
    const TimeNs started = monotonic_now_ns();
    auto next_rpc = std::chrono::steady_clock::now();
    std::uint64_t cmd_connections = 0;
    auto set_modes = [&](const std::vector<std::uint32_t>& modes, const char* why) {
        ++rpc_sent_;
        const auto reply = rpc.call(yarp::encode_set_control_modes(modes, cfg_.wire), cfg_.wire);
        if (!yarp::reply_is_ok(reply)) {
            ++rpc_refused_;
            std::string got;
            for (const auto& v : reply)
                if (auto* c = std::get_if<yarp::Vocab>(&v.v)) got += "[" + yarp::vocab_text(c->code) + "]";
            throw Error(cfg_.robot + cfg_.rpc_port, fmt::format("refused {} ({}): it answered {}", why, modes_text(modes),
                                                                got.empty() ? std::string("something other than [ok]") : got));
        }
    };
    std::unique_lock<std::mutex> lk(io_mu_);
    while (!io_stop_) {
        io_cv_.wait_for(lk, std::chrono::milliseconds(20), [&] {
            return io_stop_ || pending_ || (want_mode_ && !mode_ok_ && std::chrono::steady_clock::now() >= next_rpc);
        });
        if (io_stop_) break;
        if (mode_stale_) {
            mode_stale_ = false;
            if (mode_ok_) spdlog::info("yarp: the head's ports were reached anew: its control mode is set again before streaming");
            mode_ok_ = !cfg_.position_direct;
        }
        if (!cfg_.position_direct) mode_ok_ = true;
        // Position direct needs the joints in that mode (setControlModeAll [posd]); its
        // reply is checked, and nothing streams until it is [ok].
        if (want_mode_ && !mode_ok_ && std::chrono::steady_clock::now() >= next_rpc) {
            std::optional<std::vector<std::uint8_t>> ext;
            {
                std::lock_guard<std::mutex> ml(mu_);
                ext = state_ext_newest_;
            }
            if (!previous_modes_ && ext) {
                try {
                    previous_modes_ = yarp::decode_state_ext_control_modes(*ext, cfg_.wire);
                    if (previous_modes_) {
                        previous_modes_->resize(std::size_t(cfg_.joint_count), yarp::vocab("pos"));
                        spdlog::info("yarp: the head's joints were in {} (restored at exit)", modes_text(*previous_modes_));
                    }
                } catch (const std::exception& e) {
                    log("head extended state", e.what());
                }
            }
            if (!previous_modes_ && monotonic_now_ns() - started < cfg_.modes_wait_ns) {  // give stateExt:o a moment
                next_rpc = std::chrono::steady_clock::now() + std::chrono::milliseconds(100);
                continue;
            }
            if (!previous_modes_) {
                previous_modes_ = std::vector<std::uint32_t>(std::size_t(cfg_.joint_count), yarp::vocab("pos"));
                log("head extended state", "no control modes from stateExt:o: position mode [pos] is restored at exit");
            }
            const std::vector<double> prime = measured_q_;
            lk.unlock();
            try {
                // The position-direct reference first, at the measured joints: a board that
                // keeps an old reference (YARP's fakeMotionControl starts it at 0) would
                // otherwise jump there the moment the mode changes. Outside that mode the
                // reference is ignored.
                if (prime.empty()) throw Error("yarp robot", "no measured joints to start position direct from");
                std::string why;
                if (!cmd.write(yarp::encode_position_direct(prime, cfg_.wire), &why))
                    throw Error(w.remote, "could not write the starting reference: " + why);
                set_modes(std::vector<std::uint32_t>(std::size_t(cfg_.joint_count), yarp::vocab("posd")), "position-direct mode");
                mode_ok_ = true;
                modes_changed_ = true;
                cmd_connections = cmd.connections();
                spdlog::info("yarp: head joints in position-direct mode ({} answered [ok])", cfg_.robot + cfg_.rpc_port);
            } catch (const std::exception& e) {
                log("rpc", std::string(e.what()) + "; not streaming, trying again in 2 s");
                next_rpc = std::chrono::steady_clock::now() + kRpcRetry;
            }
            lk.lock();
            continue;
        }
        if (!pending_) continue;
        const std::vector<double> q = std::move(*pending_);
        pending_.reset();
        if (!mode_ok_) continue;  // dropped: the newest will come
        lk.unlock();
        std::string why;
        const bool ok = cfg_.position_direct ? cmd.write(yarp::encode_position_direct(q, cfg_.wire), &why)
                                             : cmd.write(yarp::encode_position_move(q, cfg_.wire), &why);
        if (ok) {
            ++sent_;
        } else {
            ++failed_;
            log("command", why);
        }
        // A new connection to command:i is a restarted head: its modes start over.
        if (cfg_.position_direct && ok && cmd_connections != 0 && cmd.connections() != cmd_connections) {
            cmd_connections = cmd.connections();
            mode_ok_ = false;
            spdlog::info("yarp: {} was reached anew: setting its control mode again", w.remote);
        }
        lk.lock();
    }
    lk.unlock();
    // At exit (SIGINT and SIGTERM end the loop the same way): the joints get back the modes
    // they had before panoview set them.
    if (modes_changed_ && previous_modes_) {
        try {
            set_modes(*previous_modes_, "the previous control modes");
            spdlog::info("yarp: head joints back in {}", modes_text(*previous_modes_));
        } catch (const std::exception& e) {
            spdlog::error("yarp: could not restore the head's control modes {}: {}", modes_text(*previous_modes_), e.what());
        }
    }
}

// ---- The loop: states, frames, the guard --------------------------------------------

void YarpRobot::take_states(std::deque<Received>& in, std::deque<Joints>& history, int needed, const char* kind,
                            std::vector<EncoderSample>* states) {
    for (auto& r : in) {
        try {
            if (!r.env) throw Error(kind, "has no envelope (time stamp); is it a state:o port?");
            std::vector<double> q = yarp::decode_joint_vector(r.payload, cfg_.wire);
            if (int(q.size()) < needed)
                throw Error(kind, "has " + std::to_string(q.size()) + " joints, " + std::to_string(needed) + " needed");
            for (double x : q)
                if (!std::isfinite(x) || std::abs(x) > 360) throw Error(kind, "a joint reads " + std::to_string(x) + " degrees");
            const TimeNs t = wall_to_monotonic(r.env->time_ns);
            // The control board publishes every period, its encoders' stamp with it: a
            // period with no new reading repeats the last sample, which adds nothing.
            if (!history.empty() && t == history.back().t) {
                ++n_.states_repeated;
                continue;
            }
            if (!history.empty() && t < history.back().t)
                throw Error(kind, fmt::format("time stamp goes back by {:.6f} s", double(history.back().t - t) * 1e-9));
            history.push_back({t, q});
            while (history.size() > 2 && history.front().t < t - 10'000'000'000) history.pop_front();
            if (states) {
                states->push_back({t, icub_neck_orientation(q, cfg_.joints)});
                ++n_.states;
                last_state_arrival_ = std::max(last_state_arrival_, r.arrived_ns);
            } else {
                ++n_.torso_states;
                if (!torso_seen_logged_.exchange(true))
                    spdlog::info("yarp: {}/torso/state:o: the torso's joints compose every eye's stamp", cfg_.robot);
            }
        } catch (const std::exception& e) {
            ++n_.states_dropped;
            log(kind, e.what());
        }
    }
}

void YarpRobot::stamp_frames(int e, std::deque<Received>& in, std::vector<StampedFrame>& frames) {
    const std::string cam = std::string(eye_name(Eye(e))) + " camera";
    for (auto& r : in) {
        try {
            if (!r.env) throw Error(cam, "frame has no envelope (time stamp)");
            const yarp::YarpImage y = yarp::decode_image(r.payload, 8192, cfg_.wire);
            const auto& K = cfg_.cameras[std::size_t(e)].intrinsics;
            if (y.width != K.width || y.height != K.height)
                throw Error(cam, fmt::format("sends {}x{} but is calibrated for {}x{}", y.width, y.height, K.width, K.height));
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
                    throw Error(cam, "no head state after the frame's time: cannot stamp it");
            }
            if (t < history_.front().t - kHoldNs) throw Error(cam, "frame older than the head-state history: cannot stamp it");
            const std::vector<double> q = joints_at(history_, t, nullptr);
            TorsoJoints torso{0, 0, 0};
            if (!torso_history_.empty()) {
                const std::vector<double> tq = joints_at(torso_history_, t, nullptr);
                for (std::size_t k = 0; k < 3; ++k) torso[k] = tq[k];
            }
            StampedFrame f;
            f.stamp.eye = Eye(e);
            f.stamp.sequence = seq_[e]++;
            f.stamp.capture_time_ns = t;
            f.stamp.head = icub_eye_orientation(q, Eye(e), cfg_.joints, torso);
            f.image = to_bgr(y);
            frames.push_back(std::move(f));
            ++n_.frames[e];
        } catch (const std::exception& ex) {
            ++n_.frames_dropped;
            log(cam, ex.what());
        }
    }
}

void YarpRobot::advance_to(TimeNs now, std::vector<StampedFrame>& frames, std::vector<EncoderSample>& states) {
    std::deque<Received> cam[2], st, torso;
    {
        std::lock_guard<std::mutex> lk(mu_);
        for (int e = 0; e < 2; ++e) {
            cam[e].swap(waiting_[e]);  // frames that waited for encoders, first
            for (auto& r : inbox_cam_[e]) cam[e].push_back(std::move(r));
            inbox_cam_[e].clear();
        }
        st.swap(inbox_state_);
        torso.swap(inbox_torso_);
    }
    // Head and torso state first, so the frames that arrived with them can be stamped.
    take_states(st, history_, cfg_.joints.joints_needed(), "head state", &states);
    take_states(torso, torso_history_, 3, "torso state", nullptr);
    if (cfg_.hold_eyes && !eyes_checked_ && history_.size() > 20 && streaming_) {
        eyes_checked_ = true;
        const auto& q = history_.back().q;
        const double worst = std::max({std::abs(q[std::size_t(std::max(0, cfg_.joints.eyes_tilt))]),
                                       std::abs(q[std::size_t(std::max(0, cfg_.joints.eyes_version))]),
                                       std::abs(q[std::size_t(std::max(0, cfg_.joints.eyes_vergence))])});
        if (worst > 1.0)
            log("eyes", fmt::format("the eyes are not at zero ({:.1f} deg off) although commanded there; stamps compose their "
                                    "measured joints",
                                    worst));
        else
            spdlog::info("yarp: eyes held at zero (within {:.2f} deg)", worst);
    }
    // Each camera's frames, each stamped with its own eye's orientation at its own time.
    for (int e = 0; e < 2; ++e) stamp_frames(e, cam[e], frames);
    if (!cfg_.read_only) stream(now);
}

void YarpRobot::stream(TimeNs now) {
    const double dt = last_step_ < 0 ? 0 : double(now - last_step_) * 1e-9;
    last_step_ = now;
    const bool fresh = last_state_arrival_ >= 0 && now - last_state_arrival_ < cfg_.state_stale_ns;
    n_.stale = !fresh;
    // The head's state port was reached anew: the head may have restarted (its modes reset,
    // its joints anywhere). Streaming stops and starts again from what it measures.
    const std::uint64_t rc = state_->reconnects();
    const bool head_restarted = rc != state_reconnects_seen_;
    state_reconnects_seen_ = rc;
    std::optional<YprDeg> measured;
    if (!history_.empty()) measured = icub_neck_orientation(history_.back().q, cfg_.joints);
    const bool wanted = have_command_ && fresh;
    {
        std::lock_guard<std::mutex> lk(io_mu_);
        want_mode_ = wanted;
        if (!history_.empty()) measured_q_ = history_.back().q;
        if (head_restarted) mode_stale_ = true;
    }
    if (wanted) io_cv_.notify_one();
    auto stop = [&](const std::string& why) {
        if (streaming_) {
            spdlog::info("yarp: streaming to the head stops: {}", why);
            ++n_.streaming_stops;
        }
        streaming_ = false;
        last_sent_.reset();
    };
    if (head_restarted && streaming_) stop("the head's state port was reconnected");
    // Nothing streams: the setpoint is where the head stands, so whatever comes next starts
    // from there, not from where the guard last was (no step at first contact, after the
    // watchdog, a reconnect, a restart, or anything else moving the head meanwhile).
    if (!streaming_ && measured) guard_.hold_at(*measured);
    guard_.step(now, std::min(dt, 0.1));
    if (!have_command_) return;
    if (!fresh) return stop("state:o is stale (no head state for over " +
                            std::to_string(cfg_.state_stale_ns / 1'000'000) + " ms)");
    if (!mode_ok_) return stop("the head's control mode is not set");
    if (now < next_command_) return;
    next_command_ = now + TimeNs(1e9 / cfg_.command_hz);
    const YprDeg sp = guard_.setpoint();
    const bool moving = !last_sent_ || std::abs(sp.yaw - last_sent_->yaw) > 1e-6 || std::abs(sp.pitch - last_sent_->pitch) > 1e-6 ||
                        std::abs(sp.roll - last_sent_->roll) > 1e-6;
    // After the watchdog only a new operator command starts streaming again.
    if (guard_.watchdog_engaged() && (!streaming_ || !moving)) return stop("the operator's commands stopped (watchdog): the head holds");
    // The guard's setpoint is inside the limits by construction; checked again here,
    // because nothing outside them may ever reach the robot.
    if (!guard_.safe_limits().contains(sp)) {
        log("command", "setpoint outside the limits: not sent");
        return;
    }
    const auto& m = cfg_.joints;
    const std::vector<double>& now_q = history_.back().q;
    if (!streaming_) {
        spdlog::info("yarp: streaming to the head from where it stands (neck yaw {:.1f}, pitch {:.1f}, roll {:.1f})",
                     measured->yaw, measured->pitch, measured->roll);
        for (int k = 0; k < 3; ++k) {
            const int j = k == 0 ? m.eyes_tilt : k == 1 ? m.eyes_version : m.eyes_vergence;
            eyes_sp_[std::size_t(k)] = j >= 0 ? now_q[std::size_t(j)] : 0.0;
        }
        streaming_ = true;
    }
    std::vector<double> q(std::size_t(cfg_.joint_count), 0.0);
    for (std::size_t j = 0; j < q.size() && j < now_q.size(); ++j) q[j] = now_q[j];  // joints not driven stay put
    // The eyes: to 0 at a bounded speed (from where they were), or left where they are.
    const double eye_step = cfg_.eye_velocity_deg_s / cfg_.command_hz;
    for (int k = 0; k < 3; ++k) {
        const int j = k == 0 ? m.eyes_tilt : k == 1 ? m.eyes_version : m.eyes_vergence;
        if (j < 0 || std::size_t(j) >= q.size()) continue;
        double& e = eyes_sp_[std::size_t(k)];
        if (cfg_.hold_eyes) e -= std::clamp(e, -eye_step, eye_step);
        else e = now_q[std::size_t(j)];
        q[std::size_t(j)] = e;
    }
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
    // Never a step away from where the head stands: each joint within max_lead of its
    // measured position (a head that cannot follow, or was held, is led, not jumped).
    bool led = false;
    for (std::size_t j = 0; j < q.size() && j < now_q.size(); ++j) {
        const double c = std::clamp(q[j], now_q[j] - cfg_.max_lead_deg, now_q[j] + cfg_.max_lead_deg);
        led |= c != q[j];
        q[j] = c;
    }
    if (led) ++n_.lead_clamped;
    {
        std::lock_guard<std::mutex> lk(io_mu_);
        pending_ = std::move(q);  // newest wins
    }
    io_cv_.notify_one();
    last_sent_ = sp;
}

YarpRobot::Counters YarpRobot::counters() const {
    Counters c = n_;
    {
        std::lock_guard<std::mutex> lk(mu_);
        c.frames_dropped += inbox_dropped_;
    }
    c.reconnects = cams_[0]->reconnects() + cams_[1]->reconnects() + state_->reconnects();
    c.commands_sent = sent_;
    c.commands_failed = failed_;
    c.rpc_sent = rpc_sent_;
    c.rpc_refused = rpc_refused_;
    c.mode_ok = mode_ok_;
    c.streaming = streaming_;
    return c;
}

std::string YarpRobot::status() const {
    const Counters c = counters();
    std::string s = fmt::format("yarp: {}+{} frames, {} dropped, {} head states ({} dropped, {} repeated){}", c.frames[0],
                                c.frames[1], c.frames_dropped, c.states, c.states_dropped, c.states_repeated,
                                c.torso_states ? fmt::format(", {} torso states", c.torso_states) : std::string());
    if (cfg_.read_only) return s + ", read-only (nothing commanded), " + std::to_string(c.reconnects) + " reconnects";
    return s + fmt::format(", {} commands sent, {} failed, {} clamped to the limits, {} held within the lead of the measured joints, {}{}, {} reconnects", c.commands_sent,
                           c.commands_failed, c.joints_clamped, c.lead_clamped, c.streaming ? "streaming" : "not streaming",
                           c.stale ? " (state:o stale)" : "", c.reconnects);
}

}  // namespace panoview::robot
