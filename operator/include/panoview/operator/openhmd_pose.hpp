#pragma once
// The HMD's orientation from OpenHMD (Debian's libopenhmd): a real DK2 or any headset it
// supports, or its "HMD Null Device" when there is no hardware.
//
// OpenHMD fuses the IMU's reports when it is updated, and a DK2 sends 500 a second into a
// kernel queue that holds 64: a display loop that updates it once a frame loses reports
// (and integrates over the gap) whenever a frame takes longer than ~0.1 s. So a thread of
// its own updates OpenHMD every millisecond and keeps the newest orientation; sample()
// only reads that, and every OpenHMD call after the device is open is on that thread.
#include <atomic>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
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
    /// The newest orientation OpenHMD's fusion gave (the device's own updater thread).
    YprDeg sample(TimeNs now) override;
    /// How often the updater has updated OpenHMD so far (it never waits for sample()).
    std::uint64_t updates() const { return updates_.load(); }

private:
    void run();
    void* ctx_ = nullptr;
    void* dev_ = nullptr;
    std::string product_;
    mutable std::mutex mu_;
    YprDeg newest_;
    std::atomic<std::uint64_t> updates_{0};
    std::atomic<bool> stop_{false};
    std::thread updater_;
};

}  // namespace panoview::op
