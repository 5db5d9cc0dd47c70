#pragma once
// Where the operator's head orientation comes from. Scripted motions reproduce the
// paper's horizontal, vertical and freeform sweeps (and step turns); a recorded track
// replays a CSV; the mouse and keys turn a desk view. OpenHMD: openhmd_pose.hpp.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "panoview/core/clock.hpp"
#include "panoview/core/orientation.hpp"
#include "panoview/io/orientation_track.hpp"

namespace panoview::op {

class PoseSource {
public:
    virtual ~PoseSource() = default;
    virtual std::string name() const = 0;
    /// The HMD orientation at `now` (sampled as late as possible by the compositor).
    virtual YprDeg sample(TimeNs now) = 0;
    /// The orientation at any time, for sources that are a function of time (scripted
    /// motions, tracks): what the latency log compares the rendered (predicted) view with
    /// when it is seen. Live sources cannot say: nullopt.
    virtual std::optional<YprDeg> truth(TimeNs) { return std::nullopt; }
    /// Whether its recent motion says where it will be (a head turns with inertia): the
    /// compositor predicts only then. Mouse and keyboard jump (an arrow key turns 5 deg at
    /// once), and a jump extrapolated overshoots.
    virtual bool predictable() const { return true; }
    /// The head's position (world frame, metres) from where the view was centred, for
    /// sources that know it (6-DoF): the eyes move with it (docs/depth.md). Others: none.
    virtual Vec3 position(TimeNs) { return Vec3::Zero(); }
};

class ScriptedMotion : public PoseSource {
public:
    enum class Kind { Still, Horizontal, Vertical, Freeform, Step };
    /// Horizontal: yaw = A sin(2 pi t / T); vertical: pitch = 0.6 A sin(...); freeform:
    /// both at incommensurate rates (diagonals included), as in the paper's Fig. 5.
    /// Step: still at yaw 0 for T/2, a quick turn to yaw A (smoothstep over kStepTurnS),
    /// still, back at T, and so on: clear motion onsets, as the paper's latency filming used.
    ScriptedMotion(Kind kind, double amplitude_deg, double period_s, TimeNs start_ns);
    static Kind parse_kind(const std::string& s);
    static constexpr double kStepTurnS = 0.2;
    std::string name() const override;
    YprDeg sample(TimeNs now) override;
    std::optional<YprDeg> truth(TimeNs t) override { return sample(t); }
    /// A seated operator's sway (core seated_sway_m) of this amplitude (0: none, the default).
    void set_sway(double amplitude_m) { sway_m_ = amplitude_m; }
    Vec3 position(TimeNs now) override;

private:
    Kind kind_;
    double amplitude_, period_;
    TimeNs start_;
    double sway_m_ = 0;
};

/// A recorded track: CSV "time_ms,yaw_deg,pitch_deg,roll_deg", linearly interpolated,
/// times from the start of the run; held at its ends.
/// Mouse and keyboard, for use at a desk: drag with the left button to look around
/// (0.15 deg per pixel), arrow keys for 5 deg steps. Feed it with the window's events.
class DeskPose : public PoseSource {
public:
    std::string name() const override { return "mouse and keyboard"; }
    YprDeg sample(TimeNs) override { return pose_; }
    bool predictable() const override { return false; }
    void drag(double dx_px, double dy_px);
    void key(int glfw_key);

private:
    YprDeg pose_;
};

class TrackPose : public PoseSource {
public:
    TrackPose(const std::filesystem::path& csv, TimeNs start_ns);
    std::string name() const override { return "track " + file_; }
    YprDeg sample(TimeNs now) override;
    std::optional<YprDeg> truth(TimeNs t) override { return sample(t); }

private:
    std::string file_;
    TimeNs start_;
    io::OrientationTrack track_;
};

}  // namespace panoview::op
