#pragma once
// GLSL 450 shaders from files in shaders/, with #include and #define variants, compiled
// through shaderc. Two ways into the driver (docs/shaders.md explains the default):
//  - Spirv: shaderc -> SPIR-V -> ARB_gl_spirv;
//  - Glsl:  shaderc validates and preprocesses (includes resolved), the driver compiles.
// Errors name the file and line the user must edit. Files are read at every build, so a
// rebuilt program picks up edits (hot reload reuses this).
#include <filesystem>
#include <memory>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "panoview/gl/gl.hpp"

namespace panoview::gl {

enum class ShaderBackend { Spirv, Glsl };
const char* backend_name(ShaderBackend b);
ShaderBackend parse_backend(const std::string& s);

struct ShaderSource {
    std::string file;  ///< relative to the shader directory, e.g. "splice.comp.glsl"
    ShaderStage stage;
    std::vector<std::pair<std::string, std::string>> defines;
};

class ShaderCompiler {
public:
    ShaderCompiler(std::filesystem::path shader_dir, ShaderBackend backend);
    ~ShaderCompiler();
    ShaderCompiler(const ShaderCompiler&) = delete;
    ShaderCompiler& operator=(const ShaderCompiler&) = delete;

    /// SPIR-V words of one stage (always produced: it is also the validation step).
    std::vector<std::uint32_t> compile_spirv(const ShaderSource& src) const;
    /// One stage ready for Program, in this compiler's backend.
    Program::Stage compile(const ShaderSource& src) const;
    /// Compile all stages and link. Throws panoview::Error; nothing half-built escapes.
    Program build(const std::vector<ShaderSource>& stages) const;

    /// Every file (sources and includes) read by the builds so far.
    std::set<std::filesystem::path> files_read() const;
    /// Include candidates the builds searched before the file they used, and found absent
    /// (in folders that exist): creating one changes what a build reads.
    std::set<std::filesystem::path> files_absent() const;
    const std::filesystem::path& directory() const { return dir_; }
    ShaderBackend backend() const { return backend_; }

private:
    struct Impl;
    std::filesystem::path dir_;
    ShaderBackend backend_;
    std::unique_ptr<Impl> impl_;  // owned even when the constructor throws
};

}  // namespace panoview::gl
