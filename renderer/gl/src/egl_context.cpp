#include <spdlog/spdlog.h>

#include <cstdlib>
#include <optional>
#include <string>
#include <vector>

#include "gl_headers.hpp"
#include "panoview/core/error.hpp"
#include "panoview/gl/gl.hpp"

namespace panoview::gl {

namespace {

const char* egl_error_name(EGLint e) {
    switch (e) {
        case EGL_SUCCESS: return "EGL_SUCCESS";
        case EGL_NOT_INITIALIZED: return "EGL_NOT_INITIALIZED";
        case EGL_BAD_ACCESS: return "EGL_BAD_ACCESS";
        case EGL_BAD_ALLOC: return "EGL_BAD_ALLOC";
        case EGL_BAD_ATTRIBUTE: return "EGL_BAD_ATTRIBUTE";
        case EGL_BAD_CONFIG: return "EGL_BAD_CONFIG";
        case EGL_BAD_CONTEXT: return "EGL_BAD_CONTEXT";
        case EGL_BAD_DISPLAY: return "EGL_BAD_DISPLAY";
        case EGL_BAD_MATCH: return "EGL_BAD_MATCH";
        case EGL_BAD_PARAMETER: return "EGL_BAD_PARAMETER";
        default: return "EGL error";
    }
}

[[noreturn]] void egl_fail(const std::string& what) {
    throw Error("egl", what + " failed (" + egl_error_name(eglGetError()) + ")");
}

bool has_extension(const char* list, const char* name) {
    if (!list) return false;
    const std::string s = std::string(" ") + list + " ";
    return s.find(std::string(" ") + name + " ") != std::string::npos;
}

EGLDisplay try_surfaceless(const char* client, std::string& platform) {
    if (!has_extension(client, "EGL_MESA_platform_surfaceless")) return EGL_NO_DISPLAY;
    EGLDisplay d = eglGetPlatformDisplayEXT(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
    if (d == EGL_NO_DISPLAY || !eglInitialize(d, nullptr, nullptr)) return EGL_NO_DISPLAY;
    platform = "surfaceless";
    return d;
}

// The first EGL device that is hardware: Mesa also lists its software rasteriser as a
// device (EGL_MESA_device_software), which the surfaceless platform reaches anyway.
EGLDisplay try_hardware_device(const char* client, std::string& platform) {
    if (!has_extension(client, "EGL_EXT_platform_device") || !has_extension(client, "EGL_EXT_device_enumeration"))
        return EGL_NO_DISPLAY;
    EGLint n = 0;
    if (!eglQueryDevicesEXT(0, nullptr, &n) || n <= 0) return EGL_NO_DISPLAY;
    std::vector<EGLDeviceEXT> devices(static_cast<std::size_t>(n));
    if (!eglQueryDevicesEXT(n, devices.data(), &n)) return EGL_NO_DISPLAY;
    const bool can_query = has_extension(client, "EGL_EXT_device_query");
    for (EGLint i = 0; i < n; ++i) {
        const char* ext = can_query ? eglQueryDeviceStringEXT(devices[i], EGL_EXTENSIONS) : nullptr;
        if (has_extension(ext, "EGL_MESA_device_software")) continue;
        EGLDisplay d = eglGetPlatformDisplayEXT(EGL_PLATFORM_DEVICE_EXT, devices[i], nullptr);
        if (d == EGL_NO_DISPLAY || !eglInitialize(d, nullptr, nullptr)) continue;
        platform = "device " + std::to_string(i) +
                   (has_extension(ext, "EGL_NV_device_cuda") ? " (NVIDIA)" : has_extension(ext, "EGL_EXT_device_drm") ? " (DRM)" : "");
        return d;
    }
    return EGL_NO_DISPLAY;
}

// A hardware EGL device first: with GLVND, Mesa's surfaceless platform would hand a
// machine with an NVIDIA GPU (whose driver has no surfaceless platform) to llvmpipe.
EGLDisplay open_display(const std::optional<std::string>& wanted, std::string& platform) {
    std::string want = wanted.value_or("");
    if (!wanted) {
        if (const char* env = std::getenv("PANOVIEW_EGL_PLATFORM")) want = env;
    }
    if (!want.empty() && want != "device" && want != "surfaceless")
        throw Error("egl", "unknown EGL platform '" + want + "' (device, surfaceless)");
    const char* client = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
    if (want != "surfaceless") {
        if (EGLDisplay d = try_hardware_device(client, platform); d != EGL_NO_DISPLAY) return d;
        if (want == "device") throw Error("egl", "no hardware EGL device could be initialised (asked for platform 'device')");
    }
    if (EGLDisplay d = try_surfaceless(client, platform); d != EGL_NO_DISPLAY) return d;
    throw Error("egl", "no headless EGL display: neither an EGL device nor EGL_MESA_platform_surfaceless "
                       "could be initialised (is Mesa's libegl-mesa0 installed?)");
}

}  // namespace

HeadlessContext::HeadlessContext(const Options& opts) {
#ifdef NDEBUG
    const bool build_debug = false;
#else
    const bool build_debug = true;
#endif
    const char* env = std::getenv("PANOVIEW_GL_DEBUG");
    const bool debug = opts.debug.value_or(build_debug || (env && std::string(env) == "1"));
    EGLDisplay dpy = open_display(opts.platform, platform_);
    display_ = dpy;
    if (!eglBindAPI(EGL_OPENGL_API)) egl_fail("eglBindAPI(EGL_OPENGL_API)");
    // EGL's default surface type is "window", which a headless display has none of.
    const EGLint cfg_attr[] = {EGL_SURFACE_TYPE, EGL_PBUFFER_BIT, EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT, EGL_NONE};
    EGLConfig cfg = nullptr;
    EGLint ncfg = 0;
    if (!eglChooseConfig(dpy, cfg_attr, &cfg, 1, &ncfg) || ncfg < 1) {
        if (!has_extension(eglQueryString(dpy, EGL_EXTENSIONS), "EGL_KHR_no_config_context"))
            egl_fail("eglChooseConfig (pbuffer-capable OpenGL config)");
        cfg = EGL_NO_CONFIG_KHR;
    }
    const EGLint ctx_attr[] = {EGL_CONTEXT_MAJOR_VERSION, 4,
                               EGL_CONTEXT_MINOR_VERSION, 5,
                               EGL_CONTEXT_OPENGL_PROFILE_MASK, EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT,
                               EGL_CONTEXT_OPENGL_DEBUG, debug ? EGL_TRUE : EGL_FALSE,
                               EGL_NONE};
    EGLContext ctx = eglCreateContext(dpy, cfg, EGL_NO_CONTEXT, ctx_attr);
    if (ctx == EGL_NO_CONTEXT) egl_fail("eglCreateContext (OpenGL 4.5 core)");
    context_ = ctx;
    config_ = cfg;
    if (!eglMakeCurrent(dpy, EGL_NO_SURFACE, EGL_NO_SURFACE, ctx)) egl_fail("eglMakeCurrent (no surface)");
    info_ = query_context_info();
    if (debug) enable_debug_output();
}

HeadlessContext::NativeEgl HeadlessContext::native() const {
    NativeEgl n;
    n.display = display_;
    n.config = config_;
    n.context = context_;
    n.get_proc_address = [](const char* name) -> void* { return reinterpret_cast<void*>(eglGetProcAddress(name)); };
    return n;
}

HeadlessContext::~HeadlessContext() {
    auto dpy = static_cast<EGLDisplay>(display_);
    if (dpy) {
        eglMakeCurrent(dpy, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
        if (context_) eglDestroyContext(dpy, static_cast<EGLContext>(context_));
        eglTerminate(dpy);
    }
}

}  // namespace panoview::gl
