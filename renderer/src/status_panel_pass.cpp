#include "status_panel_pass.hpp"

#include <algorithm>

#include "bindings.hpp"
#include "panoview/core/error.hpp"
#include "panoview/renderer/pass_params.hpp"

namespace panoview::renderer {

StatusPanelPass::StatusPanelPass() : block_(sizeof(HudBlock), gl::Buffer::Usage::Dynamic) {}

void StatusPanelPass::set(const Image& img) {
    if (img.empty()) {
        on_ = false;
        return;
    }
    if (img.format != PixelFormat::Rgba8) throw Error("renderer", "the HUD must be an RGBA image");
    if (texture_.width() != img.width || texture_.height() != img.height) {
        texture_ = gl::Texture2D(img.width, img.height, gl::TexFormat::Rgba8);
        texture_.set_sampling(gl::Filter::Linear, gl::Wrap::ClampToEdge);
    }
    texture_.upload(img);
    on_ = true;
}

void StatusPanelPass::draw(const gl::Program& program, const HmdProfile& hmd, const gl::VertexArray& no_attributes) {
    if (!on_) return;
    program.use();
    texture_.bind_sampler(BINDING_HUD_TEXTURE);
    gl::blend_alpha(true);
    for (int e = 0; e < 2; ++e) {
        const double px_per_m = hmd.eye_width_px / hmd.viewport_width_m;
        const int w = std::min(texture_.width(), hmd.eye_width_px), h = std::min(texture_.height(), hmd.eye_height_px);
        const int cx = e * hmd.eye_width_px + int(hmd.lens[e].centre_m.x() * px_per_m);
        const int x = std::clamp(cx - w / 2, e * hmd.eye_width_px, (e + 1) * hmd.eye_width_px - w);
        const int y = std::max(0, int(hmd.eye_height_px * 0.30) - h / 2);  // GL rows from the bottom
        const HudBlock block{{float(x), float(y), float(w), float(h)}};
        block_.write(0, &block, sizeof block);
        block_.bind_uniform(BINDING_HUD_BLOCK);
        gl::viewport(x, y, w, h);
        no_attributes.draw_triangles(3);
    }
    gl::blend_alpha(false);
}

void StatusPanelPass::warm_up(const gl::Program& program, const gl::Texture2D& stand_in, const gl::VertexArray& no_attributes) {
    program.use();
    stand_in.bind_sampler(BINDING_HUD_TEXTURE);
    block_.bind_uniform(BINDING_HUD_BLOCK);
    gl::blend_alpha(true);
    no_attributes.draw_triangles(3);
    gl::blend_alpha(false);
}

}  // namespace panoview::renderer
