#pragma once
// PanoramaRenderer's insides: the passes over the atlas set (atlas_set.hpp): the splice
// pass (splice_pass.hpp), the stereo pass (render() and the lens grids, here), the
// status-panel pass (status_panel_pass.hpp), and what they share: the program variants,
// the shader compiler, the GPU timeline, read-backs, hot reload. The public header shows
// none of it.
#include <array>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "panoview/gl/file_watcher.hpp"
#include "panoview/gl/gl.hpp"
#include "panoview/gl/shader_compiler.hpp"
#include "panoview/renderer/cpu/atlas_coverage.hpp"
#include "panoview/renderer/cpu/direct_lens_grid.hpp"
#include "panoview/renderer/cpu/lens_grid.hpp"
#include "panoview/renderer/panorama_renderer.hpp"

#include "atlas_set.hpp"
#include "splice_pass.hpp"
#include "stereo_pass.hpp"
#include "status_panel_pass.hpp"

namespace panoview::renderer {

struct PanoramaRenderer::Impl {
    Impl(const RendererConfig& cfg, const std::array<CameraModel, 2>& cameras, const HmdProfile& hmd);
    ~Impl();

    // What PanoramaRenderer's methods do (they forward here).
    SpliceMarks splice(const StampedFrame& frame);
    void render(const ViewParams& view);
    void clear();
    void reload_shaders();
    std::vector<std::filesystem::path> shader_files() const;
    void enable_hot_reload();
    ReloadResult poll_hot_reload();
    void set_hmd(const HmdProfile& hmd);
    void set_hud(const Image& rgba);
    void set_render_target(RenderTarget t);
    bool start_output_readback(std::uint64_t tag);
    Image read_output() const;
    Image read_atlas(Eye eye) const;
    std::vector<std::uint32_t> read_atlas_stamps(Eye eye) const;
    std::vector<float> read_atlas_depth(Eye eye) const;
    std::optional<FrameStamp> newest(Eye e) const;

    const gl::Program& program(const std::string& key);
    /// Every program this renderer may draw with the current HMD, built (and drawn once,
    /// hidden, with cfg.warm_up_programs).
    void build_programs();
    void warm_up_draws(bool fresh_buffers);  ///< each program drawn once, hidden, into the render target
    void bind_target() const;

    RendererConfig cfg_;
    std::array<CameraModel, 2> cameras_;
    HmdProfile hmd_;
    gl::ShaderCompiler compiler_;
    std::map<std::string, gl::Program> programs_;
    AtlasSet eyes_;
    void note_change(EyeAtlas& s, const TexelRect& r);
    SplicePass splice_pass_;
    gl::Texture2D output_;
    gl::Framebuffer output_fb_;
    RenderTarget target_ = RenderTarget::Output;
    gl::VertexArray no_attributes_;
    StatusPanelPass status_panel_;
    RendererStats stats_;
    StereoPass stereo_;  ///< after what its context refers to
    gl::GpuTimeline timeline_;
    std::unique_ptr<gl::AsyncReadback> readback_;
    std::unique_ptr<gl::FileWatcher> watcher_;
    std::string shader_error_;
};

}  // namespace panoview::renderer
