// OpenXR calls. The binding types need EGL's (XrGraphicsBindingEGLMNDX) and X11/GLX's
// (XrGraphicsBindingOpenGLXlibKHR): this file and the GL layer are the only places that
// see them (docs/architecture.md); the objects themselves come from the GL layer.
#include "panoview/xr/session.hpp"

#include <spdlog/spdlog.h>
#include <time.h>

#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <GL/glx.h>
#include <X11/Xlib.h>
#define XR_USE_GRAPHICS_API_OPENGL
#define XR_USE_PLATFORM_EGL
#define XR_USE_PLATFORM_XLIB
#define XR_USE_TIMESPEC
#include <openxr/openxr.h>
#include <openxr/openxr_platform.h>

#include <algorithm>
#include <cmath>
#include <cstring>

#include <fmt/format.h>

#include "panoview/core/error.hpp"

namespace panoview::xr {
namespace {

constexpr std::int64_t kGlSrgb8Alpha8 = 0x8C43;
constexpr std::int64_t kGlRgba8 = 0x8058;
constexpr const char* kValidationLayer = "XR_APILAYER_LUNARG_core_validation";

std::string result_name(XrInstance instance, XrResult r) {
    char buf[XR_MAX_RESULT_STRING_SIZE] = {};
    if (instance != XR_NULL_HANDLE && XR_SUCCEEDED(xrResultToString(instance, r, buf))) return buf;
    return fmt::format("XrResult {}", int(r));
}

XrPoseData from_xr(const XrPosef& p) {
    XrPoseData d;
    d.orientation = Eigen::Quaterniond(p.orientation.w, p.orientation.x, p.orientation.y, p.orientation.z);
    d.position_m = {p.position.x, p.position.y, p.position.z};
    return d;
}

XrPosef to_xr(const XrPoseData& d) {
    XrPosef p{};
    p.orientation = {float(d.orientation.x()), float(d.orientation.y()), float(d.orientation.z()), float(d.orientation.w())};
    p.position = {float(d.position_m.x()), float(d.position_m.y()), float(d.position_m.z())};
    return p;
}

XrFovf to_xr(const Fov& f) { return {float(f.left), float(f.right), float(f.up), float(f.down)}; }
Fov from_xr(const XrFovf& f) { return {f.angleLeft, f.angleRight, f.angleUp, f.angleDown}; }

bool finite(const Fov& f) {
    return std::isfinite(f.left) && std::isfinite(f.right) && std::isfinite(f.up) && std::isfinite(f.down) &&
           f.left < f.right && f.down < f.up;
}

SessionState from_xr(XrSessionState s) {
    switch (s) {
        case XR_SESSION_STATE_IDLE: return SessionState::Idle;
        case XR_SESSION_STATE_READY: return SessionState::Ready;
        case XR_SESSION_STATE_SYNCHRONIZED: return SessionState::Synchronized;
        case XR_SESSION_STATE_VISIBLE: return SessionState::Visible;
        case XR_SESSION_STATE_FOCUSED: return SessionState::Focused;
        case XR_SESSION_STATE_STOPPING: return SessionState::Stopping;
        case XR_SESSION_STATE_LOSS_PENDING: return SessionState::LossPending;
        case XR_SESSION_STATE_EXITING: return SessionState::Exiting;
        default: return SessionState::Unknown;
    }
}

}  // namespace

const char* session_state_name(SessionState s) {
    switch (s) {
        case SessionState::Idle: return "IDLE";
        case SessionState::Ready: return "READY";
        case SessionState::Synchronized: return "SYNCHRONIZED";
        case SessionState::Visible: return "VISIBLE";
        case SessionState::Focused: return "FOCUSED";
        case SessionState::Stopping: return "STOPPING";
        case SessionState::LossPending: return "LOSS_PENDING";
        case SessionState::Exiting: return "EXITING";
        default: return "UNKNOWN";
    }
}

struct Session::Impl {
    XrInstance instance = XR_NULL_HANDLE;
    XrSystemId system = XR_NULL_SYSTEM_ID;
    XrSession session = XR_NULL_HANDLE;
    XrSpace local = XR_NULL_HANDLE, app = XR_NULL_HANDLE, view = XR_NULL_HANDLE;
    XrDebugUtilsMessengerEXT messenger = XR_NULL_HANDLE;
    PFN_xrDestroyDebugUtilsMessengerEXT destroy_messenger = nullptr;
    PFN_xrConvertTimeToTimespecTimeKHR to_timespec = nullptr;
    std::string runtime, system_name;
    std::array<XrViewConfigurationView, 2> config_views{};
    bool equirect = false;
    SessionState state = SessionState::Unknown;
    std::vector<SessionState> history;
    bool running = false, done = false, exit_requested = false, lost = false;
    std::string done_reason;
    std::uint64_t validation_errors = 0, layers_refused = 0;
    TimeNs last_refusal_log = 0;
    std::vector<std::int64_t> formats;

