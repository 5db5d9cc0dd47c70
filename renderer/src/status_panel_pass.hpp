#pragma once
// The status-panel pass: a picture rasterised on the CPU (text), drawn over each eye below
// its lens centre, alpha-blended (shaders/hud.frag.glsl, HudBlock).
#include "panoview/core/hmd_profile.hpp"
#include "panoview/core/image.hpp"
#include "panoview/gl/gl.hpp"

namespace panoview::renderer {

class StatusPanelPass {
public:
    StatusPanelPass();
    /// An RGBA image (straight alpha); empty: no panel. Uploads only when called.
    void set(const Image& rgba);
    bool on() const { return on_; }
    /// Over each eye of the bound target: under the lens centre, a little below it, where
    /// a glance down finds it.
    void draw(const gl::Program& program, const HmdProfile& hmd, const gl::VertexArray& no_attributes);
    /// One hidden draw (the caller sets an empty scissor) with `stand_in` as its texture, so
    /// the driver compiles what it compiles at a first draw before the display loop runs.
    void warm_up(const gl::Program& program, const gl::Texture2D& stand_in, const gl::VertexArray& no_attributes);

private:
    gl::Texture2D texture_;
    bool on_ = false;
    gl::Buffer block_;  ///< HudBlock
};

}  // namespace panoview::renderer
