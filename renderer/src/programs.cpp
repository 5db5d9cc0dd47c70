#include "panoview/renderer/programs.hpp"

#include "panoview/core/error.hpp"

namespace panoview::renderer {

std::string splice_program_key() { return "splice"; }

std::string stereo_program_key(const ProgramVariant& v) {
    std::string k = "stereo";
    if (v.direct) k += "+DIRECT_MODE";
    if (v.chromatic) k += "+CHROMATIC";
    if (v.footprint) k += "+OVERLAY_FOOTPRINT";
    if (v.age_tint && !v.direct) k += "+OVERLAY_AGE_TINT";
    if (!v.direct && v.lookup == ProgramVariant::Lookup::Coordinates) k += "+INTERPOLATED_LOOKUP";
    if (!v.direct && v.lookup == ProgramVariant::Lookup::Directions) k += "+INTERPOLATED_DIRECTION";
    if (!v.direct && v.unseen && v.lookup != ProgramVariant::Lookup::PerPixel) k += "+UNSEEN_ONLY";
    return k;
}

std::vector<gl::ShaderSource> program_sources(const std::string& key) {
    using gl::ShaderStage;
    if (key == "splice") return {{"splice.comp.glsl", ShaderStage::Compute, {}}};
    if (key == "hud") return {{"fullscreen.vert.glsl", ShaderStage::Vertex, {}}, {"hud.frag.glsl", ShaderStage::Fragment, {}}};
    if (key.rfind("stereo", 0) == 0) {
        std::vector<std::pair<std::string, std::string>> defines;
        for (const char* d : {"DIRECT_MODE", "CHROMATIC", "OVERLAY_FOOTPRINT", "OVERLAY_AGE_TINT", "INTERPOLATED_LOOKUP",
                              "INTERPOLATED_DIRECTION", "UNSEEN_ONLY"})
            if (key.find(std::string("+") + d) != std::string::npos) defines.emplace_back(d, "1");
        return {{"lens_grid.vert.glsl", ShaderStage::Vertex, defines}, {"stereo.frag.glsl", ShaderStage::Fragment, defines}};
    }
    throw Error("programs", "unknown program '" + key + "'");
}

std::vector<std::string> all_program_keys() {
    std::vector<std::string> keys{splice_program_key(), "hud"};
    using L = ProgramVariant::Lookup;
    for (int bits = 0; bits < 16; ++bits)
        for (L lookup : {L::PerPixel, L::Coordinates, L::Directions}) {
            for (bool unseen : {false, true}) {
                const ProgramVariant v{bool(bits & 1), bool(bits & 2), bool(bits & 4), bool(bits & 8), lookup, unseen};
                // The same program as without:
                if (v.direct && (v.age_tint || lookup != L::PerPixel || unseen)) continue;
                if (unseen && lookup == L::PerPixel) continue;
                keys.push_back(stereo_program_key(v));
            }
        }
    return keys;
}

}  // namespace panoview::renderer
