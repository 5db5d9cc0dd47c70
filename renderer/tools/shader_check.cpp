// Compiles every shader program variant to SPIR-V; fails the build with file:line
// messages when a shader is broken. Needs no GL context.
#include <cstdio>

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
