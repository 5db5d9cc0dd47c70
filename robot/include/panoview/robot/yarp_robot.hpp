#pragma once
// A real iCub (or the iCub simulator) as a RobotSource, over YARP (net/yarp): the eye
// cameras and the head state come in, head commands go out, and panoview's own protocol
// carries them to the operator like any other source's (docs/icub.md).
//
// Stamping: each camera frame's envelope time (the sender's clock) is moved onto this
// machine's monotonic clock (the envelope is wall-clock time, so the mapping assumes the
// robot's clock is NTP-synchronised with this one; `stamp_offset_ns` corrects a known
// camera latency), then the head joints are interpolated between the two encoder
// samples around it and that eye's orientation composed from the neck and eye joints.
//
// Commands: the operator's target goes through a SafetyGuard built from the configured
// joint limits; its setpoint streams to command:i as position-direct ([ipod][dpos], the
// paper's direct position control) or position moves ([ipos][poss]). When the operator's
// stream stops, the guard's watchdog engages and streaming stops: the head holds.
#include <array>
#include <map>
#include <deque>
#include <memory>
#include <mutex>
#include <optional>

#include "panoview/robot/head.hpp"
#include "panoview/robot/import.hpp"
#include "panoview/robot/source.hpp"
#include "panoview/yarp/client.hpp"

namespace panoview::robot {

struct YarpRobotConfig {
    std::string robot = "/icub";        ///< port prefix: /icub, /icubSim
    std::string local = "/panoview";    ///< prefix of panoview's own port names
    std::string name_server;            ///< HOST:PORT; empty: yarp.conf, else 127.0.0.1:10000
    yarp::WireVersion wire = yarp::WireVersion::Yarp4;
    yarp::Carrier carrier = yarp::Carrier::Tcp;
    yarp::PortReader::Mode read_mode = yarp::PortReader::Mode::Reverse;
    std::string rpc_port = "/head/nws/rpc:i";  ///< YARP 3.x: /head/rpc:i
    bool position_direct = true;        ///< false: position moves
    double command_hz = 50;
    TimeNs stamp_offset_ns = 0;         ///< added to camera envelope times
    bool hold_eyes = true;              ///< command the eye joints to 0 (and check they are)
    std::array<CameraModel, 2> cameras;
    double fps = 30, encoder_hz = 100;  ///< what the ports are expected to deliver
    GuardConfig guard;                  ///< limits: the neck's
    IcubJointMap joints;
    int joint_count = 6;
    yarp::Ms log_interval{2000};            ///< at most one log line per kind per this
};

class YarpRobot : public RobotSource {
public:
    YarpRobot(const YarpRobotConfig& cfg, TimeNs start_ns);
    ~YarpRobot() override;
    std::string name() const override { return cfg_.robot + " (YARP)"; }
    std::array<CameraModel, 2> cameras() const override { return cfg_.cameras; }
    HeadLimits limits() const override { return cfg_.guard.limits; }
    HeadLimits commanded_limits() const override { return guard_.safe_limits(); }
    double frame_rate_hz() const override { return cfg_.fps; }
    double encoder_rate_hz() const override { return cfg_.encoder_hz; }
    bool command(const YprDeg& target, TimeNs now) override;
    void advance_to(TimeNs now, std::vector<StereoFrame>& frames, std::vector<EncoderSample>& states) override;

    struct Counters {
        std::uint64_t frames[2] = {0, 0}, frames_dropped = 0, states = 0, states_dropped = 0;
        std::uint64_t commands_sent = 0, commands_failed = 0, reconnects = 0, joints_clamped = 0;
    };
    Counters counters() const;
    const SafetyGuard& guard() const { return guard_; }
    /// Wall clock (envelopes) to this machine's monotonic clock, as measured at start.
    TimeNs wall_to_monotonic(TimeNs wall_ns) const { return wall_ns + wall_to_mono_ns_; }

private:
    struct Received {
        std::optional<yarp::Envelope> env;
        std::vector<std::uint8_t> payload;
    };
    struct Joints {
        TimeNs t;
        std::vector<double> q;
    };
    void log(const std::string& kind, const std::string& text);
    std::optional<std::vector<double>> joints_at(TimeNs t, TimeNs* gap) const;

    YarpRobotConfig cfg_;
    TimeNs wall_to_mono_ns_ = 0;
    SafetyGuard guard_;
    std::unique_ptr<yarp::PortReader> cams_[2], state_;
    std::unique_ptr<yarp::PortWriter> cmd_, rpc_port_;
    mutable std::mutex mu_;  ///< guards the inboxes (filled on the readers' threads)
    std::deque<Received> inbox_cam_[2], inbox_state_;
    std::deque<Received> waiting_[2];  ///< frames newer than the newest encoder sample
    std::deque<Joints> history_;  ///< encoder samples, monotonic clock
    std::uint64_t seq_[2] = {0, 0};
    TimeNs last_step_ = -1, next_command_ = 0;
    bool eyes_checked_ = false;
    bool rpc_done_ = false;
    bool have_command_ = false;
    std::optional<YprDeg> last_sent_;
    std::deque<StampedFrame> pending_[2];  ///< waiting for the other eye
    Counters n_;
    std::mutex log_mu_;
    std::map<std::string, TimeNs> last_log_;
    std::map<std::string, std::uint64_t> suppressed_;
};

}  // namespace panoview::robot
