// Compiles every shader program variant to SPIR-V; fails the build with file:line
// messages when a shader is broken. Needs no GL context.
#include <cstdio>
#include <filesystem>

#include "panoview/core/error.hpp"
#include "panoview/gl/shader_compiler.hpp"
#include "panoview/renderer/programs.hpp"

int main(int argc, char** argv) {
    if (argc != 2) {
        std::fprintf(stderr, "usage: panoview_shader_check SHADER_DIR\n");
        return 2;
    }
    int failures = 0;
    try {
        panoview::gl::ShaderCompiler sc(argv[1], panoview::gl::ShaderBackend::Spirv);
        // Every stage file as it is (other modules' programs too), then the renderer's variants.
        for (const auto& entry : std::filesystem::directory_iterator(argv[1])) {
            const std::string name = entry.path().filename().string();
            panoview::gl::ShaderStage stage;
            if (name.ends_with(".comp.glsl")) stage = panoview::gl::ShaderStage::Compute;
            else if (name.ends_with(".vert.glsl")) stage = panoview::gl::ShaderStage::Vertex;
            else if (name.ends_with(".frag.glsl")) stage = panoview::gl::ShaderStage::Fragment;
            else continue;
            try {
                sc.compile_spirv({name, stage, {}});
            } catch (const panoview::Error& e) {
                std::fprintf(stderr, "%s\n", e.what());
                ++failures;
            }
        }
        for (const auto& key : panoview::renderer::all_program_keys()) {
            for (const auto& src : panoview::renderer::program_sources(key)) {
                try {
                    sc.compile_spirv(src);
                } catch (const panoview::Error& e) {
                    std::fprintf(stderr, "%s (program %s)\n", e.what(), key.c_str());
                    ++failures;
                }
            }
        }
    } catch (const panoview::Error& e) {
        std::fprintf(stderr, "%s\n", e.what());
        return 1;
    }
    return failures ? 1 : 0;
}
