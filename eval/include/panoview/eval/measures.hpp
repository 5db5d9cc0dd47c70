#pragma once
// The evaluation's measures, as pure functions (docs/evaluation.md):
//   β_off: the angle between where an image is shown and where it belongs, with or without
//          the eyes' parallax;
//   the perceived-latency search: how long ago the operator last looked where a shown
//          image looks;
//   the paper's filming method: a 60 fps film of the display, each head turn's onset found
//          in it and the film frames counted until the picture changes;
//   fill episodes: how long the centre of view stayed unseen each time it turned to where
//          no frame had reached.
#include <array>
#include <cstddef>
#include <vector>

#include "panoview/core/camera_model.hpp"
#include "panoview/core/clock.hpp"
#include "panoview/core/image.hpp"
#include "panoview/core/orientation.hpp"

namespace panoview::eval {

/// An orientation track: samples in time order.
struct PoseSample {
    TimeNs t = 0;
    YprDeg ypr;
};
using Track = std::vector<PoseSample>;
/// Interpolated (held beyond the ends). The track must not be empty.
YprDeg sample_at(const Track& track, TimeNs t);

/// Shown against true orientation: signed yaw (wrapped to ±180) and pitch differences and
/// the whole rotation between them, in degrees.
struct BetaOff {
    double yaw = 0, pitch = 0, angle = 0;
};
BetaOff beta_off(const YprDeg& shown, const YprDeg& truth);

/// β_off with the eyes' parallax (degrees): the point on the capturing eye's optical axis,
/// depth_m from the eye (0: infinitely far), captured with the head at `truth`; where it
/// is drawn against where it belongs, both seen from the operator's eye with the head at
/// `hmd`. Direct mode draws it head-locked along the eye's axis; panoramic mode splices it
/// at the stamped pose `shown` onto that eye's sphere of radius_m (centred where the eye
/// sits with the head at rest: each eye's panorama is its own). The eyes sit
/// off the neck's rotation centre, so the sphere is right only for points on it.
/// `head_position_m`: the operator's head displaced from where the view was centred (a 6-DoF
/// headset), which moves the eye it views from.
double beta_with_parallax(const CameraModel& cam, const YprDeg& truth, const YprDeg& shown, const YprDeg& hmd,
                          bool direct, double radius_m, double depth_m, const Vec3& head_position_m = Vec3::Zero());

/// The same for the depth-aware panorama (docs/depth.md): the splice puts the point at the
/// range its depth source gave (`estimated_m`, from the stamped pose's camera along its
/// axis; <= 0 unknown: the sphere, as beta_with_parallax), and the view sees it from the
/// operator's eye.
double beta_with_depth(const CameraModel& cam, const YprDeg& truth, const YprDeg& shown, const YprDeg& hmd,
                       double radius_m, double depth_m, double estimated_m, const Vec3& head_position_m = Vec3::Zero());

/// The evaluation's head translation (an assumption, docs/evaluation.md): a seated operator's
/// sway, world frame, metres: +-10 cm sideways (period 4.3 s), +-3 cm forward (3.1 s),
/// +-2 cm up (5.7 s), incommensurate with each other and with the turns.
Vec3 head_sway_m(double t_s);

/// The perceived-latency search: the most recent time at or before `t` (searched back in
/// `step_ns` steps, within `horizon_ns` and the track's start) when the track was within
/// `tolerance_deg` of `looks`; where it never was, the closest time. Returns t minus it.
TimeNs look_back_ns(const Track& hmd, TimeNs t, const YprDeg& looks, double tolerance_deg = 0.5,
                    TimeNs step_ns = 2'000'000, TimeNs horizon_ns = 4'000'000'000);

/// A displayed picture reduced to what a film of the HMD would show of the left eye: the
/// central half of its viewport (the left half of a side-by-side picture) as 16 x 16
/// mean grey levels (0..255).
using Signature = std::array<float, 256>;
Signature signature(const Image& rgba);
/// Mean absolute difference of two signatures, in grey levels.
double signature_diff(const Signature& a, const Signature& b);

struct View {
    TimeNs t = 0;  ///< when it was displayed
    Signature sig;
};
constexpr TimeNs kFilmFrameNs = 16'666'667;  ///< a 60 fps film
struct FilmResult {
    std::vector<double> latency_ms;  ///< per turn, whole film frames from onset to change
    std::size_t discarded = 0;       ///< onsets whose picture had not settled before them
};
/// The paper's method on a simulation: `views` (displayed pictures, in time order) filmed
/// at 60 fps from t0 (each film frame shows the newest picture displayed by then);
/// `hmd_at[k]` is the head at film frame k. A turn's onset: the head 0.5° from where it
/// rested for half a second; its latency: film frames until the picture differs from the
/// one at rest by clearly more than it changed at rest (3x, at least 2 grey levels). An
/// onset whose picture changed by over 4 grey levels at rest (the robot still settling)
/// is discarded and counted.
FilmResult film(const std::vector<View>& views, const std::vector<YprDeg>& hmd_at, TimeNs t0);

/// Fill episodes: per display frame, its time and whether a frame covered the centre of
/// view; each run of uncovered frames ended by a covered one gives its duration (ms, from
/// the first uncovered frame to the covering one). An episode open at the end is left out.
std::vector<double> fill_episodes_ms(const std::vector<std::pair<TimeNs, bool>>& covered);

struct Stat {
    double mean = 0, sd = 0, min = 0, max = 0, rms = 0;
    std::size_t n = 0;
};
/// Population statistics; all zero for no values.
Stat stat(const std::vector<double>& v);

/// The q-quantile (0..1) of the values, linearly interpolated between order statistics
/// (q = 0: the minimum, 1: the maximum). Throws for no values or q outside [0, 1].
double quantile(std::vector<double> v, double q);

/// A signed error's spread as the paper reports its "±15°": the central 95 % (the 2.5th to
/// 97.5th percentiles) and the extremes.
struct SignedRange {
    double p2_5 = 0, p97_5 = 0, min = 0, max = 0;
    std::size_t n = 0;
};
/// All zero (n = 0) for no values.
SignedRange signed_range(const std::vector<double>& v);

}  // namespace panoview::eval
