#pragma once
// The two ends of a panoview link over real sockets (standalone Asio).
//  - RobotEndpoint listens: TCP for the connect handshake and control (ordering matters),
//    UDP for frames, head state and clock pongs out, head commands and clock pings in.
//  - OperatorEndpoint connects: sends hello, receives the robot description, then
//    streams head commands and clock pings, receives frames (reassembled on the network
//    thread, decoded on a worker thread, never the caller's) and head state.
// Each runs its own network thread. Bad input is counted and logged (rate-limited), never
// thrown at the caller. A peer that vanishes and returns gets a new session; datagrams of
// an old session are dropped.
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "panoview/core/stamped_frame.hpp"
#include "panoview/net/clock_sync.hpp"
#include "panoview/net/link_emulator.hpp"
#include "panoview/net/protocol.hpp"
#include "panoview/net/stats.hpp"

namespace panoview::net {

using Clock = std::function<TimeNs()>;

/// "host:port" -> parts; throws panoview::Error naming the text.
std::pair<std::string, std::uint16_t> parse_address(const std::string& addr);

struct EndpointStats {
    std::vector<ChannelStats::Snapshot> channels;
    LinkEmulator::Counters link;  ///< this end's outgoing emulated link
    const ChannelStats::Snapshot* channel(const std::string& name) const;
    std::string format() const;
};

class RobotEndpoint {
public:
    struct Config {
        std::string host = "0.0.0.0";
        std::uint16_t port = 7800;  ///< TCP and UDP; 0 picks a free port (tests)
        RobotDescription description;
        LinkConfig link;  ///< robot -> operator
        ImageEncoding encoding = ImageEncoding::Jpeg;
        int jpeg_quality = 85;
        /// While rate control skips over half the frames, the quality steps down to this
        /// (at most jpeg_quality; equal to it: never lowered). net/quality_control.hpp.
        int min_jpeg_quality = 50;
        /// Recovery blocks per frame fragment (net/fec.hpp): 0 none; 0.1 rebuilds any frame
        /// that lost at most a tenth of its datagrams. At most 1.
        double fec_ratio = 0;
        /// The operator's reports say what share of fragments the link loses; the ratio
        /// follows it (twice it), from fec_ratio up to this (net/fec_control.hpp). At most
        /// fec_ratio: fixed.
        double fec_max_ratio = 0.5;
        /// Skip frames rather than queue them when the operator's reports show the link
        /// queueing (net/rate_control.hpp).
        bool rate_control = true;
        Clock clock;  ///< robot clock; default monotonic_now_ns
        TimeNs handshake_timeout_ns = 5'000'000'000;
    };
    explicit RobotEndpoint(Config cfg);
    ~RobotEndpoint();
    std::uint16_t port() const;
    bool operator_connected() const;
    std::uint32_t session() const;

    /// One eye frame, with its own stamp. Encodes (JPEG) on the caller's thread.
    /// Throws panoview::Error for a frame that cannot be sent (no image, bad pose).
    /// Without a connected operator the frame is counted as dropped ("no operator").
    void send_frame(const StampedFrame& f);
    void send_head_state(TimeNs time_ns, const YprDeg& ypr);
    /// A head command's echo (robot::CommandTracker makes them), for the operator's Δt1.
    void send_command_echo(const CommandEcho& e);

    /// Called on the network thread for each accepted (newest) head command.
    void on_head_command(std::function<void(const HeadCommand&)> cb);
    void on_control(std::function<void(ControlCommand)> cb);
    /// Tell the operator (over TCP, in order), e.g. WarmUpDone. Dropped without an operator.
    void send_control(ControlCommand c);

    EndpointStats stats() const;

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

class OperatorEndpoint {
public:
    struct Config {
        std::string host = "127.0.0.1";
        std::uint16_t port = 7800;
        std::string name = "operator";
        LinkConfig link;  ///< operator -> robot
        double ping_hz = 20;
        TimeNs max_frame_age_ns = 2'000'000'000;  ///< older frames are late: dropped
        std::size_t frame_queue = 8;              ///< decoded frames waiting per eye
        TimeNs reconnect_ns = 300'000'000;
        Clock clock;  ///< operator clock; default monotonic_now_ns
    };
    explicit OperatorEndpoint(Config cfg);
    ~OperatorEndpoint();

    bool connected() const;
    bool wait_connected(TimeNs timeout_ns) const;
    std::uint16_t udp_port() const;  ///< where this end receives datagrams
    std::optional<RobotDescription> description() const;

    /// `sampled_ns`: when the operator's pose behind it was sampled (operator clock; default
    /// now). The robot echoes it back (take_command_echoes) for Δt1.
    void send_head_command(const YprDeg& target, TimeNs sampled_ns = -1);
    void send_control(ControlCommand c);
    /// Warm-up-done notices received from the robot so far.
    std::uint64_t warm_ups_done() const;

    /// Decoded frames, oldest first, with capture times on the operator's clock.
    std::vector<StampedFrame> take_frames();
    bool wait_for_frames(TimeNs timeout_ns) const;
    /// A head command's round trip, every time on the operator's clock.
    struct CommandRoundTrip {
        TimeNs sampled_ns = 0;  ///< the operator's pose sample the command carried
        TimeNs applied_ns = 0;  ///< the robot applied it
        TimeNs reached_ns = 0;  ///< the head stood at its target (Δt1 = reached - sampled)
    };
    /// Echoes received since the last call, oldest first (bounded: the newest 256).
    std::vector<CommandRoundTrip> take_command_echoes();
    /// Every head state received since the last call (operator clock; the newest 4096).
    std::vector<HeadState> take_head_states();
    /// Newest head state, its time on the operator's clock.
    std::optional<HeadState> latest_head_state() const;
    ClockSync::Estimate clock_estimate() const;
    TimeNs now_ns() const;

    EndpointStats stats() const;

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace panoview::net
