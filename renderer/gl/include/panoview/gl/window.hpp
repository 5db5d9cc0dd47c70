#pragma once
// A window with a GL 4.5 core context through GLFW: how an extended-mode HMD such as the
// DK2 is driven (full screen on the HMD's monitor), and a desk window for tuning. Works
// under Xvfb. Like HeadlessContext, it makes its context current on the creating thread.
#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "panoview/core/image.hpp"
#include "panoview/gl/gl.hpp"

namespace panoview::gl {

class Window {
public:
    struct Options {
        int width = 1920, height = 1080;
        std::string title = "panoview";
        int monitor = -1;    ///< full screen on this monitor (index); -1: a window
        bool vsync = true;
    };
    explicit Window(const Options& opts);
    ~Window();
    Window(const Window&) = delete;
    Window& operator=(const Window&) = delete;

    const ContextInfo& info() const { return info_; }
    int width() const;
    int height() const;
    bool should_close() const;
    /// The refresh rate of the monitor the window is full screen on, in Hz; 0 for a window
    /// on the desktop or when the monitor does not say.
    int monitor_refresh_hz() const;
    /// Handles window events; returns the keys pressed since the last call (GLFW key codes).
    std::vector<int> poll_events();
    /// Cursor movement (pixels) since the last call, while the left button is held.
    std::pair<double, double> take_drag();
    /// Draws `image` (e.g. the stereo pass's output) to fill the window's back buffer.
    void draw(const Texture2D& image);
    /// The back buffer as drawn (call between draw() and swap(); tests and screenshots).
    Image read_back_buffer() const;
    void swap();
    static std::vector<std::string> monitor_names();
    /// The X11 objects behind the window's GLX context, for an OpenXR runtime's Xlib
    /// binding (XR_KHR_opengl_enable), untyped so that no X11 or GLX header leaves this
    /// layer: Display*, the GLX frame-buffer config, its visual, the GLX window and
    /// context. Throws where GLFW is not on X11 with GLX.
    struct NativeGlx {
        void* x_display = nullptr;
        void* glx_fbconfig = nullptr;
        std::uint32_t visual_id = 0;
        std::uint64_t glx_drawable = 0;
        void* glx_context = nullptr;
    };
    NativeGlx native_glx() const;

private:
    void* window_ = nullptr;
    ContextInfo info_;
    std::vector<int> keys_;
    double last_x_ = 0, last_y_ = 0, drag_x_ = 0, drag_y_ = 0;
    bool have_cursor_ = false;
    static void key_callback(void* w, int key, int scancode, int action, int mods);
};

}  // namespace panoview::gl
