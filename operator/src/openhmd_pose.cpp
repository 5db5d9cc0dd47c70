#include "panoview/operator/openhmd_pose.hpp"

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cstdlib>
#include <cstdio>
#include <iterator>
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

namespace {

// OpenHMD's values are single precision; each becomes the double of the shortest decimal
// that names that float (0.0635f -> 0.0635, not 0.06350000202655792), so a profile saved
// from a device reads as its maker's numbers.
double from_float(float f) {
    char b[32];
    const auto r = std::to_chars(b, b + sizeof b, f);
    return std::strtod(std::string(b, r.ptr).c_str(), nullptr);
}

std::string fmt_m(double v) {
    char b[32];
    std::snprintf(b, sizeof b, "%.6g", v);
    return b;
}

// Every value through a buffer large enough for any of OpenHMD's (a matrix): a value it
// does not have stays NaN.
OpenHmdDisplay read_display(ohmd_context* ctx, int index, ohmd_device* dev) {
    OpenHmdDisplay d;
    d.vendor = ohmd_list_gets(ctx, index, OHMD_VENDOR);
    d.product = ohmd_list_gets(ctx, index, OHMD_PRODUCT);
    d.path = ohmd_list_gets(ctx, index, OHMD_PATH);
    int v = 0;
    if (ohmd_device_geti(dev, OHMD_SCREEN_HORIZONTAL_RESOLUTION, &v) == OHMD_S_OK) d.screen_width_px = v;
    if (ohmd_device_geti(dev, OHMD_SCREEN_VERTICAL_RESOLUTION, &v) == OHMD_S_OK) d.screen_height_px = v;
    auto get = [&](ohmd_float_value what, float* out, int n) {
        float buf[16];
        std::fill(std::begin(buf), std::end(buf), NAN);
        const bool ok = ohmd_device_getf(dev, what, buf) == OHMD_S_OK;
        for (int i = 0; i < n; ++i) out[i] = ok ? buf[i] : NAN;
    };
    get(OHMD_SCREEN_HORIZONTAL_SIZE, &d.screen_width_m, 1);
    get(OHMD_SCREEN_VERTICAL_SIZE, &d.screen_height_m, 1);
    get(OHMD_LENS_HORIZONTAL_SEPARATION, &d.lens_separation_m, 1);
    get(OHMD_LENS_VERTICAL_POSITION, &d.lens_vertical_position_m, 1);
    get(OHMD_LEFT_EYE_GL_PROJECTION_MATRIX, d.projection[0].data(), 16);
    get(OHMD_RIGHT_EYE_GL_PROJECTION_MATRIX, d.projection[1].data(), 16);
    get(OHMD_UNIVERSAL_DISTORTION_K, d.distortion_k.data(), 4);
    get(OHMD_UNIVERSAL_ABERRATION_K, d.aberration.data(), 3);
    return d;
}

}  // namespace

