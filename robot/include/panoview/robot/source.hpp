#pragma once
// A robot as the operator side sees it: two eye cameras with stamped frames, head state,
// head commands. The simulated iCub, a replayed frame directory, a camera rig and a real
// iCub over YARP all implement it, so they are interchangeable.
//
// Each eye frame is its own unit, with its own capture time and its own eye's orientation:
// a real robot's two cameras are not synchronised, so nothing here pairs them.
#include <array>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "panoview/core/camera_model.hpp"
#include "panoview/core/head_limits.hpp"
#include "panoview/core/stamped_frame.hpp"
#include "panoview/robot/head.hpp"

namespace panoview::robot {

/// A robot's description as a data file (assets/robots/*.json, docs/robot.md).
struct RobotConfig {
    std::string name = "icubSim";
    GuardConfig guard;
    MechanicsConfig mechanics = MechanicsConfig::direct();
    EncoderConfig encoders;
    std::array<CameraModel, 2> cameras;
    double fps = 30;
    bool distort = true;  ///< simulated images carry the cameras' lens distortion
    /// The simulator attaches each eye frame's true range image (--depth true, docs/depth.md).
    bool true_depth = false;
    double warm_up_fraction = 0.9;          ///< how far towards each corner of the safe range
    TimeNs warm_up_dwell_ns = 400'000'000;  ///< pause at each waypoint
};
/// Throws panoview::Error naming the file and the key.
RobotConfig load_robot_config(const std::filesystem::path& file);

class RobotSource {
public:
    virtual ~RobotSource() = default;
    virtual std::string name() const = 0;
    virtual std::array<CameraModel, 2> cameras() const = 0;
    virtual HeadLimits limits() const = 0;
    /// Where a command's target ends up after the guard's clamping (limits less margins).
    virtual HeadLimits commanded_limits() const { return limits(); }
    /// Whether commands move a head (a recording or a camera rig has none to sweep).
    virtual bool has_head() const { return false; }
    /// One line on how it is doing, for the robot's periodic report (empty: nothing to say).
    virtual std::string status() const { return {}; }
    /// The head's true orientation with the time it is true at, where the source knows it
    /// (a simulator does; a real robot has only its encoders): the evaluation's ground
    /// truth. The time is the source's own: a simulator runs its head a little past the
    /// `now` of advance_to, so the encoder samples around each exposure exist.
    virtual std::optional<EncoderSample> true_head() const { return std::nullopt; }
    virtual double frame_rate_hz() const = 0;
    virtual double encoder_rate_hz() const = 0;
    /// A head command (through the safety guard where there is a head). False if refused.
    virtual bool command(const YprDeg& target, TimeNs now) = 0;
    /// Run up to `now`: eye frames captured and encoder samples taken meanwhile are
    /// appended (each eye's frames in capture order; the two eyes interleave freely).
    virtual void advance_to(TimeNs now, std::vector<StampedFrame>& frames, std::vector<EncoderSample>& states) = 0;
};

/// The paper's warm-up: centre, then four points near the corners of the joint range,
/// then centre; `fraction` of the way to each corner (1 = the safe limits).
struct WarmUpSweep {
    std::vector<YprDeg> waypoints;
    TimeNs dwell_ns = 400'000'000;  ///< time at each waypoint once reached
    static WarmUpSweep corners(const HeadLimits& safe, double fraction = 0.9);
};

/// Runs a sweep on a source in simulated time; returns the eye frames it produced.
std::vector<StampedFrame> run_warm_up(RobotSource& src, const WarmUpSweep& sweep, TimeNs start_ns,
                                     TimeNs settle_ns = 1'200'000'000);

/// The reachable field (every direction some head pose within `limits` lets an eye see),
/// sampled on a lon/lat grid, and how much of it frames taken at given head poses have
/// covered so far: add() one pose at a time for coverage over time.
class CoverageTracker {
public:
    CoverageTracker(const CameraModel& cam, const HeadLimits& limits, double step_deg = 0.5);
    void add(const YprDeg& head);
    double fraction() const { return cells_.empty() ? 0.0 : double(seen_) / double(cells_.size()); }

private:
    const CameraModel* cam_;
    double cos_reach_ = 0;  ///< cells farther than this from a camera's axis cannot be in its image
    std::vector<Vec3> cells_;
    std::vector<bool> covered_;
    std::size_t seen_ = 0;
};

/// Fraction of the reachable field covered by the given frames: 0.5 deg grid, the left
/// eye's frames.
double reachable_coverage(const std::vector<StampedFrame>& frames, const CameraModel& cam, const HeadLimits& limits);

}  // namespace panoview::robot