    ~Impl();
    void check(XrResult r, const char* call) {
        if (XR_SUCCEEDED(r)) return;
        // A lost session or instance ends the run (done() says why); the call still fails.
        if (r == XR_ERROR_SESSION_LOST || r == XR_ERROR_INSTANCE_LOST) lost = true;
        if (r == XR_ERROR_SESSION_LOST) finish(fmt::format("the session was lost ({} answered XR_ERROR_SESSION_LOST)", call));
        if (r == XR_ERROR_INSTANCE_LOST) finish(fmt::format("the runtime went away ({} answered XR_ERROR_INSTANCE_LOST)", call));
        throw Error(fmt::format("xr: {}", call), result_name(instance, r));
    }
    TimeNs to_monotonic(XrTime t) const {
        if (to_timespec) {
            timespec ts{};
            if (XR_SUCCEEDED(to_timespec(instance, t, &ts))) return TimeNs(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
        }
        return TimeNs(t);  // Monado and most Linux runtimes: XrTime is CLOCK_MONOTONIC in ns
    }
    void refused(const std::string& what) {
        ++layers_refused;
        const TimeNs now = monotonic_now_ns();
        if (now - last_refusal_log > 1'000'000'000) {
            spdlog::error("xr: a layer left out of the frame: {} ({} so far)", what, layers_refused);
            last_refusal_log = now;
        }
    }
    static XrBool32 XRAPI_PTR on_message(XrDebugUtilsMessageSeverityFlagsEXT severity, XrDebugUtilsMessageTypeFlagsEXT,
                                         const XrDebugUtilsMessengerCallbackDataEXT* data, void* user) {
        auto* self = static_cast<Impl*>(user);
        const char* fn = data && data->functionName ? data->functionName : "";
        const char* msg = data && data->message ? data->message : "";
        if (severity & XR_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT) {
            ++self->validation_errors;
            spdlog::error("xr: runtime/validation: {}: {}", fn, msg);
        } else if (severity & XR_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT) {
            spdlog::warn("xr: runtime/validation: {}: {}", fn, msg);
        } else {
            spdlog::debug("xr: runtime: {}: {}", fn, msg);
        }
        return XR_FALSE;
    }
    void set_state(XrSessionState s) {
        state = from_xr(s);
        history.push_back(state);
        spdlog::info("xr: session {}", session_state_name(state));
        if (s == XR_SESSION_STATE_READY) {
            XrSessionBeginInfo b{XR_TYPE_SESSION_BEGIN_INFO};
            b.primaryViewConfigurationType = XR_VIEW_CONFIGURATION_TYPE_PRIMARY_STEREO;
            check(xrBeginSession(session, &b), "xrBeginSession");
            running = true;
        } else if (s == XR_SESSION_STATE_STOPPING) {
            check(xrEndSession(session), "xrEndSession");
            running = false;
        } else if (s == XR_SESSION_STATE_EXITING) {
            finish(exit_requested ? "the session ended as asked" : "the runtime ended the session (EXITING)");
        } else if (s == XR_SESSION_STATE_LOSS_PENDING) {
            lost = true;
            finish("the runtime is losing the session (LOSS_PENDING): the device went away");
        }
    }
    void finish(const std::string& why) {
        running = false;
        if (!done) {
            done = true;
            done_reason = why;
            spdlog::info("xr: {}", why);
        }
    }
};

Session::Session(const gl::HeadlessContext& gl, const SessionOptions& opts) : impl_(std::make_unique<Impl>()) {
    const gl::HeadlessContext::NativeEgl egl = gl.native();
    open(opts, &egl, nullptr);
}

Session::Session(const gl::Window& window, const SessionOptions& opts) : impl_(std::make_unique<Impl>()) {
    const gl::Window::NativeGlx glx = window.native_glx();
    open(opts, nullptr, &glx);
}

void Session::open(const SessionOptions& opts, const void* egl_native, const void* glx_native) {
    const auto* egl_handles = static_cast<const gl::HeadlessContext::NativeEgl*>(egl_native);
    const auto* glx_handles = static_cast<const gl::Window::NativeGlx*>(glx_native);
    Impl& m = *impl_;
    // Extensions and layers on offer. A failure here means there is no runtime at all.
    std::uint32_t n = 0;
    XrResult r = xrEnumerateInstanceExtensionProperties(nullptr, 0, &n, nullptr);
    if (XR_FAILED(r))
        throw Error("xr: xrEnumerateInstanceExtensionProperties",
                    fmt::format("no OpenXR runtime ({}): install one and make it active, or point XR_RUNTIME_JSON at "
                                "its manifest (docs/openxr.md)",
                                result_name(XR_NULL_HANDLE, r)));
    std::vector<XrExtensionProperties> exts(n, {XR_TYPE_EXTENSION_PROPERTIES});
    m.check(xrEnumerateInstanceExtensionProperties(nullptr, n, &n, exts.data()), "xrEnumerateInstanceExtensionProperties");
    auto has = [&](const char* name) {
        return std::any_of(exts.begin(), exts.end(), [&](const XrExtensionProperties& e) { return std::strcmp(e.extensionName, name) == 0; });
    };
    std::vector<const char*> want;
    if (!has(XR_KHR_OPENGL_ENABLE_EXTENSION_NAME))
        throw Error("xr: extensions", "the runtime lacks XR_KHR_opengl_enable: it takes no OpenGL application");
    want.push_back(XR_KHR_OPENGL_ENABLE_EXTENSION_NAME);
    if (egl_handles) {
        if (!has(XR_MNDX_EGL_ENABLE_EXTENSION_NAME))
            throw Error("xr: extensions", "the runtime lacks XR_MNDX_egl_enable, which headless OpenGL needs (a window "
                                          "binds through GLX instead: --window)");
        want.push_back(XR_MNDX_EGL_ENABLE_EXTENSION_NAME);
    }
    if (opts.want_equirect && has(XR_KHR_COMPOSITION_LAYER_EQUIRECT2_EXTENSION_NAME)) {
        want.push_back(XR_KHR_COMPOSITION_LAYER_EQUIRECT2_EXTENSION_NAME);
        m.equirect = true;
    }
    const bool timespec = has(XR_KHR_CONVERT_TIMESPEC_TIME_EXTENSION_NAME);
    if (timespec) want.push_back(XR_KHR_CONVERT_TIMESPEC_TIME_EXTENSION_NAME);
    const bool debug_utils = has(XR_EXT_DEBUG_UTILS_EXTENSION_NAME);
    if (debug_utils) want.push_back(XR_EXT_DEBUG_UTILS_EXTENSION_NAME);
    std::vector<const char*> layers;
    if (opts.validation) {
        std::uint32_t nl = 0;
        m.check(xrEnumerateApiLayerProperties(0, &nl, nullptr), "xrEnumerateApiLayerProperties");
        std::vector<XrApiLayerProperties> ls(nl, {XR_TYPE_API_LAYER_PROPERTIES});
        m.check(xrEnumerateApiLayerProperties(nl, &nl, ls.data()), "xrEnumerateApiLayerProperties");
        if (std::none_of(ls.begin(), ls.end(), [](const XrApiLayerProperties& l) { return std::strcmp(l.layerName, kValidationLayer) == 0; }))
            throw Error("xr: layers", fmt::format("validation asked for, but {} is not installed (Debian: "
                                                  "openxr-layer-corevalidation)",
                                                  kValidationLayer));
        layers.push_back(kValidationLayer);
    }

    XrInstanceCreateInfo ci{XR_TYPE_INSTANCE_CREATE_INFO};
    std::snprintf(ci.applicationInfo.applicationName, XR_MAX_APPLICATION_NAME_SIZE, "%s", opts.application.c_str());
    std::snprintf(ci.applicationInfo.engineName, XR_MAX_ENGINE_NAME_SIZE, "panoview");
    ci.applicationInfo.apiVersion = XR_MAKE_VERSION(1, 0, 0);
    ci.enabledExtensionCount = std::uint32_t(want.size());
    ci.enabledExtensionNames = want.data();
    ci.enabledApiLayerCount = std::uint32_t(layers.size());
    ci.enabledApiLayerNames = layers.data();
    m.check(xrCreateInstance(&ci, &m.instance), "xrCreateInstance");
    {
        XrInstanceProperties ip{XR_TYPE_INSTANCE_PROPERTIES};
        m.check(xrGetInstanceProperties(m.instance, &ip), "xrGetInstanceProperties");
        m.runtime = fmt::format("{} {}.{}.{}", ip.runtimeName, XR_VERSION_MAJOR(ip.runtimeVersion),
                                XR_VERSION_MINOR(ip.runtimeVersion), XR_VERSION_PATCH(ip.runtimeVersion));
        if (debug_utils) {
            PFN_xrCreateDebugUtilsMessengerEXT create = nullptr;
            m.check(xrGetInstanceProcAddr(m.instance, "xrCreateDebugUtilsMessengerEXT",
                                          reinterpret_cast<PFN_xrVoidFunction*>(&create)),
                    "xrGetInstanceProcAddr(xrCreateDebugUtilsMessengerEXT)");
            m.check(xrGetInstanceProcAddr(m.instance, "xrDestroyDebugUtilsMessengerEXT",
                                          reinterpret_cast<PFN_xrVoidFunction*>(&m.destroy_messenger)),
                    "xrGetInstanceProcAddr(xrDestroyDebugUtilsMessengerEXT)");
            XrDebugUtilsMessengerCreateInfoEXT mi{XR_TYPE_DEBUG_UTILS_MESSENGER_CREATE_INFO_EXT};
            mi.messageSeverities = XR_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT | XR_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT |
                                   XR_DEBUG_UTILS_MESSAGE_SEVERITY_INFO_BIT_EXT;
            mi.messageTypes = XR_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT | XR_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT |
                              XR_DEBUG_UTILS_MESSAGE_TYPE_PERFORMANCE_BIT_EXT | XR_DEBUG_UTILS_MESSAGE_TYPE_CONFORMANCE_BIT_EXT;
            mi.userCallback = &Impl::on_message;
            mi.userData = &m;
            m.check(create(m.instance, &mi, &m.messenger), "xrCreateDebugUtilsMessengerEXT");
        }
        if (timespec)
            m.check(xrGetInstanceProcAddr(m.instance, "xrConvertTimeToTimespecTimeKHR",
                                          reinterpret_cast<PFN_xrVoidFunction*>(&m.to_timespec)),
                    "xrGetInstanceProcAddr(xrConvertTimeToTimespecTimeKHR)");

        XrSystemGetInfo si{XR_TYPE_SYSTEM_GET_INFO};
        si.formFactor = XR_FORM_FACTOR_HEAD_MOUNTED_DISPLAY;
        const XrResult sr = xrGetSystem(m.instance, &si, &m.system);
        if (sr == XR_ERROR_FORM_FACTOR_UNAVAILABLE)
            throw Error("xr: xrGetSystem", "no headset is connected (XR_ERROR_FORM_FACTOR_UNAVAILABLE)");
        m.check(sr, "xrGetSystem");
        XrSystemProperties sp{XR_TYPE_SYSTEM_PROPERTIES};
        m.check(xrGetSystemProperties(m.instance, m.system, &sp), "xrGetSystemProperties");
        m.system_name = sp.systemName;

        std::uint32_t nv = 0;
        m.check(xrEnumerateViewConfigurationViews(m.instance, m.system, XR_VIEW_CONFIGURATION_TYPE_PRIMARY_STEREO, 0, &nv, nullptr),
                "xrEnumerateViewConfigurationViews");
        if (nv != 2) throw Error("xr: views", fmt::format("the runtime's stereo configuration has {} views, not 2", nv));
        for (auto& v : m.config_views) v = {XR_TYPE_VIEW_CONFIGURATION_VIEW};
        m.check(xrEnumerateViewConfigurationViews(m.instance, m.system, XR_VIEW_CONFIGURATION_TYPE_PRIMARY_STEREO, 2, &nv,
                                                  m.config_views.data()),
                "xrEnumerateViewConfigurationViews");

        // The runtime must be asked for its GL requirements before the session.
        PFN_xrGetOpenGLGraphicsRequirementsKHR gl_req = nullptr;
        m.check(xrGetInstanceProcAddr(m.instance, "xrGetOpenGLGraphicsRequirementsKHR",
                                      reinterpret_cast<PFN_xrVoidFunction*>(&gl_req)),
                "xrGetInstanceProcAddr(xrGetOpenGLGraphicsRequirementsKHR)");
        XrGraphicsRequirementsOpenGLKHR req{XR_TYPE_GRAPHICS_REQUIREMENTS_OPENGL_KHR};
        m.check(gl_req(m.instance, m.system, &req), "xrGetOpenGLGraphicsRequirementsKHR");
        if (XR_MAKE_VERSION(4, 5, 0) < req.minApiVersionSupported)
            throw Error("xr: graphics", fmt::format("the runtime needs OpenGL {}.{}; panoview's context is 4.5",
                                                    XR_VERSION_MAJOR(req.minApiVersionSupported),
                                                    XR_VERSION_MINOR(req.minApiVersionSupported)));

        XrGraphicsBindingEGLMNDX egl{XR_TYPE_GRAPHICS_BINDING_EGL_MNDX};
        XrGraphicsBindingOpenGLXlibKHR xlib{XR_TYPE_GRAPHICS_BINDING_OPENGL_XLIB_KHR};
        XrSessionCreateInfo sci{XR_TYPE_SESSION_CREATE_INFO};
        if (egl_handles) {
            egl.getProcAddress = reinterpret_cast<PFNEGLGETPROCADDRESSPROC>(egl_handles->get_proc_address);
            egl.display = static_cast<EGLDisplay>(egl_handles->display);
            egl.config = egl_handles->config ? static_cast<EGLConfig>(egl_handles->config) : EGL_NO_CONFIG_KHR;
            egl.context = static_cast<EGLContext>(egl_handles->context);
            sci.next = &egl;
        } else {
            xlib.xDisplay = static_cast<Display*>(glx_handles->x_display);
            xlib.visualid = glx_handles->visual_id;
            xlib.glxFBConfig = static_cast<GLXFBConfig>(glx_handles->glx_fbconfig);
            xlib.glxDrawable = GLXDrawable(glx_handles->glx_drawable);
            xlib.glxContext = static_cast<GLXContext>(glx_handles->glx_context);
            sci.next = &xlib;
        }
        sci.systemId = m.system;
        m.check(xrCreateSession(m.instance, &sci, &m.session), "xrCreateSession");

        XrReferenceSpaceCreateInfo rs{XR_TYPE_REFERENCE_SPACE_CREATE_INFO};
        rs.poseInReferenceSpace.orientation.w = 1;
        rs.referenceSpaceType = XR_REFERENCE_SPACE_TYPE_LOCAL;
        m.check(xrCreateReferenceSpace(m.session, &rs, &m.local), "xrCreateReferenceSpace(LOCAL)");
        m.check(xrCreateReferenceSpace(m.session, &rs, &m.app), "xrCreateReferenceSpace(LOCAL, app)");
        rs.referenceSpaceType = XR_REFERENCE_SPACE_TYPE_VIEW;
        m.check(xrCreateReferenceSpace(m.session, &rs, &m.view), "xrCreateReferenceSpace(VIEW)");

        std::uint32_t nf = 0;
        m.check(xrEnumerateSwapchainFormats(m.session, 0, &nf, nullptr), "xrEnumerateSwapchainFormats");
        m.formats.resize(nf);
        m.check(xrEnumerateSwapchainFormats(m.session, nf, &nf, m.formats.data()), "xrEnumerateSwapchainFormats");
    }  // a throw above: ~Impl destroys the handles made so far
    spdlog::info("xr: {} on {}; {} x {} per eye recommended; equirect2 {}", m.runtime, m.system_name,
                 m.config_views[0].recommendedImageRectWidth, m.config_views[0].recommendedImageRectHeight,
                 m.equirect ? "on" : (opts.want_equirect ? "not offered" : "off"));
}

Session::~Session() = default;

Session::Impl::~Impl() {
    Impl& m = *this;
    for (XrSpace* s : {&m.view, &m.app, &m.local})
        if (*s != XR_NULL_HANDLE) xrDestroySpace(*s), *s = XR_NULL_HANDLE;
    if (m.session != XR_NULL_HANDLE) {
        if (m.running) xrEndSession(m.session);  // the runtime may refuse unless STOPPING: harmless
        xrDestroySession(m.session);
        m.session = XR_NULL_HANDLE;
    }
    if (m.messenger != XR_NULL_HANDLE && m.destroy_messenger) m.destroy_messenger(m.messenger), m.messenger = XR_NULL_HANDLE;
    if (m.instance != XR_NULL_HANDLE) xrDestroyInstance(m.instance), m.instance = XR_NULL_HANDLE;
}

std::string Session::runtime_name() const { return impl_->runtime; }
std::string Session::system_name() const { return impl_->system_name; }
std::pair<int, int> Session::recommended_eye_size() const {
    return {int(impl_->config_views[0].recommendedImageRectWidth), int(impl_->config_views[0].recommendedImageRectHeight)};
}
bool Session::equirect() const { return impl_->equirect; }
SessionState Session::state() const { return impl_->state; }
bool Session::running() const { return impl_->running; }
bool Session::done() const { return impl_->done; }
std::string Session::done_reason() const { return impl_->done_reason; }
bool Session::lost() const { return impl_->lost; }
const std::vector<SessionState>& Session::history() const { return impl_->history; }
std::uint64_t Session::validation_errors() const { return impl_->validation_errors; }
std::uint64_t Session::layers_refused() const { return impl_->layers_refused; }

void Session::poll_events() {
    Impl& m = *impl_;
    for (;;) {
        XrEventDataBuffer ev{XR_TYPE_EVENT_DATA_BUFFER};
        const XrResult r = xrPollEvent(m.instance, &ev);
        if (r == XR_EVENT_UNAVAILABLE) return;
        m.check(r, "xrPollEvent");
        switch (ev.type) {
            case XR_TYPE_EVENT_DATA_SESSION_STATE_CHANGED:
                m.set_state(reinterpret_cast<const XrEventDataSessionStateChanged&>(ev).state);
                break;
            case XR_TYPE_EVENT_DATA_INSTANCE_LOSS_PENDING:
                m.lost = true;
                m.finish("the runtime is going away (instance loss pending)");
                break;
            case XR_TYPE_EVENT_DATA_EVENTS_LOST:
                spdlog::warn("xr: the runtime dropped {} events",
                             reinterpret_cast<const XrEventDataEventsLost&>(ev).lostEventCount);
                break;
            case XR_TYPE_EVENT_DATA_REFERENCE_SPACE_CHANGE_PENDING:
                spdlog::info("xr: the runtime moves a reference space (recentred by the user)");
                break;
            default: break;
        }
        if (m.done) return;
    }
}

void Session::request_exit() {
    Impl& m = *impl_;
    m.exit_requested = true;
    if (m.running) {
        m.check(xrRequestExitSession(m.session), "xrRequestExitSession");
    } else {
        m.finish("the session ended as asked");
    }
}

FrameTiming Session::begin_frame() {
    Impl& m = *impl_;
    if (!m.running) throw Error("xr: begin_frame", "the session is not running");
    XrFrameWaitInfo wi{XR_TYPE_FRAME_WAIT_INFO};
    XrFrameState fs{XR_TYPE_FRAME_STATE};
    m.check(xrWaitFrame(m.session, &wi, &fs), "xrWaitFrame");
    FrameTiming t;
    t.waited_ns = monotonic_now_ns();
    XrFrameBeginInfo bi{XR_TYPE_FRAME_BEGIN_INFO};
    const XrResult r = xrBeginFrame(m.session, &bi);
    if (r != XR_FRAME_DISCARDED) m.check(r, "xrBeginFrame");
    t.xr_time = fs.predictedDisplayTime;
    t.predicted_display_ns = m.to_monotonic(fs.predictedDisplayTime);
    t.period_ns = TimeNs(fs.predictedDisplayPeriod);
    t.should_render = fs.shouldRender == XR_TRUE;
    return t;
}

std::optional<std::array<View, 2>> Session::locate_views(const FrameTiming& t) {
    Impl& m = *impl_;
    XrViewLocateInfo li{XR_TYPE_VIEW_LOCATE_INFO};
    li.viewConfigurationType = XR_VIEW_CONFIGURATION_TYPE_PRIMARY_STEREO;
    li.displayTime = t.xr_time;
    li.space = m.app;
    XrViewState vs{XR_TYPE_VIEW_STATE};
    std::array<XrView, 2> xv{};
    for (auto& v : xv) v = {XR_TYPE_VIEW};
    std::uint32_t n = 0;
    m.check(xrLocateViews(m.session, &li, &vs, 2, &n, xv.data()), "xrLocateViews");
    if (n != 2 || !(vs.viewStateFlags & XR_VIEW_STATE_ORIENTATION_VALID_BIT)) return std::nullopt;
    std::array<View, 2> out;
    for (int e = 0; e < 2; ++e) {
        out[e].pose = from_xr(xv[e].pose);
        out[e].fov = from_xr(xv[e].fov);
        if (!(vs.viewStateFlags & XR_VIEW_STATE_POSITION_VALID_BIT)) out[e].pose.position_m.setZero();
        if (!valid_pose(out[e].pose) || !finite(out[e].fov)) return std::nullopt;
    }
    return out;
}

std::optional<XrPoseData> Session::locate_head(const FrameTiming& t) {
    Impl& m = *impl_;
    XrSpaceLocation loc{XR_TYPE_SPACE_LOCATION};
    m.check(xrLocateSpace(m.view, m.app, t.xr_time, &loc), "xrLocateSpace(VIEW)");
    if (!(loc.locationFlags & XR_SPACE_LOCATION_ORIENTATION_VALID_BIT)) return std::nullopt;
    XrPoseData p = from_xr(loc.pose);
    if (!(loc.locationFlags & XR_SPACE_LOCATION_POSITION_VALID_BIT)) p.position_m.setZero();
    if (!valid_pose(p)) return std::nullopt;
    return p;
}

void Session::recentre(const FrameTiming& t) {
    Impl& m = *impl_;
    XrSpaceLocation loc{XR_TYPE_SPACE_LOCATION};
    m.check(xrLocateSpace(m.view, m.local, t.xr_time, &loc), "xrLocateSpace(VIEW in LOCAL)");
    if (!(loc.locationFlags & XR_SPACE_LOCATION_ORIENTATION_VALID_BIT)) {
        spdlog::warn("xr: recentre: the head's orientation is not known now; not recentred");
        return;
    }
    // The heading: the head's forward (-z) projected on LOCAL's floor plane (x, z).
    const double heading = heading_rad(from_xr(loc.pose).orientation);
    XrReferenceSpaceCreateInfo rs{XR_TYPE_REFERENCE_SPACE_CREATE_INFO};
    rs.referenceSpaceType = XR_REFERENCE_SPACE_TYPE_LOCAL;
    const Eigen::Quaterniond turn(Eigen::AngleAxisd(heading, Vec3::UnitY()));
    XrPoseData pose;
    pose.orientation = turn;
    pose.position_m = from_xr(loc.pose).position_m;
    rs.poseInReferenceSpace = to_xr(pose);
    XrSpace fresh = XR_NULL_HANDLE;
    m.check(xrCreateReferenceSpace(m.session, &rs, &fresh), "xrCreateReferenceSpace(LOCAL, recentred)");
    xrDestroySpace(m.app);
    m.app = fresh;
    spdlog::info("xr: recentred ({:.1f} deg)", rad_to_deg(heading));
}

void Session::end_frame(const FrameTiming& t, const FrameLayers& layers) {
    Impl& m = *impl_;
    XrCompositionLayerProjection proj{XR_TYPE_COMPOSITION_LAYER_PROJECTION};
    std::array<XrCompositionLayerProjectionView, 2> pv{};
    std::array<XrCompositionLayerEquirect2KHR, 2> eq{};
    XrCompositionLayerQuad quad{XR_TYPE_COMPOSITION_LAYER_QUAD};
    std::vector<const XrCompositionLayerBaseHeader*> list;
    auto sc = [](const Swapchain* s) { return reinterpret_cast<XrSwapchain>(s->handle_); };
    if (t.should_render && layers.equirect) {
        const auto& e = *layers.equirect;
        try {
            check_equirect(e.geometry);
            if (!e.image[0] || !e.image[1]) throw Error("xr: equirect layer", "an eye has no image");
            if (!m.equirect) throw Error("xr: equirect layer", "the runtime did not enable XR_KHR_composition_layer_equirect2");
            for (int i = 0; i < 2; ++i) {
                eq[i] = {XR_TYPE_COMPOSITION_LAYER_EQUIRECT2_KHR};
                eq[i].layerFlags = 0;
                eq[i].space = m.app;
                eq[i].eyeVisibility = i == 0 ? XR_EYE_VISIBILITY_LEFT : XR_EYE_VISIBILITY_RIGHT;
                eq[i].subImage.swapchain = sc(e.image[i]);
                eq[i].subImage.imageRect = {{0, 0}, {e.image[i]->width(), e.image[i]->height()}};
                eq[i].subImage.imageArrayIndex = 0;
                eq[i].pose = to_xr(e.geometry.pose);
                eq[i].radius = float(e.geometry.radius_m);
                eq[i].centralHorizontalAngle = float(e.geometry.central_horizontal_angle);
                eq[i].upperVerticalAngle = float(e.geometry.upper_vertical_angle);
                eq[i].lowerVerticalAngle = float(e.geometry.lower_vertical_angle);
                list.push_back(reinterpret_cast<const XrCompositionLayerBaseHeader*>(&eq[i]));
            }
        } catch (const Error& err) {
            m.refused(err.what());
        }
    }
    if (t.should_render && layers.projection) {
        const auto& p = *layers.projection;
        bool ok = p.image && p.eye_width_px > 0 && p.eye_height_px > 0 && 2 * p.eye_width_px <= p.image->width() &&
                  p.eye_height_px <= p.image->height();
        for (int e = 0; e < 2 && ok; ++e) ok = valid_pose(p.pose[e]) && finite(p.fov[e]);
        if (!ok) {
            m.refused("projection layer: a view's pose or field is not finite, or its rectangle leaves the image");
        } else {
            for (int e = 0; e < 2; ++e) {
                pv[e] = {XR_TYPE_COMPOSITION_LAYER_PROJECTION_VIEW};
                pv[e].pose = to_xr(p.pose[e]);
                pv[e].fov = to_xr(p.fov[e]);
                pv[e].subImage.swapchain = sc(p.image);
                pv[e].subImage.imageRect = {{e * p.eye_width_px, 0}, {p.eye_width_px, p.eye_height_px}};
                pv[e].subImage.imageArrayIndex = 0;
            }
            proj.space = m.app;
            proj.viewCount = 2;
            proj.views = pv.data();
            list.push_back(reinterpret_cast<const XrCompositionLayerBaseHeader*>(&proj));
        }
    }
    if (t.should_render && layers.quad) {
        const auto& q = *layers.quad;
        try {
            check_quad(q.geometry);
            if (!q.image) throw Error("xr: quad layer", "no image");
            quad.layerFlags = XR_COMPOSITION_LAYER_BLEND_TEXTURE_SOURCE_ALPHA_BIT | XR_COMPOSITION_LAYER_UNPREMULTIPLIED_ALPHA_BIT;
            quad.space = m.view;  // head-locked, as the status panel is in the stereo pass
            quad.eyeVisibility = XR_EYE_VISIBILITY_BOTH;
            quad.subImage.swapchain = sc(q.image);
            quad.subImage.imageRect = {{0, 0}, {q.image->width(), q.image->height()}};
            quad.pose = to_xr(q.geometry.pose);
            quad.size = {float(q.geometry.width_m), float(q.geometry.height_m)};
            list.push_back(reinterpret_cast<const XrCompositionLayerBaseHeader*>(&quad));
        } catch (const Error& err) {
            m.refused(err.what());
        }
    }
    XrFrameEndInfo ei{XR_TYPE_FRAME_END_INFO};
    ei.displayTime = t.xr_time;
    ei.environmentBlendMode = XR_ENVIRONMENT_BLEND_MODE_OPAQUE;
    ei.layerCount = std::uint32_t(list.size());
    ei.layers = list.empty() ? nullptr : list.data();
    m.check(xrEndFrame(m.session, &ei), "xrEndFrame");
}

std::unique_ptr<Swapchain> Session::make_swapchain(int width, int height, bool static_image) {
    Impl& m = *impl_;
    std::int64_t format = 0;
    for (std::int64_t want : {kGlSrgb8Alpha8, kGlRgba8})
        if (std::find(m.formats.begin(), m.formats.end(), want) != m.formats.end()) {
            format = want;
            break;
        }
    if (!format) throw Error("xr: swapchain", "the runtime offers neither GL_SRGB8_ALPHA8 nor GL_RGBA8 swapchains");
    XrSwapchainCreateInfo ci{XR_TYPE_SWAPCHAIN_CREATE_INFO};
    ci.usageFlags = XR_SWAPCHAIN_USAGE_COLOR_ATTACHMENT_BIT | XR_SWAPCHAIN_USAGE_TRANSFER_DST_BIT | XR_SWAPCHAIN_USAGE_SAMPLED_BIT;
    ci.createFlags = static_image ? XR_SWAPCHAIN_CREATE_STATIC_IMAGE_BIT : 0;
    ci.format = format;
    ci.sampleCount = 1;
    ci.width = std::uint32_t(width);
    ci.height = std::uint32_t(height);
    ci.faceCount = 1;
    ci.arraySize = 1;
    ci.mipCount = 1;
    XrSwapchain h = XR_NULL_HANDLE;
    m.check(xrCreateSwapchain(m.session, &ci, &h), fmt::format("xrCreateSwapchain({}x{})", width, height).c_str());
    std::unique_ptr<Swapchain> s(new Swapchain());
    s->handle_ = h;
    s->session_ = &m;
    s->width_ = width;
    s->height_ = height;
    s->format_ = format;
    std::uint32_t n = 0;
    m.check(xrEnumerateSwapchainImages(h, 0, &n, nullptr), "xrEnumerateSwapchainImages");
    std::vector<XrSwapchainImageOpenGLKHR> imgs(n, {XR_TYPE_SWAPCHAIN_IMAGE_OPENGL_KHR});
    m.check(xrEnumerateSwapchainImages(h, n, &n, reinterpret_cast<XrSwapchainImageBaseHeader*>(imgs.data())),
            "xrEnumerateSwapchainImages");
    for (const auto& i : imgs) s->images_.push_back(i.image);
    return s;
}

LayerMode usable_layers(const Session& s, LayerMode wanted) {
    return wanted == LayerMode::Equirect && !s.equirect() ? LayerMode::Projection : wanted;
}

HmdProfile provisional_profile(const Session& s) {
    const auto [w, h] = s.recommended_eye_size();
    HmdProfile p = HmdProfile::pinhole(w, h, 0.5 * w, 0.5 * w - 0.5, 0.5 * h - 0.5);
    p.name = "openxr";
    return p;
}

Swapchain::~Swapchain() {
    if (handle_) xrDestroySwapchain(reinterpret_cast<XrSwapchain>(handle_));
}

std::pair<std::size_t, unsigned> Swapchain::acquire() {
    auto h = reinterpret_cast<XrSwapchain>(handle_);
    XrSwapchainImageAcquireInfo ai{XR_TYPE_SWAPCHAIN_IMAGE_ACQUIRE_INFO};
    std::uint32_t index = 0;
    session_->check(xrAcquireSwapchainImage(h, &ai, &index), "xrAcquireSwapchainImage");
    XrSwapchainImageWaitInfo wi{XR_TYPE_SWAPCHAIN_IMAGE_WAIT_INFO};
    wi.timeout = 1'000'000'000;  // a second: a runtime that never frees an image is broken
    const XrResult r = xrWaitSwapchainImage(h, &wi);
    if (r == XR_TIMEOUT_EXPIRED) throw Error("xr: xrWaitSwapchainImage", "the runtime kept the image for over a second");
    session_->check(r, "xrWaitSwapchainImage");
    if (index >= images_.size()) throw Error("xr: xrAcquireSwapchainImage", fmt::format("image index {} of {}", index, images_.size()));
    acquired_ = index;
    holding_ = true;
    return {index, images_[index]};
}

void Swapchain::release() {
    if (!holding_) return;
    XrSwapchainImageReleaseInfo ri{XR_TYPE_SWAPCHAIN_IMAGE_RELEASE_INFO};
    session_->check(xrReleaseSwapchainImage(reinterpret_cast<XrSwapchain>(handle_), &ri), "xrReleaseSwapchainImage");
    holding_ = false;
    last_released_ = acquired_;
}

}  // namespace panoview::xr
