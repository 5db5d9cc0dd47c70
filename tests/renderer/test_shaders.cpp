// Shaders as files: errors name file and line, a broken edit never replaces working
// programs (hot reload), and both ways into the driver agree.
#include <gtest/gtest.h>

#include <fstream>
#include <regex>
#include <sstream>
#include <thread>

#include "gl_fixture.hpp"
#include "image_compare.hpp"
#include "panoview/core/error.hpp"
#include "panoview/renderer/pass_params.hpp"
#include "panoview/renderer/programs.hpp"
#include "bindings.inc.glsl"
#include "expect_error.hpp"

using namespace panoview;
using test::GlTest;
namespace fs = std::filesystem;

namespace {

fs::path copy_shaders(const std::string& name) {
    const fs::path dst = test::test_output_dir("shaders") / name;
    fs::remove_all(dst);
    fs::copy(PANOVIEW_TEST_SHADER_DIR, dst, fs::copy_options::recursive);
    return dst;
}

void replace_in(const fs::path& f, const std::string& from, const std::string& to) {
    std::ifstream in(f);
    std::stringstream ss;
    ss << in.rdbuf();
    std::string s = ss.str();
    const auto at = s.find(from);
    ASSERT_NE(at, std::string::npos) << from;
    s.replace(at, from.size(), to);
    std::ofstream(f) << s;
}

int line_of(const fs::path& f, const std::string& text) {
    std::ifstream in(f);
    std::string l;
    for (int n = 1; std::getline(in, l); ++n)
        if (l.find(text) != std::string::npos) return n;
    return -1;
}

}  // namespace

class Shaders : public GlTest {};

TEST_F(Shaders, EveryVariantCompiles) {
    gl::ShaderCompiler sc(PANOVIEW_TEST_SHADER_DIR, gl::ShaderBackend::Spirv);
    for (const auto& key : renderer::all_program_keys()) EXPECT_NO_THROW(sc.build(renderer::program_sources(key))) << key;
    gl::ShaderCompiler glsl(PANOVIEW_TEST_SHADER_DIR, gl::ShaderBackend::Glsl);
    for (const auto& key : renderer::all_program_keys()) EXPECT_NO_THROW(glsl.build(renderer::program_sources(key))) << key;
}

TEST_F(Shaders, CompileErrorsNameFileAndLine) {
    const fs::path dir = copy_shaders("broken_include");
    replace_in(dir / "include/camera_model.inc.glsl", "float r2 = dot(p, p);", "float r2 = dot(p, p) + undefined_thing;");
    const int line = line_of(dir / "include/camera_model.inc.glsl", "undefined_thing");
    gl::ShaderCompiler sc(dir, gl::ShaderBackend::Spirv);
    const std::string msg = test::error_message([&] { sc.build(renderer::program_sources("splice")); });
    EXPECT_NE(msg.find("camera_model.inc.glsl:" + std::to_string(line) + ": error"), std::string::npos) << msg;
    EXPECT_NE(msg.find("undefined_thing"), std::string::npos) << msg;
}

// Compiled SPIR-V is reused within the process (every renderer builds the same programs)
// only while every file its compile read still reads the same.
TEST_F(Shaders, SpirvIsReusedOnlyWhileEveryFileReadsTheSame) {
    const fs::path dir = copy_shaders("spirv_reuse");
    const gl::ShaderSource splice = renderer::program_sources("splice").front();
    gl::ShaderCompiler a(dir, gl::ShaderBackend::Spirv);
    const std::vector<std::uint32_t> first = a.compile_spirv(splice);
    // A second compiler (a second renderer) gets the same words and still learns every file
    // behind them, which hot reload watches.
    gl::ShaderCompiler b(dir, gl::ShaderBackend::Spirv);
    EXPECT_EQ(b.compile_spirv(splice), first);
    EXPECT_EQ(b.files_read(), a.files_read());
    EXPECT_GT(b.files_read().size(), 3u);
    // An edit to an include compiles again; a broken one is an error, not the old words.
    replace_in(dir / "include/camera_model.inc.glsl", "float r2 = dot(p, p);", "float r2 = dot(p, p) * 1.0001;");
    EXPECT_NE(b.compile_spirv(splice), first);
    replace_in(dir / "include/camera_model.inc.glsl", "* 1.0001;", "* undefined_thing;");
    EXPECT_THROW(b.compile_spirv(splice), Error);
    replace_in(dir / "include/camera_model.inc.glsl", " * undefined_thing;", ";");
    EXPECT_EQ(gl::ShaderCompiler(dir, gl::ShaderBackend::Spirv).compile_spirv(splice), first);
}

