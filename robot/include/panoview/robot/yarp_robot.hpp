#pragma once
// A real iCub (or the iCub simulator) as a RobotSource, over YARP (yarp/): the eye
// cameras, the head state and (where there is one) the torso state come in, head commands
// go out, and panoview's own protocol carries them to the operator like any other
// source's (docs/icub.md).
//
// Stamping: each camera frame is its own frame (the two cameras are not synchronised). Its
// envelope time (the sender's clock) is moved onto this machine's monotonic clock (the
// envelope is wall-clock time, so the mapping assumes the robot's clock is NTP-synchronised
// with this one; `stamp_offset_ns` corrects a known camera latency), then the head and
// torso joints are interpolated between the encoder samples around it and that eye's
// orientation composed from torso, neck and eye joints.
//
// Commands: the operator's target goes through a SafetyGuard built from the configured
// joint limits; its setpoint streams to command:i as position-direct ([ipod][dpos], the
// paper's direct position control) or position moves ([ipos][poss]). Safe on first
// contact: whenever nothing is streaming (before the first command, after the watchdog,
// while state:o is stale, after a reconnect) the setpoint is where the encoders say the
// head stands, so streaming always resumes from there, and no command is ever farther than
// `max_lead_deg` from the measured joints. Every write, RPC and name-server look-up runs
// on threads of their own: advance_to never waits on YARP.
#include <array>
#include <atomic>
#include <condition_variable>
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>

#include "panoview/core/log_limiter.hpp"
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
    bool read_only = false;             ///< read cameras and state, never command (no RPC either)
    bool torso = true;                  ///< compose /ROBOT/torso/state:o where it exists
    double command_hz = 50;
    TimeNs stamp_offset_ns = 0;         ///< added to camera envelope times
    bool hold_eyes = true;              ///< command the eye joints to 0 (and check they are)
    double eye_velocity_deg_s = 30;     ///< how fast held eyes are brought to 0
    TimeNs state_stale_ns = 300'000'000;  ///< no state:o for this long: commands stop
    double max_lead_deg = 10;           ///< a command never leads the measured joints by more
    /// How long the first control-mode RPC waits for stateExt:o to tell the joints' modes
    /// (restored at exit); without them position mode [pos] is restored.
    TimeNs modes_wait_ns = 2'000'000'000;
    std::array<CameraModel, 2> cameras;
    double fps = 30, encoder_hz = 100;  ///< what the ports are expected to deliver
    GuardConfig guard;                  ///< limits: the neck's
    IcubJointMap joints;
    int joint_count = 6;
    yarp::Ms log_interval{2000};            ///< at most one log line per kind per this
    void validate(const std::string& where) const;
};

class YarpRobot : public RobotSource {
public:
    YarpRobot(const YarpRobotConfig& cfg, TimeNs start_ns);
    /// Stops streaming and gives the joints back the control mode they had (or, when it
    /// could not be read, position mode) if panoview changed it.
    ~YarpRobot() override;
    std::string name() const override { return cfg_.robot + " (YARP)"; }
    std::array<CameraModel, 2> cameras() const override { return cfg_.cameras; }
    HeadLimits limits() const override { return cfg_.guard.limits; }
    HeadLimits commanded_limits() const override { return guard_.safe_limits(); }
    double frame_rate_hz() const override { return cfg_.fps; }
    double encoder_rate_hz() const override { return cfg_.encoder_hz; }
    bool command(const YprDeg& target, TimeNs now) override;
    void advance_to(TimeNs now, std::vector<StampedFrame>& frames, std::vector<EncoderSample>& states) override;

    struct Counters {
        std::uint64_t frames[2] = {0, 0}, frames_dropped = 0, states = 0, states_dropped = 0, states_repeated = 0;
        std::uint64_t commands_sent = 0, commands_failed = 0, reconnects = 0, joints_clamped = 0, lead_clamped = 0;
        std::uint64_t rpc_sent = 0, rpc_refused = 0, streaming_stops = 0, torso_states = 0;
        bool streaming = false, stale = true, mode_ok = false;
    };
    Counters counters() const;
    std::string status() const override;
    bool has_head() const override { return true; }
    const SafetyGuard& guard() const { return guard_; }
    /// Wall clock (envelopes) to this machine's monotonic clock, as measured at start.
    TimeNs wall_to_monotonic(TimeNs wall_ns) const { return wall_ns + wall_to_mono_ns_; }

private:
    struct Received {
        std::optional<yarp::Envelope> env;
        std::vector<std::uint8_t> payload;
        TimeNs arrived_ns = 0;
    };
    struct Joints {
        TimeNs t;
        std::vector<double> q;
    };
    void log(const std::string& kind, const std::string& text);
    void take_states(std::deque<Received>& in, std::deque<Joints>& history, int needed, const char* kind,
                     std::vector<EncoderSample>* states);
    void stamp_frames(int eye, std::deque<Received>& in, std::vector<StampedFrame>& frames);
    void stream(TimeNs now);
    void writer_loop();  ///< the commands' and RPCs' own thread

    YarpRobotConfig cfg_;
    TimeNs wall_to_mono_ns_ = 0;
    SafetyGuard guard_;
    std::unique_ptr<yarp::PortReader> cams_[2], state_, state_ext_, torso_;
    mutable std::mutex mu_;  ///< guards the inboxes (filled on the readers' threads)
    std::deque<Received> inbox_cam_[2], inbox_state_, inbox_torso_;
    std::optional<std::vector<std::uint8_t>> state_ext_newest_;
    std::uint64_t inbox_dropped_ = 0;  ///< messages the loop was too late for (under mu_)
    std::deque<Received> waiting_[2];  ///< frames newer than the newest encoder sample
    std::deque<Joints> history_, torso_history_;  ///< encoder samples, monotonic clock
    TimeNs last_state_arrival_ = -1;
    std::uint64_t seq_[2] = {0, 0};
    TimeNs last_step_ = -1, next_command_ = 0;
    std::uint64_t state_reconnects_seen_ = 0;
    bool eyes_checked_ = false, have_command_ = false, streaming_ = false;
    std::array<double, 3> eyes_sp_{0, 0, 0};  ///< tilt, version, vergence as last commanded
    std::optional<YprDeg> last_sent_;
    Counters n_;

    // The writer thread's side: the newest command (newest wins: a queue of one).
    std::thread writer_;
    mutable std::mutex io_mu_;
    std::condition_variable io_cv_;
    bool io_stop_ = false;
    std::optional<std::vector<double>> pending_;
    bool want_mode_ = false;         ///< the loop wants to stream: set the joints' mode
    std::vector<double> measured_q_;  ///< the newest measured joints (the mode switch starts there)
    bool mode_stale_ = false;        ///< the head restarted or reconnected: set it again
    std::atomic<bool> mode_ok_{false};
    std::atomic<std::uint64_t> sent_{0}, failed_{0}, rpc_sent_{0}, rpc_refused_{0};
    std::optional<std::vector<std::uint32_t>> previous_modes_;
    bool modes_changed_ = false;

    LogLimiter log_limit_;
    std::atomic<bool> torso_absent_logged_{false}, torso_seen_logged_{false};
};

}  // namespace panoview::robot
