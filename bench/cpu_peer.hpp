#pragma once
// The CPU peer of the shader path: the same splice and re-projection with
// OpenCV's cv::remap, maps computed from the same core functions (multi-threaded with
// cv::parallel_for_, as OpenCV runs remap itself). Used only by the benchmarks, which
// check that both paths produce the same image before timing them.
#include <opencv2/core.hpp>

#include "panoview/core/hmd_profile.hpp"
#include "panoview/core/panorama_geometry.hpp"
#include "panoview/core/stamped_frame.hpp"

namespace panoview::bench {

class CpuSplicer {
public:
    CpuSplicer(AtlasSize atlas, double radius_m, double feather_px);
    /// Computes this pose's maps over the footprint and composites the frame ("over",
    /// feathered, as splice.comp.glsl does; newest-wins is not modelled).
    void splice(const CameraModel& cam, const StampedFrame& f);
    const cv::Mat& atlas() const { return atlas_; }  ///< CV_8UC4, RGBA like the GPU atlas
    void clear() { atlas_.setTo(0); }

private:
    AtlasSize size_;
    double radius_, feather_;
    cv::Mat atlas_, mapx_, mapy_, weight_;
};

class CpuStereoPass {
public:
    CpuStereoPass(const HmdProfile& hmd, const std::array<CameraModel, 2>& cams, AtlasSize atlas, double radius_m);
    /// Maps for this HMD pose (three per eye: chromatic aberration), then remap per channel.
    /// Alpha of `out` is the atlas coverage seen through the green channel.
    void render(const std::array<const cv::Mat*, 2>& atlases, const YprDeg& hmd, cv::Mat& out);

private:
    HmdProfile hmd_;
    std::array<CameraModel, 2> cams_;
    AtlasSize atlas_;
    double radius_;
    std::array<std::array<cv::Mat, 3>, 2> tangents_;  ///< per eye, channel: CV_32FC2 tangents (pose-independent)
    cv::Mat mapx_, mapy_;
};

}  // namespace panoview::bench