// A new file that an include would now find first (the search runs beside the including
// file before include/) changes what the build reads: no reuse then either.
TEST_F(Shaders, SpirvIsNotReusedWhenANewFileShadowsAnInclude) {
    const fs::path dir = copy_shaders("spirv_shadow");
    const gl::ShaderSource splice = renderer::program_sources("splice").front();
    gl::ShaderCompiler a(dir, gl::ShaderBackend::Spirv);
    const std::vector<std::uint32_t> first = a.compile_spirv(splice);
    EXPECT_EQ(a.files_absent().count(fs::weakly_canonical(dir / "camera_model.inc.glsl")), 1u);
    EXPECT_EQ(a.files_read().count(fs::weakly_canonical(dir / "camera_model.inc.glsl")), 0u);

    fs::copy_file(dir / "include/camera_model.inc.glsl", dir / "camera_model.inc.glsl");
    replace_in(dir / "camera_model.inc.glsl", "float r2 = dot(p, p);", "float r2 = dot(p, p) * 1.0001;");
    gl::ShaderCompiler b(dir, gl::ShaderBackend::Spirv);
    EXPECT_NE(b.compile_spirv(splice), first);
    EXPECT_EQ(b.files_read().count(fs::weakly_canonical(dir / "camera_model.inc.glsl")), 1u);

    fs::remove(dir / "camera_model.inc.glsl");
    EXPECT_EQ(b.compile_spirv(splice), first);
}

TEST_F(Shaders, MissingFilesAreClearErrors) {
    const fs::path dir = copy_shaders("missing_include");
    replace_in(dir / "splice.comp.glsl", "#include \"stamp.inc.glsl\"", "#include \"no_such.inc.glsl\"");
    gl::ShaderCompiler sc(dir, gl::ShaderBackend::Spirv);
    EXPECT_TRUE(test::fails_with([&] { sc.build(renderer::program_sources("splice")); }, "no_such.inc.glsl"));
    fs::remove(dir / "stereo.frag.glsl");
    EXPECT_TRUE(test::fails_with([&] { sc.build(renderer::program_sources("stereo")); }, "cannot read shader file"));
    EXPECT_THROW(gl::ShaderCompiler("/nonexistent/shaders", gl::ShaderBackend::Spirv), Error);
}

// Hot reload: a broken edit keeps the old programs running; fixing it takes effect.
TEST_F(Shaders, ReloadKeepsWorkingProgramsOnError) {
    const fs::path dir = copy_shaders("reload");
    const std::array<CameraModel, 2> cams{test::icub_camera(0, false), test::icub_camera(1, false)};
    renderer::RendererConfig cfg = config(1024, 512);
    cfg.shader_dir = dir;
    renderer::PanoramaRenderer r(cfg, cams, pinhole_of(cams[0].intrinsics));
    r.render({});
    const Image before = r.read_output();
    const auto files = r.shader_files();
    EXPECT_TRUE(std::any_of(files.begin(), files.end(),
                            [](const fs::path& p) { return p.filename() == "eye_pass_block.inc.glsl"; }));

    replace_in(dir / "stereo.frag.glsl", "out_color = vec4(color, 1.0);", "out_color = vec4(color, 1.0) syntax error;");
    EXPECT_THROW(r.reload_shaders(), Error);
    r.render({});
    EXPECT_EQ(test::compare_rgb(r.read_output(), before).max_abs, 0);  // still the old program

    replace_in(dir / "stereo.frag.glsl", "out_color = vec4(color, 1.0) syntax error;", "out_color = vec4(1.0, 0.0, 1.0, 1.0);");
    r.reload_shaders();
    r.render({});
    const Image after = r.read_output();
    EXPECT_EQ(after.pixels[0], 255);
    EXPECT_EQ(after.pixels[1], 0);
    EXPECT_EQ(after.pixels[2], 255);
}

