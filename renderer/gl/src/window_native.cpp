// The window's X11/GLX objects, for an OpenXR runtime's Xlib binding
// (XR_KHR_opengl_enable with XrGraphicsBindingOpenGLXlibKHR). Apart from window.cpp so
// that GLFW's native header meets epoxy's GLX one in this file only.
#include <epoxy/gl.h>
#include <epoxy/glx.h>
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#define GLFW_EXPOSE_NATIVE_X11
#define GLFW_EXPOSE_NATIVE_GLX
#include <GLFW/glfw3native.h>

#include "panoview/core/error.hpp"
#include "panoview/gl/window.hpp"

namespace panoview::gl {

Window::NativeGlx Window::native_glx() const {
    auto* w = static_cast<GLFWwindow*>(window_);
    NativeGlx n;
    Display* dpy = glfwGetX11Display();
    GLXContext ctx = glfwGetGLXContext(w);
    if (!dpy || !ctx) throw Error("window", "not an X11 window with a GLX context (GLFW on Wayland or EGL?)");
    int id = 0;
    if (glXQueryContext(dpy, ctx, GLX_FBCONFIG_ID, &id) != Success)
        throw Error("window", "glXQueryContext(GLX_FBCONFIG_ID) failed");
    const int attrs[] = {GLX_FBCONFIG_ID, id, None};
    int count = 0;
    GLXFBConfig* configs = glXChooseFBConfig(dpy, DefaultScreen(dpy), attrs, &count);
    if (!configs || count < 1) throw Error("window", "the context's GLX frame-buffer config is not found");
    XVisualInfo* vi = glXGetVisualFromFBConfig(dpy, configs[0]);
    n.x_display = dpy;
    n.glx_fbconfig = configs[0];
    n.visual_id = vi ? std::uint32_t(vi->visualid) : 0;
    if (vi) XFree(vi);
    XFree(configs);  // the config handle itself stays valid: it belongs to the display
    n.glx_drawable = std::uint64_t(glfwGetGLXWindow(w));
    n.glx_context = ctx;
    return n;
}

}  // namespace panoview::gl
