#include "panoview/operator/openhmd_pose.hpp"

#include <chrono>
#include <memory>

#include <openhmd/openhmd.h>

#include "panoview/core/error.hpp"

namespace panoview::op {

YprDeg ypr_from_openhmd_quat(const float q[4]) {
    const Eigen::Quaterniond Q(q[3], q[0], q[1], q[2]);  // Eigen takes w first
    Mat3 C;  // REP-103 <- OpenHMD: x_fwd = -z, y_left = -x, z_up = y
    C << 0, 0, -1,  //
        -1, 0, 0,   //
        0, 1, 0;
    return ypr_from_rotation(C * Q.normalized().toRotationMatrix() * C.transpose());
}

std::vector<OpenHmdPose::Device> OpenHmdPose::list() {
    ohmd_context* ctx = ohmd_ctx_create();
    if (!ctx) throw Error("openhmd", "cannot create a context");
    std::vector<Device> out;
    const int n = ohmd_ctx_probe(ctx);
    for (int i = 0; i < n; ++i)
        out.push_back({i, ohmd_list_gets(ctx, i, OHMD_VENDOR), ohmd_list_gets(ctx, i, OHMD_PRODUCT),
                       ohmd_list_gets(ctx, i, OHMD_PATH)});
    ohmd_ctx_destroy(ctx);
    return out;
}

OpenHmdPose::OpenHmdPose(int index) {
    auto* ctx = ohmd_ctx_create();
    if (!ctx) throw Error("openhmd", "cannot create a context");
    // Owned here until the device is open: a throw below runs no destructor.
    std::unique_ptr<ohmd_context, void (*)(ohmd_context*)> owned(ctx, ohmd_ctx_destroy);
    const int n = ohmd_ctx_probe(ctx);
    if (n <= 0) throw Error("openhmd", "no device found");
    if (index < 0) {
        // A real headset first; else OpenHMD's HMD null device (not its controllers).
        auto find = [&](auto pred) {
            for (int i = 0; i < n; ++i)
                if (pred(std::string(ohmd_list_gets(ctx, i, OHMD_PRODUCT)))) return i;
            return -1;
        };
        index = find([](const std::string& p) {
            return p.find("Null") == std::string::npos && p.find("External") == std::string::npos &&
                   p.find("Controller") == std::string::npos;
        });
        if (index < 0) index = find([](const std::string& p) { return p.find("HMD Null") != std::string::npos; });
        if (index < 0) index = 0;
    }
    if (index >= n) throw Error("openhmd", "device " + std::to_string(index) + " does not exist (" + std::to_string(n) + " found)");
    product_ = ohmd_list_gets(ctx, index, OHMD_PRODUCT);
    auto* dev = ohmd_list_open_device(ctx, index);
    if (!dev) throw Error("openhmd", "cannot open " + product_ + ": " + ohmd_ctx_get_error(ctx));
    dev_ = dev;
    ctx_ = ctx;
    updater_ = std::thread([this] { run(); });  // a throw here still destroys the context
    owned.release();
}

void OpenHmdPose::run() {
    auto* ctx = static_cast<ohmd_context*>(ctx_);
    auto* dev = static_cast<ohmd_device*>(dev_);
    while (!stop_.load()) {
        ohmd_ctx_update(ctx);
        float q[4] = {0, 0, 0, 1};
        if (ohmd_device_getf(dev, OHMD_ROTATION_QUAT, q) == OHMD_S_OK) {
            const YprDeg o = ypr_from_openhmd_quat(q);
            if (o.is_finite()) {
                std::lock_guard<std::mutex> lk(mu_);
                newest_ = o;
            }
        }
        ++updates_;
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
}

OpenHmdPose::~OpenHmdPose() {
    stop_ = true;
    if (updater_.joinable()) updater_.join();
    if (ctx_) ohmd_ctx_destroy(static_cast<ohmd_context*>(ctx_));  // closes its devices too
}

YprDeg OpenHmdPose::sample(TimeNs) {
    std::lock_guard<std::mutex> lk(mu_);
    return newest_;
}

}  // namespace panoview::op