// Hot reload also watches where a new file would shadow an include: creating a broken one
// there fails the reload (naming it), removing it recovers.
TEST_F(Shaders, HotReloadNoticesAFileThatShadowsAnInclude) {
    const fs::path dir = copy_shaders("hot_reload_shadow");
    const std::array<CameraModel, 2> cams{test::icub_camera(0, false), test::icub_camera(1, false)};
    renderer::RendererConfig cfg = config(1024, 512);
    cfg.shader_dir = dir;
    renderer::PanoramaRenderer r(cfg, cams, pinhole_of(cams[0].intrinsics));
    r.enable_hot_reload();
    auto wait_for = [&](renderer::PanoramaRenderer::ReloadResult want) {
        for (int i = 0; i < 100; ++i) {
            if (r.poll_hot_reload() == want) return true;
            std::this_thread::sleep_for(std::chrono::milliseconds(10));
        }
        return false;
    };
    std::ofstream(dir / "frames.inc.glsl") << "const float PI = broken;\n";
    ASSERT_TRUE(wait_for(renderer::PanoramaRenderer::ReloadResult::Failed));
    EXPECT_NE(r.shader_error().find("frames.inc.glsl:"), std::string::npos) << r.shader_error();
    fs::remove(dir / "frames.inc.glsl");
    ASSERT_TRUE(wait_for(renderer::PanoramaRenderer::ReloadResult::Reloaded));
    EXPECT_TRUE(r.shader_error().empty());
}

// The splice dispatches by the local size the shader declares: a reloaded splice.comp.glsl
// with other group shapes (ones that do not divide the footprint) writes the same atlas,
// across the seam too.
TEST_F(Shaders, SpliceDispatchFollowsTheShadersLocalSize) {
    const std::array<CameraModel, 2> cams{test::icub_camera(0, true), test::icub_camera(1, true)};
    const renderer::RendererConfig cfg = config(2048, 1024);
    auto splice_all = [&](renderer::PanoramaRenderer& r) {
        r.splice(frame(Eye::Left, 1000, {10, 5, 0}, test::smooth_texture(640, 480, 3)));
        r.splice(frame(Eye::Left, 2000, {178, -12, 4}, test::smooth_texture(640, 480, 4)));  // across the seam
    };
    renderer::PanoramaRenderer ref(cfg, cams, pinhole_of(cams[0].intrinsics));
    splice_all(ref);
    for (const auto& [x, y] : {std::pair{8, 2}, std::pair{64, 1}, std::pair{5, 7}}) {
        const fs::path dir = copy_shaders("local_size_" + std::to_string(x) + "x" + std::to_string(y));
        replace_in(dir / "splice.comp.glsl", "layout(local_size_x = 32, local_size_y = 4) in;",
                   "layout(local_size_x = " + std::to_string(x) + ", local_size_y = " + std::to_string(y) + ") in;");
        renderer::RendererConfig c = cfg;
        c.shader_dir = dir;
        renderer::PanoramaRenderer r(c, cams, pinhole_of(cams[0].intrinsics));
        splice_all(r);
        EXPECT_TRUE(r.read_atlas(Eye::Left).pixels == ref.read_atlas(Eye::Left).pixels) << x << "x" << y;
        EXPECT_EQ(r.read_atlas_stamps(Eye::Left), ref.read_atlas_stamps(Eye::Left)) << x << "x" << y;
    }
}

// SPIR-V and GLSL source paths give the same picture within a small tolerance.
TEST_F(Shaders, BackendsAgree) {
    const std::array<CameraModel, 2> cams{test::icub_camera(0, true), test::icub_camera(1, true)};
    Image out[2];
    for (int b = 0; b < 2; ++b) {
        renderer::RendererConfig cfg = config(2048, 1024);
        cfg.shader_backend = b == 0 ? renderer::ShaderBackend::Spirv : renderer::ShaderBackend::Glsl;
        renderer::PanoramaRenderer r(cfg, cams, pinhole_of(cams[0].intrinsics));
        r.splice(frame(Eye::Left, 1, {10, 5, 0}, test::smooth_texture(640, 480, 9)));
        r.render({{12, 3, 1}});
        out[b] = r.read_output();
    }
    const auto d = test::compare_rgb(out[0], out[1]);
    EXPECT_LE(d.mean, 0.5);
    EXPECT_GT(d.psnr_db, 40.0);
    RecordProperty("spirv_vs_glsl_max", std::to_string(d.max_abs));
}

