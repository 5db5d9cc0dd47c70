#include "panoview/gl/shader_compiler.hpp"

#include <shaderc/shaderc.hpp>

#include <fstream>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <regex>
#include <sstream>

#include "panoview/core/error.hpp"

namespace panoview::gl {

namespace fs = std::filesystem;

namespace {

std::optional<std::string> try_read(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    if (!in) return std::nullopt;
    std::ostringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

std::string read_text(const fs::path& p, const std::string& where) {
    auto text = try_read(p);
    if (!text) throw Error(where, "cannot read shader file " + p.string());
    return std::move(*text);
}

shaderc_shader_kind kind_of(ShaderStage s) {
    switch (s) {
        case ShaderStage::Vertex: return shaderc_glsl_vertex_shader;
        case ShaderStage::Fragment: return shaderc_glsl_fragment_shader;
        case ShaderStage::Compute: return shaderc_glsl_compute_shader;
    }
    return shaderc_glsl_compute_shader;
}

struct IncludeResult : shaderc_include_result {
    std::string name_str, content_str;
};

// A file one compile depended on: its contents, or nullopt where it was searched for and
// absent (an include candidate ahead of the one used, whose creation would shadow it).
using FileRead = std::pair<fs::path, std::optional<std::string>>;

// Resolves #include "x" relative to the including file, then to the shader directory
// and its include/ folder; records every file it reads, and the candidates it found absent
// before it, for hot reload and the SPIR-V reuse check.
class Includer : public shaderc::CompileOptions::IncluderInterface {
public:
    Includer(fs::path dir, std::set<fs::path>* read, std::set<fs::path>* absent, std::mutex* mu,
             std::vector<FileRead>* used)
        : dir_(std::move(dir)), read_(read), absent_(absent), mu_(mu), used_(used) {}

    shaderc_include_result* GetInclude(const char* requested, shaderc_include_type, const char* requesting,
                                       size_t) override {
        auto* r = new IncludeResult;
        const fs::path from = fs::path(requesting).parent_path();
        for (const fs::path& cand : {dir_ / from / requested, dir_ / requested, dir_ / "include" / requested}) {
            std::error_code ec;
            const fs::path canonical = fs::weakly_canonical(cand);
            if (fs::is_regular_file(cand, ec)) {
                r->content_str = try_read(cand).value_or("");
                r->name_str = fs::relative(cand, dir_).lexically_normal().string();
                std::lock_guard<std::mutex> lk(*mu_);
                read_->insert(canonical);
                if (used_) used_->emplace_back(canonical, r->content_str);
                break;
            }
            if (fs::is_directory(canonical.parent_path(), ec)) {
                std::lock_guard<std::mutex> lk(*mu_);
                absent_->insert(canonical);
                if (used_) used_->emplace_back(canonical, std::nullopt);
            }
        }
        // An empty name tells shaderc the include failed; the content is its message.
        if (r->name_str.empty()) r->content_str = std::string("cannot find include file \"") + requested + "\"";
        r->source_name = r->name_str.c_str();
        r->source_name_length = r->name_str.size();
        r->content = r->content_str.c_str();
        r->content_length = r->content_str.size();
        r->user_data = nullptr;
        return r;
    }
    void ReleaseInclude(shaderc_include_result* data) override { delete static_cast<IncludeResult*>(data); }

private:
    fs::path dir_;
    std::set<fs::path>* read_;
    std::set<fs::path>* absent_;
    std::mutex* mu_;
    std::vector<FileRead>* used_;
};

// SPIR-V already compiled in this process (every renderer builds the same two dozen
// programs; tests build many renderers), keyed by file, stage and defines. An entry holds
// the contents of every file that compile read and is used only while all of them still
// read the same and every include candidate it found absent is still absent, so an edit
// (hot reload) or a new file that shadows an include compiles again.
struct SpirvCacheEntry {
    std::vector<FileRead> files;
    std::vector<std::uint32_t> spirv;
};
std::mutex g_cache_mu;
std::map<std::string, SpirvCacheEntry> g_cache;

// `stage_text` is the stage file as just read (the entry's first file).
bool unchanged(const SpirvCacheEntry& e, const std::string& stage_text) {
    if (e.files.front().second != std::optional<std::string>(stage_text)) return false;
    for (std::size_t i = 1; i < e.files.size(); ++i)
        if (try_read(e.files[i].first) != e.files[i].second) return false;
    return true;
}

}  // namespace

struct ShaderCompiler::Impl {
    shaderc::Compiler compiler;
    mutable std::set<fs::path> read, absent;
    mutable std::mutex mu;