HmdDescription hmd_description_from_openhmd(const OpenHmdDisplay& d, double refresh_hz, std::vector<std::string>* warnings) {
    const std::string where = "openhmd " + (d.product.empty() ? std::string("device") : d.product);
    auto warn = [&](const std::string& w) {
        if (warnings) warnings->push_back(where + ": " + w);
    };
    auto positive = [&](float v, const char* what) {
        if (std::isnan(v)) throw Error(where, std::string("the device does not report its ") + what);
        if (!(std::isfinite(v) && v > 0)) throw Error(where, std::string(what) + " " + fmt_m(v) + " is not a positive length");
    };
    if (d.screen_width_px <= 0 || d.screen_height_px <= 0 || d.screen_width_px % 2 != 0)
        throw Error(where, "screen resolution " + std::to_string(d.screen_width_px) + "x" + std::to_string(d.screen_height_px) +
                               " is not a panel of two eyes side by side");
    positive(d.screen_width_m, "screen width");
    positive(d.screen_height_m, "screen height");
    positive(d.lens_separation_m, "lens separation");
    positive(d.lens_vertical_position_m, "lens vertical position");
    for (float k : d.distortion_k)
        if (!std::isfinite(k)) throw Error(where, "the device reports no usable universal distortion (k contains NaN or inf)");
    for (float a : d.aberration)
        if (!(std::isfinite(a) && a > 0)) throw Error(where, "the device reports no usable aberration scales");

    // OpenGL's projection, column-major: m[0] and m[5] are the focal lengths over the
    // eye's half-extents in NDC, m[8] and m[9] the view centre's offset. One eye's view
    // spans half the panel's width and its whole height.
    const double vw = from_float(d.screen_width_m) / 2, vh = from_float(d.screen_height_m);
    double ets[2][2];
    for (int e = 0; e < 2; ++e) {
        const auto& m = d.projection[e];
        for (int i : {0, 5, 8, 9})
            if (!std::isfinite(m[i]))
                throw Error(where, std::string("the device reports no usable projection for the ") + (e == 0 ? "left" : "right") + " eye");
        if (!(m[0] > 0 && m[5] > 0))
            throw Error(where, std::string("the ") + (e == 0 ? "left" : "right") + " eye's projection has no positive focal length");
        ets[e][0] = vw * from_float(m[0]) / 2;
        ets[e][1] = vh * from_float(m[5]) / 2;
    }
    const double eye_to_screen = ets[0][1];
    for (int e = 0; e < 2; ++e)
        for (int a = 0; a < 2; ++a)
            if (std::abs(ets[e][a] / eye_to_screen - 1) > 0.01) {
                warn("the projections' focal lengths disagree (" + fmt_m(ets[e][a]) + " against " + fmt_m(eye_to_screen) +
                     " m); the lens model is round, so it takes the left eye's vertical one");
                e = 2;
                break;
            }
    // The view should be centred on the lens axis, where the distortion is.
    for (int e = 0; e < 2; ++e) {
        const double sep = from_float(d.lens_separation_m);
        const double lens_x = e == 0 ? vw - sep / 2 : sep / 2;
        const double off_x = 2 * lens_x / vw - 1 + from_float(d.projection[e][8]);
        const double off_y = 2 * from_float(d.lens_vertical_position_m) / vh - 1 + from_float(d.projection[e][9]);
        if (std::abs(off_x) > 0.01 || std::abs(off_y) > 0.01)
            warn(std::string("the ") + (e == 0 ? "left" : "right") + " eye's projection is centred " + fmt_m(off_x) + ", " +
                 fmt_m(off_y) + " (NDC) off its lens axis; the view is centred on the lens axis");
    }

    HmdDescription h;
    h.name = d.vendor.empty() ? d.product : d.vendor + " " + d.product;
    h.source = "reported by the device through OpenHMD (" + (d.path.empty() ? std::string("no path") : d.path) +
               "): panel, lens axes, universal distortion and aberration; eye-to-screen distance from its projection matrices";
    h.eye_width_px = d.screen_width_px / 2;
    h.eye_height_px = d.screen_height_px;
    h.refresh_hz = refresh_hz;
    h.screen_width_m = from_float(d.screen_width_m);
    h.screen_height_m = from_float(d.screen_height_m);
    h.lens_separation_m = from_float(d.lens_separation_m);
    h.lens_vertical_position_m = from_float(d.lens_vertical_position_m);
    h.eye_to_screen_m = eye_to_screen;
    for (int i = 0; i < 4; ++i) h.distortion_k[i] = from_float(d.distortion_k[i]);
    for (int i = 0; i < 3; ++i) h.aberration[i] = from_float(d.aberration[i]);
    (void)make_hmd_profile(h, where);  // what the renderer will check, said here with the device's name
    return h;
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
    display_ = read_display(ctx, index, dev);  // before the updater: one thread calls OpenHMD at a time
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
