#pragma once
// The splice pass: one stamped frame, already uploaded, written into its eye's atlas over
// the frame's footprint only (shaders/splice.comp.glsl, SpliceBlock).
#include "atlas_set.hpp"
#include "panoview/core/panorama_geometry.hpp"
#include "panoview/renderer/panorama_renderer.hpp"

namespace panoview::renderer {

class SplicePass {
public:
    SplicePass();
    /// Dispatches `program` over the footprint of `pc` in `eye`'s atlas, reading `slot`'s
    /// texture; marks the coverage written and counts the texels. Returns the footprint.
    /// With cfg.depth, `depth_scale` > 0 says the slot holds the frame's range image at that
    /// many depth pixels per image pixel (0: the frame has none).
    Footprint dispatch(const gl::Program& program, EyeAtlas& eye, const UploadSlot& slot, const PlacedCamera& pc,
                       TimeNs capture_time_ns, const RendererConfig& cfg, RendererStats& stats, double depth_scale = 0);

private:
    gl::Buffer block_;  ///< SpliceBlock
};

}  // namespace panoview::renderer
