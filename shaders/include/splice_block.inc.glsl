// The splice pass's uniform block; std140, mirrored by
// renderer/include/panoview/renderer/pass_params.hpp (SpliceBlock).
#ifndef SPLICE_BLOCK_INC_GLSL
#define SPLICE_BLOCK_INC_GLSL
#include "bindings.inc.glsl"
#include "camera_model.inc.glsl"

layout(std140, binding = BINDING_SPLICE_BLOCK) uniform SpliceBlock {
    CameraBlock cam;
    ivec4 rect;        // x0, y0, w, h of this dispatch in the atlas
    ivec4 atlas_size;  // w, h
    uvec4 stamp;       // capture time ns: lo, hi
    vec4 depth;        // DEPTH: x depth pixels per image pixel, y nearest trusted range (m), z 1 if the frame has
                       // depth, w colour texels per depth-atlas texel (each way)
} splice;

#endif
