#pragma once
// The HMD's orientation from OpenHMD (Debian's libopenhmd): a real DK2 or any headset it
// supports, or its "HMD Null Device" when there is no hardware.
#include <memory>
#include <string>
#include <vector>

#include "panoview/operator/pose_source.hpp"

namespace panoview::op {

/// OpenHMD's frame (OpenGL: x right, y up, z backward) -> panoview's (REP-103); pure, so
/// the convention is tested without hardware. Quaternion as OpenHMD gives it: x, y, z, w.
YprDeg ypr_from_openhmd_quat(const float q[4]);

class OpenHmdPose : public PoseSource {
public:
    struct Device {
        int index;
        std::string vendor, product, path;
    };
    /// Every device OpenHMD finds (the null device included).
    static std::vector<Device> list();
    /// Opens device `index` (default: the first real headset, else the null device).
    explicit OpenHmdPose(int index = -1);
    ~OpenHmdPose() override;
    std::string name() const override { return "OpenHMD " + product_; }
    YprDeg sample(TimeNs now) override;

private:
    void* ctx_ = nullptr;
    void* dev_ = nullptr;
    std::string product_;
};

}  // namespace panoview::op
