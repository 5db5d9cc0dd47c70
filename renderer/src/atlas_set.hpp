#pragma once
// The atlas set the passes work over: per eye, the panorama atlas (colour and capture
// stamps), the coverage maps the stereo pass skips work by, and the upload ring its frames
// arrive through.
#include <array>
#include <vector>

#include "panoview/core/stamped_frame.hpp"
#include "panoview/gl/gl.hpp"
#include "panoview/renderer/cpu/atlas_coverage.hpp"
#include "panoview/renderer/cpu/depth_span_map.hpp"

namespace panoview::renderer {

/// One upload slot: a persistent-mapped buffer, the texture it fills, and the fence that
/// says the GPU is done reading it.
struct UploadSlot {
    gl::Buffer pbo;
    gl::Texture2D texture;
    gl::Texture2D depth;  ///< the frame's range image (R16ui, mm), when it had one (RendererConfig::depth)
    gl::Fence fence;
};

struct EyeAtlas {
    gl::Texture2D atlas_color;
    gl::Texture2D atlas_stamp;
    gl::Texture2D atlas_depth;  ///< inverse range per texel (R16f, 1/m), with RendererConfig::depth
    AtlasCoverage coverage;  ///< where the splices have written (coarse, conservative)
    AtlasCoverage full;      ///< where they have covered every texel fully (conservative inward)
    DepthSpanMap depth_span; ///< with depth: the inverse ranges spliced, coarsely (where edges are)
    std::vector<UploadSlot> slots;
    int next_slot = 0;
    int newest_slot = -1;
    FrameStamp newest_stamp;
    double r2_limit = 0;  ///< the camera's calibrated field (pass_params.hpp)
    /// Texel rectangles written since the last take_atlas_changes() (for copies of the
    /// atlas elsewhere: an OpenXR equirect layer); merged into one when they pile up.
    std::vector<TexelRect> changes;
};

using AtlasSet = std::array<EyeAtlas, 2>;

}  // namespace panoview::renderer