    shaderc::CompileOptions options(const fs::path& dir, const ShaderSource& src,
                                    std::vector<FileRead>* used = nullptr) const {
        shaderc::CompileOptions o;
        o.SetTargetEnvironment(shaderc_target_env_opengl, shaderc_env_version_opengl_4_5);
        o.SetSourceLanguage(shaderc_source_language_glsl);
        o.SetForcedVersionProfile(450, shaderc_profile_core);
        o.SetOptimizationLevel(shaderc_optimization_level_performance);
        // No SetGenerateDebugInfo(): Mesa 22.3 rejects SPIR-V carrying debug info
        // (glSpecializeShaderARB fails with GL_INVALID_VALUE and an empty log; measured).
        for (const auto& [k, v] : src.defines) o.AddMacroDefinition(k, v);
        o.SetIncluder(std::make_unique<Includer>(dir, &read, &absent, &mu, used));
        return o;
    }
};

const char* backend_name(ShaderBackend b) { return b == ShaderBackend::Spirv ? "spirv" : "glsl"; }

ShaderBackend parse_backend(const std::string& s) {
    if (s == "spirv") return ShaderBackend::Spirv;
    if (s == "glsl") return ShaderBackend::Glsl;
    throw Error("shader backend", "unknown backend '" + s + "' (expected spirv or glsl)");
}

ShaderCompiler::ShaderCompiler(fs::path shader_dir, ShaderBackend backend)
    : dir_(std::move(shader_dir)), backend_(backend), impl_(std::make_unique<Impl>()) {
    std::error_code ec;
    if (!fs::is_directory(dir_, ec)) throw Error("shaders", "shader directory " + dir_.string() + " does not exist");
}

ShaderCompiler::~ShaderCompiler() = default;  // here, where Impl is complete

std::vector<std::uint32_t> ShaderCompiler::compile_spirv(const ShaderSource& src) const {
    const fs::path path = dir_ / src.file;
    const std::string text = read_text(path, "shader " + src.file);
    const fs::path canonical = fs::weakly_canonical(path);
    {
        std::lock_guard<std::mutex> lk(impl_->mu);
        impl_->read.insert(canonical);
    }
    std::string key = canonical.string() + '\n' + std::to_string(int(src.stage));
    for (const auto& [k, v] : src.defines) key += '\n' + k + '=' + v;
    {
        std::lock_guard<std::mutex> lk(g_cache_mu);
        const auto it = g_cache.find(key);
        if (it != g_cache.end() && unchanged(it->second, text)) {
            std::lock_guard<std::mutex> lk2(impl_->mu);
            for (const auto& f : it->second.files)  // hot reload watches them too
                (f.second ? impl_->read : impl_->absent).insert(f.first);
            return it->second.spirv;
        }
    }
    SpirvCacheEntry entry;
    entry.files.emplace_back(canonical, text);
    auto res = impl_->compiler.CompileGlslToSpv(text, kind_of(src.stage), src.file.c_str(), "main",
                                                impl_->options(dir_, src, &entry.files));
    if (res.GetCompilationStatus() != shaderc_compilation_status_success) {
        // shaderc's messages already read "file:line: error: ..."; keep them whole.
        std::string msg = res.GetErrorMessage();
        while (!msg.empty() && msg.back() == '\n') msg.pop_back();
        throw Error("shader " + src.file, "compile failed:\n" + msg);
    }
    entry.spirv.assign(res.cbegin(), res.cend());
    std::lock_guard<std::mutex> lk(g_cache_mu);
    return (g_cache[key] = std::move(entry)).spirv;
}

Program::Stage ShaderCompiler::compile(const ShaderSource& src) const {
    Program::Stage st{src.stage, src.file, compile_spirv(src), {}};
    if (backend_ == ShaderBackend::Glsl) {
        // Validated above; now hand the driver the preprocessed text with includes
        // expanded. glslang's "#line N \"file\"" is not core GLSL: keep line numbers
        // and drop the file names (they are already checked by shaderc).
        const std::string text = read_text(dir_ / src.file, "shader " + src.file);
        auto pre = impl_->compiler.PreprocessGlsl(text, kind_of(src.stage), src.file.c_str(),
                                                  impl_->options(dir_, src));
        if (pre.GetCompilationStatus() != shaderc_compilation_status_success)
            throw Error("shader " + src.file, "preprocess failed:\n" + pre.GetErrorMessage());
        std::string out(pre.cbegin(), pre.cend());
        static const std::regex ext(R"(#extension\s+GL_GOOGLE_\w+\s*:\s*\w+\s*\n)");
        static const std::regex line(R"(#line\s+(\d+)\s+"[^"]*")");
        out = std::regex_replace(out, ext, "\n");
        out = std::regex_replace(out, line, "#line $1");
        st.spirv.clear();
        st.glsl = std::move(out);
    }
    return st;
}

Program ShaderCompiler::build(const std::vector<ShaderSource>& stages) const {
    std::vector<Program::Stage> compiled;
    for (const auto& s : stages) compiled.push_back(compile(s));
    return Program(compiled);
}

std::set<fs::path> ShaderCompiler::files_read() const {
    std::lock_guard<std::mutex> lk(impl_->mu);
    return impl_->read;
}

std::set<fs::path> ShaderCompiler::files_absent() const {
    std::lock_guard<std::mutex> lk(impl_->mu);
    return impl_->absent;
}

}  // namespace panoview::gl
