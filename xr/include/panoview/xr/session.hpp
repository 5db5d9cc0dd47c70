#pragma once
// panoview as an OpenXR application: an instance, the HMD system, a session on the
// caller's OpenGL context (headless EGL through XR_MNDX_egl_enable), its reference spaces,
// swapchains and the frame loop. No OpenXR type appears here; the runtime's errors come
// back as panoview::Error("xr: <call>", "<XrResult name> ...").
//
// Threading: every call on the thread whose GL context the session was made with.
#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "panoview/core/clock.hpp"
#include "panoview/gl/gl.hpp"
#include "panoview/gl/window.hpp"
#include "panoview/xr/views.hpp"

namespace panoview::xr {

struct SessionOptions {
    std::string application = "panoview";
    /// Ask for XR_KHR_composition_layer_equirect2 (the equirect layer mode); without it in
    /// the runtime, equirect() says false.
    bool want_equirect = true;
    /// Load the Khronos core validation layer (XR_APILAYER_LUNARG_core_validation) and
    /// count what it reports; a missing layer is an error naming it.
    bool validation = false;
};

/// The session's lifecycle as OpenXR defines it.
enum class SessionState { Unknown, Idle, Ready, Synchronized, Visible, Focused, Stopping, LossPending, Exiting };
const char* session_state_name(SessionState s);

/// One frame's timing from xrWaitFrame, on panoview's monotonic clock.
struct FrameTiming {
    std::int64_t xr_time = 0;          ///< the runtime's XrTime for the display
    TimeNs predicted_display_ns = 0;   ///< when its picture is predicted to be seen
    TimeNs period_ns = 0;              ///< the display's period
    TimeNs waited_ns = 0;              ///< when xrWaitFrame returned
    bool should_render = false;
};

/// A located view: its pose in the app's space and its field.
struct View {
    XrPoseData pose;
    Fov fov;
};

class Swapchain;

/// What one frame hands the runtime. Every value is checked before it is submitted; a
/// layer that fails the check is left out of the frame and the error is logged once a
/// second (the display loop goes on).
struct FrameLayers {
    struct Projection {
        const Swapchain* image = nullptr;          ///< both eyes side by side
        std::array<XrPoseData, 2> pose;
        std::array<Fov, 2> fov;
        int eye_width_px = 0, eye_height_px = 0;
    };
    struct Equirect {
        std::array<const Swapchain*, 2> image{};   ///< each eye's atlas, for that eye only
        EquirectGeometry geometry;
    };
    struct Quad {
        const Swapchain* image = nullptr;
        QuadGeometry geometry;
    };
    std::optional<Projection> projection;
    std::optional<Equirect> equirect;
    std::optional<Quad> quad;
};

class Session {
public:
    /// Creates the instance, finds the HMD system and makes a session on `gl`'s context
    /// (current on this thread). Throws panoview::Error naming a missing runtime, a missing
    /// extension or layer, or the call the runtime refused.
    Session(const gl::HeadlessContext& gl, const SessionOptions& opts);
    /// The same on a window's GLX context (XR_KHR_opengl_enable's Xlib binding): what
    /// desktop runtimes such as SteamVR take. The window must outlive the session.
    Session(const gl::Window& window, const SessionOptions& opts);
    ~Session();
    Session(const Session&) = delete;
    Session& operator=(const Session&) = delete;

    std::string runtime_name() const;   ///< "Monado(XRT) by Collabora et al ... 24.0.0"
    std::string system_name() const;    ///< "Monado: Simulated HMD"
    /// The runtime's recommended per-eye image size.
    std::pair<int, int> recommended_eye_size() const;
    bool equirect() const;              ///< XR_KHR_composition_layer_equirect2 enabled

    /// Handles the runtime's events (never waits): begins the session when READY, ends it
    /// when STOPPING, and notes EXITING, LOSS_PENDING and instance loss.
    void poll_events();
    SessionState state() const;
    /// Begun and not yet ended: frames may be waited for.
    bool running() const;
    /// The runtime ended it (EXITING, LOSS_PENDING, instance loss) or request_exit() was
    /// answered: no more frames will come.
    bool done() const;
    /// Why done(), for the log.
    std::string done_reason() const;
    /// Done because the session or the runtime was lost (LOSS_PENDING, instance loss,
    /// XR_ERROR_SESSION_LOST or XR_ERROR_INSTANCE_LOST), not because it was asked to end.
    bool lost() const;
    /// Ask the runtime to end the session (it goes STOPPING, then EXITING).
    void request_exit();
    /// The state changes seen, in order (tests).
    const std::vector<SessionState>& history() const;

    /// xrWaitFrame then xrBeginFrame. Only while running().
    FrameTiming begin_frame();
    /// xrEndFrame with the layers that pass their checks (none when !should_render).
    void end_frame(const FrameTiming& t, const FrameLayers& layers);

    /// The two views at the frame's display time, in the app's space; nullopt when the
    /// runtime has no valid orientation for them.
    std::optional<std::array<View, 2>> locate_views(const FrameTiming& t);
    /// The head (the VIEW space) in the app's space at the frame's display time.
    std::optional<XrPoseData> locate_head(const FrameTiming& t);
    /// Recentre: the app's space becomes LOCAL turned so that the head's current heading
    /// (yaw about up) is straight ahead; done with a new reference space, so the runtime,
    /// the views and every layer agree on it.
    void recentre(const FrameTiming& t);

    /// A colour swapchain (sRGB 8-bit where the runtime offers it), width x height.
    std::unique_ptr<Swapchain> make_swapchain(int width, int height, bool static_image = false);
    /// What the validation layer and the runtime's debug messages reported as errors so far.
    std::uint64_t validation_errors() const;
    std::uint64_t layers_refused() const;  ///< layers left out by panoview's own checks

    struct Impl;

private:
    void open(const SessionOptions& opts, const void* egl, const void* glx);
    std::unique_ptr<Impl> impl_;
};

/// The layer mode the session can give: equirect only where the runtime enabled equirect2
/// (op::XrDisplay falls back the same way, and says so).
LayerMode usable_layers(const Session& s, LayerMode wanted);
/// A distortion-free profile of the runtime's recommended size, 90 deg wide: what a
/// renderer starts with until the first frame locates the views (xr::layout_views).
HmdProfile provisional_profile(const Session& s);

/// A runtime's swapchain of GL textures. acquire() waits for the next image and returns
/// its GL name, to be written and then release()d before end_frame.
class Swapchain {
public:
    ~Swapchain();
    int width() const { return width_; }
    int height() const { return height_; }
    std::int64_t format() const { return format_; }  ///< the GL internal format
    std::size_t image_count() const { return images_.size(); }
    /// Acquire and wait; returns {index, GL texture}.
    std::pair<std::size_t, unsigned> acquire();
    void release();
    /// The GL textures (tests read back what was written).
    const std::vector<unsigned>& images() const { return images_; }
    /// The image released last (what the next end_frame shows).
    std::size_t last_released() const { return last_released_; }

private:
    friend class Session;
    Swapchain() = default;
    void* handle_ = nullptr;  // XrSwapchain
    Session::Impl* session_ = nullptr;
    int width_ = 0, height_ = 0;
    std::int64_t format_ = 0;
    std::vector<unsigned> images_;
    std::size_t acquired_ = 0, last_released_ = 0;
    bool holding_ = false;
};

}  // namespace panoview::xr
