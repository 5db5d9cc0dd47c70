#include "splice_pass.hpp"

#include "bindings.hpp"
#include "panoview/renderer/pass_params.hpp"

namespace panoview::renderer {

SplicePass::SplicePass() : block_(sizeof(SpliceBlock), gl::Buffer::Usage::Dynamic) {}

Footprint SplicePass::dispatch(const gl::Program& program, EyeAtlas& eye, const UploadSlot& slot, const PlacedCamera& pc,
                               TimeNs capture_time_ns, const RendererConfig& cfg, RendererStats& stats, double depth_scale) {
    SpliceBlock block{};
    block.cam = make_camera_block(pc, cfg.sphere_radius_m, cfg.feather_px, eye.r2_limit, true);
    block.atlas_size[0] = cfg.atlas.width;
    block.atlas_size[1] = cfg.atlas.height;
    store_stamp(capture_time_ns, block.stamp);
    block.depth[0] = float(depth_scale);
    block.depth[1] = float(cfg.depth_near_m);
    block.depth[2] = cfg.depth && depth_scale > 0 ? 1.0f : 0.0f;
    block.depth[3] = float(cfg.depth_atlas_downscale);
    program.use();
    // The shader's local size, whatever a reloaded splice.comp.glsl declares.
    const std::array<int, 3> group = program.work_group_size();
    eye.atlas_color.bind_image(BINDING_SPLICE_ATLAS_COLOR, gl::Access::ReadWrite);
    eye.atlas_stamp.bind_image(BINDING_SPLICE_ATLAS_STAMP, gl::Access::ReadWrite);
    slot.texture.bind_sampler(BINDING_SPLICE_FRAME);
    if (cfg.depth) {
        eye.atlas_depth.bind_image(BINDING_SPLICE_ATLAS_DEPTH, gl::Access::ReadWrite);
        // (A frame without depth reads nothing from it; something valid is bound anyway.)
        (depth_scale > 0 ? slot.depth : eye.slots[0].depth).bind_sampler(BINDING_SPLICE_FRAME_DEPTH);
    }
    // With depth, a surface (this frame's, or one the atlas already holds) may lie anywhere
    // from the nearest trusted range to infinitely far, its texels beyond the sphere's.
    const Footprint footprint = atlas_footprint(cfg.atlas, pc, cfg.sphere_radius_m, 2, cfg.depth ? cfg.depth_near_m : 0.0);
    for (const TexelRect& r : footprint) {
        block.rect[0] = r.x0;
        block.rect[1] = r.y0;
        block.rect[2] = r.w;
        block.rect[3] = r.h;
        block_.write(0, &block, sizeof(block));
        block_.bind_uniform(BINDING_SPLICE_BLOCK);
        gl::dispatch_compute((r.w + group[0] - 1) / group[0], (r.h + group[1] - 1) / group[1], 1);
        stats.texels_dispatched += static_cast<std::uint64_t>(r.area());
        eye.coverage.mark(r);
        // Rects of one frame never overlap, but the next frame's may: order them.
        gl::barrier_images_and_textures();
    }
    return footprint;
}

}  // namespace panoview::renderer