// Hot reload driven by file changes (inotify): an edit shows within a second, a broken
// edit keeps the last good output and reports file and line, the fix recovers.
TEST_F(Shaders, HotReloadFollowsFileEdits) {
    const fs::path dir = copy_shaders("hot_reload");
    const std::array<CameraModel, 2> cams{test::icub_camera(0, false), test::icub_camera(1, false)};
    renderer::RendererConfig cfg = config(1024, 512);
    cfg.shader_dir = dir;
    renderer::PanoramaRenderer r(cfg, cams, pinhole_of(cams[0].intrinsics));
    r.enable_hot_reload();
    auto wait_for = [&](renderer::PanoramaRenderer::ReloadResult want) {
        for (int i = 0; i < 100; ++i) {
            const auto got = r.poll_hot_reload();
            if (got == want) return true;
            std::this_thread::sleep_for(std::chrono::milliseconds(10));
        }
        return false;
    };
    r.render({});
    const Image grid = r.read_output();

    replace_in(dir / "stereo.frag.glsl", "out_color = vec4(color, 1.0);", "out_color = vec4(0.0, 1.0, 0.0, 1.0);");
    ASSERT_TRUE(wait_for(renderer::PanoramaRenderer::ReloadResult::Reloaded));  // within a second
    r.render({});
    EXPECT_EQ(r.read_output().pixels[1], 255);

    replace_in(dir / "include/frames.inc.glsl", "const float PI", "const float PI = broken;\nconst float PI_");
    ASSERT_TRUE(wait_for(renderer::PanoramaRenderer::ReloadResult::Failed));
    EXPECT_NE(r.shader_error().find("frames.inc.glsl:"), std::string::npos) << r.shader_error();
    r.render({});
    EXPECT_EQ(r.read_output().pixels[1], 255);  // the last good program still runs

    replace_in(dir / "include/frames.inc.glsl", "const float PI = broken;\nconst float PI_", "const float PI");
    replace_in(dir / "stereo.frag.glsl", "out_color = vec4(0.0, 1.0, 0.0, 1.0);", "out_color = vec4(color, 1.0);");
    ASSERT_TRUE(wait_for(renderer::PanoramaRenderer::ReloadResult::Reloaded));
    EXPECT_TRUE(r.shader_error().empty());
    r.render({});
    EXPECT_EQ(test::compare_rgb(r.read_output(), grid).max_abs, 0);
}

// Every uniform block as the driver laid it out against its C++ mirror, and every block's
// binding against the name in shaders/include/bindings.inc.glsl, for every program variant
// the renderer builds (the simulator's scene block: tests/robot/test_sim.cpp): a field
// added on one side only, or a binding renumbered in one language, fails here.
TEST_F(Shaders, UniformBlocksMatchTheirCppMirrorsAndNamedBindings) {
    gl::ShaderCompiler glsl(PANOVIEW_TEST_SHADER_DIR, gl::ShaderBackend::Glsl);  // names survive GLSL only
    struct Expect {
        const char* block;
        int binding;
        std::size_t size;
    };
    const std::vector<Expect> uniform{{"SpliceBlock", BINDING_SPLICE_BLOCK, sizeof(renderer::SpliceBlock)},
                                      {"EyePassBlock", BINDING_EYE_PASS_BLOCK, sizeof(renderer::EyePassBlock)},
                                      {"HudBlock", BINDING_HUD_BLOCK, sizeof(renderer::HudBlock)}};
    auto check = [&](const gl::Program& p, const std::string& what, int* found) {
        for (const auto& e : uniform)
            if (const auto b = p.uniform_block(e.block)) {  // only the blocks this program uses
                ++*found;
                EXPECT_EQ(b->binding, e.binding) << what << ": " << e.block;
                EXPECT_EQ(std::size_t(b->size_bytes), e.size) << what << ": " << e.block;
            }
        for (const auto& [name, binding] : {std::pair<const char*, int>{"GridVertices", BINDING_GRID_VERTICES},
                                            {"GridCells", BINDING_GRID_CELLS},
                                            {"GridCamera", BINDING_GRID_CAMERA}}) {
            const auto b = p.storage_block(name);
            if (b) {
                EXPECT_EQ(b->binding, binding) << what << ": " << name;
            }
        }
    };
    int found = 0;
    for (const auto& key : renderer::all_program_keys()) check(glsl.build(renderer::program_sources(key)), key, &found);
    EXPECT_GE(found, int(renderer::all_program_keys().size()));  // each program has its block
}
