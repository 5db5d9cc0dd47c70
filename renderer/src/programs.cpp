#include "panoview/renderer/programs.hpp"

#include "panoview/core/error.hpp"

namespace panoview::renderer {

std::string splice_program_key() { return "splice"; }

std::string stereo_program_key(const ProgramVariant& v) {
    std::string k = "stereo";
    if (v.direct) k += "+DIRECT_MODE";
    if (v.chromatic) k += "+CHROMATIC";
    return k;
}

std::vector<gl::ShaderSource> program_sources(const std::string& key) {
    using gl::ShaderStage;
    if (key == "splice") return {{"splice.comp.glsl", ShaderStage::Compute, {}}};
    if (key.rfind("stereo", 0) == 0) {
        std::vector<std::pair<std::string, std::string>> defines;
        for (const char* d : {"DIRECT_MODE", "CHROMATIC"})
            if (key.find(std::string("+") + d) != std::string::npos) defines.emplace_back(d, "1");
        return {{"stereo.vert.glsl", ShaderStage::Vertex, {}},
                {"stereo.frag.glsl", ShaderStage::Fragment, defines}};
    }
    throw Error("programs", "unknown program '" + key + "'");
}

std::vector<std::string> all_program_keys() {
    std::vector<std::string> keys{splice_program_key()};
    for (bool direct : {false, true})
        for (bool chromatic : {false, true}) keys.push_back(stereo_program_key({direct, chromatic}));
    return keys;
}

}  // namespace panoview::renderer
