#pragma once
// For GL-level code beside the renderer (a window presenting its output, a compositor
// handing it to an HMD runtime): the renderer's output as a GL texture. The renderer's
// own header stays free of GL types; this one is where they meet.
#include "panoview/gl/gl.hpp"
#include "panoview/renderer/panorama_renderer.hpp"

namespace panoview::renderer {

class GlAccess {
public:
    /// Both eyes side by side, panel size; valid while the renderer lives.
    static const gl::Texture2D& output(const PanoramaRenderer& r);
    /// An eye's atlas colour (RGBA8, row 0 its top: lat +90), the atlas size.
    static const gl::Texture2D& atlas(const PanoramaRenderer& r, Eye e);
};

}  // namespace panoview::renderer
