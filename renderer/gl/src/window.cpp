#include "panoview/gl/window.hpp"

#include "gl_headers.hpp"
// GLFW after epoxy: GLFW must not pull in its own GL header.
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#include <spdlog/spdlog.h>

#include <cstring>
#include <mutex>

#include "panoview/core/error.hpp"

namespace panoview::gl {

namespace {

std::string g_last_error;
void error_callback(int code, const char* msg) { g_last_error = std::to_string(code) + " " + msg; }

void ensure_glfw() {
    static std::once_flag once;
    static bool ok = false;
    std::call_once(once, [] {
        glfwSetErrorCallback(error_callback);
        ok = glfwInit() == GLFW_TRUE;
    });
    if (!ok) throw Error("window", "GLFW cannot initialise (no display? run under Xvfb or use headless mode): " + g_last_error);
}

}  // namespace

void Window::key_callback(void* w, int key, int, int action, int) {
    if (action != GLFW_PRESS) return;
    auto* self = static_cast<Window*>(glfwGetWindowUserPointer(static_cast<GLFWwindow*>(w)));
    if (self) self->keys_.push_back(key);
}

Window::Window(const Options& o) {
    ensure_glfw();
    glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 4);
    glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 5);
    glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
    glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
    GLFWmonitor* monitor = nullptr;
    if (o.monitor >= 0) {
        int n = 0;
        GLFWmonitor** ms = glfwGetMonitors(&n);
        if (o.monitor >= n) throw Error("window", "monitor " + std::to_string(o.monitor) + " does not exist (" + std::to_string(n) + " found)");
        monitor = ms[o.monitor];
    }
    GLFWwindow* w = glfwCreateWindow(o.width, o.height, o.title.c_str(), monitor, nullptr);
    if (!w) throw Error("window", "cannot create a GL 4.5 core window: " + g_last_error);
    window_ = w;
    glfwMakeContextCurrent(w);
    glfwSwapInterval(o.vsync ? 1 : 0);
    glfwSetWindowUserPointer(w, this);
    glfwSetKeyCallback(w, [](GLFWwindow* win, int k, int s, int a, int m) { key_callback(win, k, s, a, m); });
    glfwSetCursorPosCallback(w, [](GLFWwindow* win, double x, double y) {
        auto* self = static_cast<Window*>(glfwGetWindowUserPointer(win));
        if (!self) return;
        if (self->have_cursor_ && glfwGetMouseButton(win, GLFW_MOUSE_BUTTON_LEFT) == GLFW_PRESS) {
            self->drag_x_ += x - self->last_x_;
            self->drag_y_ += y - self->last_y_;
        }
        self->last_x_ = x;
        self->last_y_ = y;
        self->have_cursor_ = true;
    });
    info_ = query_context_info();
}

int Window::monitor_refresh_hz() const {
    GLFWmonitor* m = glfwGetWindowMonitor(static_cast<GLFWwindow*>(window_));
    if (!m) return 0;
    const GLFWvidmode* mode = glfwGetVideoMode(m);
    return mode ? mode->refreshRate : 0;
}

Window::~Window() {
    if (window_) glfwDestroyWindow(static_cast<GLFWwindow*>(window_));
}

int Window::width() const {
    int w = 0, h = 0;
    glfwGetFramebufferSize(static_cast<GLFWwindow*>(window_), &w, &h);
    return w;
}

int Window::height() const {
    int w = 0, h = 0;
    glfwGetFramebufferSize(static_cast<GLFWwindow*>(window_), &w, &h);
    return h;
}

bool Window::should_close() const { return glfwWindowShouldClose(static_cast<GLFWwindow*>(window_)); }

std::vector<int> Window::poll_events() {
    glfwPollEvents();
    std::vector<int> k;
    k.swap(keys_);
    return k;
}

std::pair<double, double> Window::take_drag() {
    const std::pair<double, double> d{drag_x_, drag_y_};
    drag_x_ = drag_y_ = 0;
    return d;
}

void Window::draw(const Texture2D& image) {
    GLuint fb = 0;
    glCreateFramebuffers(1, &fb);
    glNamedFramebufferTexture(fb, GL_COLOR_ATTACHMENT0, image.id(), 0);
    glBlitNamedFramebuffer(fb, 0, 0, 0, image.width(), image.height(), 0, 0, width(), height(), GL_COLOR_BUFFER_BIT,
                           GL_LINEAR);
    glDeleteFramebuffers(1, &fb);
    check("Window::draw");
}

Image Window::read_back_buffer() const {
    Image img = gl::read_back_buffer(width(), height());
    flip_rows(img);  // GL rows run bottom-up
    return img;
}

void Window::swap() { glfwSwapBuffers(static_cast<GLFWwindow*>(window_)); }

std::vector<std::string> Window::monitor_names() {
    ensure_glfw();
    int n = 0;
    GLFWmonitor** ms = glfwGetMonitors(&n);
    std::vector<std::string> out;
    for (int i = 0; i < n; ++i) out.emplace_back(glfwGetMonitorName(ms[i]));
    return out;
}

}  // namespace panoview::gl
