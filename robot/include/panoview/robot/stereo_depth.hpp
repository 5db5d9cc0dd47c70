#pragma once
// Depth from the robot's own stereo pair, on the robot side (docs/depth.md): each pair
// rectified with the cameras' calibration (OpenCV's stereoRectify on their intrinsics,
// distortion and head-fixed extrinsics), matched by OpenCV's semi-global block matcher at
// half resolution, both ways (left on right and right on left, so each eye gets a range
// image of its own and a left-right check drops occlusions and mismatches), and turned
// into each eye's range image, aligned with its own (distorted) pixels. What does not
// match, or lies nearer than trusted, is unknown: the operator keeps its prior surface there.
#include <array>
#include <memory>
#include <vector>

#include "panoview/core/camera_model.hpp"
#include "panoview/core/depth.hpp"
#include "panoview/core/image.hpp"
#include "panoview/core/stamped_frame.hpp"

namespace panoview::robot {

struct StereoDepthConfig {
    double near_m = DepthLimits{}.near_m;  ///< the search covers disparities down to this range
    int block_px = 5;                       ///< matching window (odd)
    /// Largest disagreement (half-resolution pixels) between the two ways' disparities.
    double lr_tolerance_px = 1.0;
    /// A pair's two exposures may differ by at most this (unsynchronised cameras); the head
    /// must have turned less than max_head_motion_deg between them.
    TimeNs max_pair_skew_ns = 5'000'000;
    double max_head_motion_deg = 0.1;
    /// Match at most every `every`-th pair (1: each): frames between keep the operator's
    /// last surface (docs/depth.md).
    int every = 1;
};

class StereoDepth {
public:
    /// Throws panoview::Error where the two cameras cannot form a stereo pair (sizes
    /// differ, no baseline).
    StereoDepth(const std::array<CameraModel, 2>& cameras, StereoDepthConfig cfg = {});
    ~StereoDepth();
    StereoDepth(const StereoDepth&) = delete;
    StereoDepth& operator=(const StereoDepth&) = delete;

    /// Range images (half the images' size) for a pair captured together. Throws
    /// panoview::Error for images that do not fit the cameras.
    std::array<DepthImage, 2> compute(const Image& left, const Image& right);

    /// The robot side's use: pairs the eyes' frames in `frames` (the newest left and right
    /// whose exposures and head orientations agree, of those in the vector) and attaches
    /// each pair's range images; others are left as they are. Returns the pairs matched.
    int attach(std::vector<StampedFrame>& frames);

    double baseline_m() const;
    std::uint64_t pairs_matched() const { return matched_; }

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
    std::uint64_t matched_ = 0, pairs_seen_ = 0;
};

}  // namespace panoview::robot
