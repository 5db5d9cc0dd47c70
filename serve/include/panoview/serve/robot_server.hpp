#pragma once
// The robot side's loop: a robot::RobotSource (the simulated iCub, a real one over YARP, a
// camera rig, a frame directory) served to one operator through a net::RobotEndpoint.
// Each pass applies the newest head command (or the warm-up sweep's waypoint), advances
// the source to now, sends its eye frames and head states, and echoes reached commands for
// the operator's Δt1. Nothing the source or the link throws ends it: each error is logged
// (at most once per kind every 2 s, with a count of the rest) and the loop goes on.
#include <array>
#include <cstdint>
#include <functional>
#include <optional>
#include <stop_token>
#include <string>

#include "panoview/net/endpoints.hpp"
#include "panoview/robot/source.hpp"
#include "panoview/robot/stereo_depth.hpp"

namespace panoview::serve {

struct RobotServerConfig {
    /// Where and how to serve; the description is filled in from the source.
    net::RobotEndpoint::Config endpoint;
    TimeNs duration_ns = 0;  ///< 0: until stopped
    /// Serve one operator: stop once the operator that connected has left (the duration
    /// is then a deadline).
    bool once = false;
    bool warm_up = false;    ///< sweep at the start (the operator can also ask for it)
    /// The warm-up sweep: none for a source without a head (make_sweep below).
    std::optional<robot::WarmUpSweep> sweep;
    TimeNs waypoint_ns = 1'600'000'000;  ///< time at each sweep waypoint
    TimeNs report_every_ns = 2'000'000'000;
    TimeNs pass_sleep_ns = 2'000'000;  ///< between passes
    /// Told the bound port once listening (in-process users pass port 0).
    std::function<void(std::uint16_t)> on_listening;
    /// In-process users (the evaluation): the source's true head orientation, each pass,
    /// with the time it is true at (RobotSource::true_head).
    std::function<void(TimeNs, const YprDeg&)> on_truth;
    /// Stereo matching of each pair the source gives (--depth stereo, docs/depth.md): its
    /// range images go with the frames. A source whose cameras are no stereo pair is refused
    /// at construction.
    std::optional<robot::StereoDepthConfig> stereo_depth;
};

/// The sweep a source's configuration asks for, or none where it has no head.
std::optional<robot::WarmUpSweep> make_sweep(const robot::RobotSource& src, const robot::RobotConfig& cfg);

/// What a run did: the program's exit status comes from it.
struct RobotServerSummary {
    bool ever_connected = false;
    std::array<std::uint64_t, 2> frames{0, 0};  ///< eye frames the source produced, per eye
    std::uint64_t head_commands = 0;
    std::uint64_t errors = 0;  ///< errors survived (source, frames, head states)
    std::uint64_t depth_pairs = 0;  ///< stereo pairs matched (with stereo_depth)
    double seconds = 0;
    /// Empty when the run served an operator and had frames to serve; else why not.
    std::string failure() const;
};

class RobotServer {
public:
    /// Binds the endpoint (throws panoview::Error when it cannot).
    RobotServer(robot::RobotSource& source, RobotServerConfig cfg);
    ~RobotServer();
    std::uint16_t port() const;
    /// Serves until `stop` is requested or the duration is over.
    RobotServerSummary run(std::stop_token stop);

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace panoview::serve
