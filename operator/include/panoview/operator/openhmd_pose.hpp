#pragma once
// The HMD's orientation from OpenHMD (Debian's libopenhmd): a real DK2 or any headset it
// supports, or its "HMD Null Device" when there is no hardware.
//
// OpenHMD fuses the IMU's reports when it is updated, and a DK2 sends 500 a second into a
// kernel queue that holds 64: a display loop that updates it once a frame loses reports
// (and integrates over the gap) whenever a frame takes longer than ~0.1 s. So a thread of
// its own updates OpenHMD every millisecond and keeps the newest orientation; sample()
// only reads that, and every OpenHMD call after the device is open is on that thread.
#include <array>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "panoview/core/hmd_profile.hpp"
#include "panoview/operator/pose_source.hpp"

namespace panoview::op {

/// OpenHMD's frame (OpenGL: x right, y up, z backward) -> panoview's (REP-103); pure, so
/// the convention is tested without hardware. Quaternion as OpenHMD gives it: x, y, z, w.
YprDeg ypr_from_openhmd_quat(const float q[4]);

/// What an OpenHMD device says of its display, as it says it (OpenHMD's units: metres,
/// OpenGL's column-major projection matrices). A value the device would not give is NaN.
struct OpenHmdDisplay {
    std::string vendor, product, path;
    int screen_width_px = 0, screen_height_px = 0;  ///< the whole panel
    float screen_width_m = NAN, screen_height_m = NAN;
    float lens_separation_m = NAN, lens_vertical_position_m = NAN;
    std::array<std::array<float, 16>, 2> projection{};  ///< per eye, column-major
    std::array<float, 4> distortion_k{NAN, NAN, NAN, NAN};
    std::array<float, 3> aberration{NAN, NAN, NAN};
};

/// The description a device's display gives panoview's lens model (pure, tested without a
/// headset). OpenHMD renders each eye's view with its projection matrix and its
/// distortion shader maps panel metres linearly onto that view, so the eye-to-screen
/// distance is the projection's focal length in panel metres. The refresh rate is not
/// something OpenHMD reports; it comes from the caller. Throws (prefixed "openhmd PRODUCT")
/// on values the model cannot use; what it can use but doubts goes to `warnings`.
HmdDescription hmd_description_from_openhmd(const OpenHmdDisplay& d, double refresh_hz,
                                            std::vector<std::string>* warnings = nullptr);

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
    /// The device's display, read when it was opened.
    const OpenHmdDisplay& display() const { return display_; }
    /// How often the updater has updated OpenHMD so far (it never waits for sample()).
    std::uint64_t updates() const { return updates_.load(); }

private:
    void run();
    void* ctx_ = nullptr;
    void* dev_ = nullptr;
    std::string product_;
    OpenHmdDisplay display_;
    mutable std::mutex mu_;
    YprDeg newest_;
    std::atomic<std::uint64_t> updates_{0};
    std::atomic<bool> stop_{false};
    std::thread updater_;
};

}  // namespace panoview::op
