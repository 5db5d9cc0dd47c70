#pragma once
// OpenXR's views and layers as plain data, and the pure functions between them and
// panoview's types: no OpenXR header here, so they are unit-tested without a runtime.
//
// Frames: OpenXR's spaces are x right, y up, z backward (forward is -z); panoview's are
// REP-103 (x forward, y left, z up). R_rep = C R_xr C^T with C = kRepFromXr below.
#include <array>
#include <string>

#include "panoview/core/hmd_profile.hpp"
#include "panoview/core/orientation.hpp"

namespace panoview::xr {

/// A view's field of view as OpenXR gives it: angles in radians, left and down negative.
struct Fov {
    double left = 0, right = 0, up = 0, down = 0;
    bool operator==(const Fov&) const = default;
};

/// An orientation and position in an OpenXR space, OpenXR's axes (a unit quaternion
/// x, y, z, w and metres).
struct XrPoseData {
    Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
    Vec3 position_m = Vec3::Zero();
};

/// OpenXR axes -> REP-103 axes: p_rep = kRepFromXr() * p_xr.
const Mat3& rep_from_xr();
/// R_world_head in panoview's terms for an OpenXR orientation in the app's space.
YprDeg ypr_from_xr(const Eigen::Quaterniond& q_xr);
/// The OpenXR orientation of a panoview one (the inverse of ypr_from_xr).
Eigen::Quaterniond xr_from_ypr(const YprDeg& ypr);
/// The heading of an OpenXR orientation: the turn about OpenXR's up (+y) that brings
/// straight ahead (-z) under where it looks, whatever its pitch and roll (radians, left
/// positive). What recentring undoes.
double heading_rad(const Eigen::Quaterniond& q_xr);
/// Whether a pose from a runtime (or about to go to one) is usable: finite, and a unit
/// quaternion within 1e-3.
bool valid_pose(const XrPoseData& p);

/// How panoview renders the runtime's two views: one pinhole per eye at a common focal
/// length (square pixels), both eyes in one image side by side, each eye's field at least
/// the runtime's. `rendered` are the fields the pictures really cover: what the
/// projection layer must declare.
struct ViewLayout {
    HmdProfile profile;          ///< distortion-free: the runtime owns the lens
    std::array<Fov, 2> rendered;
    int eye_width_px = 0, eye_height_px = 0;
};
/// `width_px`: the runtime's recommended width per eye; the height follows from the
/// fields at square pixels. `eye_rotation`: each view's orientation relative to the head
/// (usually none; canted displays differ). Throws panoview::Error("xr: views", ...) for a
/// field that is not finite, is inverted (left >= right or down >= up) or reaches 90 deg.
ViewLayout layout_views(const std::array<Fov, 2>& fov, int width_px, double refresh_hz,
                        const std::array<YprDeg, 2>& eye_rotation);

/// Which layers panoview hands the runtime (docs/openxr.md).
enum class LayerMode {
    Projection,  ///< the stereo pass renders each eye's view at the predicted pose
    Equirect     ///< each eye's atlas as an equirect2 layer; the runtime re-projects it
};
const char* layer_mode_name(LayerMode m);
/// "projection" or "equirect"; throws naming a bad one.
LayerMode parse_layer_mode(const std::string& s);

/// An equirect2 layer's geometry for a full-sphere atlas, checked before it can reach a
/// runtime (Monado does not check a negative radius): radius finite and in (0, 1e4] m
/// (OpenXR's "infinite" +inf is allowed), pose valid. Throws panoview::Error("xr: equirect
/// layer", ...) naming the bad value.
struct EquirectGeometry {
    XrPoseData pose;
    double radius_m = 3.0;
    double central_horizontal_angle = 2 * kPi;
    double upper_vertical_angle = kPi / 2;
    double lower_vertical_angle = -kPi / 2;
};
void check_equirect(const EquirectGeometry& g);

/// A quad layer (the status panel): size in metres, finite and positive, pose valid.
struct QuadGeometry {
    XrPoseData pose;
    double width_m = 0, height_m = 0;
};
void check_quad(const QuadGeometry& q);

}  // namespace panoview::xr
