#include "panoview/renderer/programs.hpp"

#include "panoview/core/error.hpp"

namespace panoview::renderer {

std::string splice_program_key(bool depth) { return depth ? "splice+DEPTH" : "splice"; }

std::string stereo_program_key(const ProgramVariant& v) {
    std::string k = "stereo";
    if (v.direct) k += "+DIRECT_MODE";
    if (v.chromatic) k += "+CHROMATIC";
    if (v.footprint) k += "+OVERLAY_FOOTPRINT";
    if (v.age_tint && !v.direct) k += "+OVERLAY_AGE_TINT";
    if (v.lookup == ProgramVariant::Lookup::Coordinates) k += "+INTERPOLATED_LOOKUP";
    if (!v.direct && v.lookup == ProgramVariant::Lookup::Directions) k += "+INTERPOLATED_DIRECTION";
    if (v.unseen && v.lookup != ProgramVariant::Lookup::PerPixel) k += "+UNSEEN_ONLY";
    if (v.direct && v.border && v.lookup == ProgramVariant::Lookup::Coordinates) k += "+DIRECT_BORDER";
    if (!v.direct && v.covered && !v.unseen && v.lookup == ProgramVariant::Lookup::Coordinates) k += "+COVERED";
    if (!v.direct && v.quadratic && v.lookup == ProgramVariant::Lookup::Coordinates) k += "+QUADRATIC_BLOCKS";
    if (!v.direct && v.depth) k += "+DEPTH";
    if (!v.direct && v.depth && v.depth_edge && v.lookup == ProgramVariant::Lookup::Coordinates) k += "+DEPTH_EDGE";
    return k;
}

std::vector<gl::ShaderSource> program_sources(const std::string& key) {
    using gl::ShaderStage;
    if (key == "splice") return {{"splice.comp.glsl", ShaderStage::Compute, {}}};
    if (key == "splice+DEPTH") return {{"splice.comp.glsl", ShaderStage::Compute, {{"DEPTH", "1"}}}};
    if (key == "hud") return {{"fullscreen.vert.glsl", ShaderStage::Vertex, {}}, {"hud.frag.glsl", ShaderStage::Fragment, {}}};
    if (key.rfind("stereo", 0) == 0) {
        std::vector<std::pair<std::string, std::string>> defines;
        for (const char* d : {"DIRECT_MODE", "CHROMATIC", "OVERLAY_FOOTPRINT", "OVERLAY_AGE_TINT", "INTERPOLATED_LOOKUP",
                              "INTERPOLATED_DIRECTION", "UNSEEN_ONLY", "DIRECT_BORDER", "COVERED",
                              "QUADRATIC_BLOCKS", "DEPTH", "DEPTH_EDGE"})
            if (key.find(std::string("+") + d) != std::string::npos) defines.emplace_back(d, "1");
        return {{"lens_grid.vert.glsl", ShaderStage::Vertex, defines}, {"stereo.frag.glsl", ShaderStage::Fragment, defines}};
    }
    throw Error("programs", "unknown program '" + key + "'");
}

std::vector<ProgramVariant> stereo_variants(bool chromatic, const VariantSet& set) {
    using L = ProgramVariant::Lookup;
    std::vector<ProgramVariant> out;
    for (int overlays = 0; overlays < 4; ++overlays) {
        const bool footprint = overlays & 1, age = overlays & 2;
        for (L lookup : {L::PerPixel, L::Coordinates, L::Directions}) {
            if (lookup != L::PerPixel && !set.interpolation) continue;
            // Interpolated cells: linear, and with quadratic blocks those too.
            for (bool quadratic : {false, true}) {
                if (quadratic && (lookup != L::Coordinates || !set.quadratic_blocks)) continue;
                ProgramVariant v{false, chromatic, footprint, age, lookup};
                v.quadratic = quadratic;
                v.depth = set.depth;
                out.push_back(v);
                if (lookup != L::PerPixel && set.unseen_cells) {
                    ProgramVariant unseen = v;
                    unseen.unseen = true;
                    out.push_back(unseen);
                }
                if (lookup == L::Coordinates && set.covered_cells) {
                    ProgramVariant covered = v;
                    covered.covered = true;
                    out.push_back(covered);
                }
                // Depth's edge cells: one variant per view, quadratic where blocks may be.
                if (lookup == L::Coordinates && set.depth && quadratic == set.quadratic_blocks) {
                    ProgramVariant edge = v;
                    edge.depth_edge = true;
                    out.push_back(edge);
                }
            }
        }
        // Direct mode has no age tint or direction cells; its grid's cells inside the newest
        // frame and across its border interpolate camera coordinates.
        if (!age) {
            out.push_back({true, chromatic, footprint, false});
            if (set.direct_grid) {
                out.push_back({true, chromatic, footprint, false, L::Coordinates});
                out.push_back({true, chromatic, footprint, false, L::Coordinates, false, true});
            }
        }
    }
    // Its cells outside the frame: the unseen grid alone (the outline never reaches them).
    if (set.direct_grid) out.push_back({true, chromatic, false, false, L::Coordinates, true});
    return out;
}

std::vector<std::string> all_program_keys() {
    std::vector<std::string> keys{splice_program_key(false), splice_program_key(true), "hud"};
    for (bool depth : {false, true})
        for (bool chromatic : {false, true}) {
            VariantSet set;
            set.depth = depth;
            for (const ProgramVariant& v : stereo_variants(chromatic, set)) {
                // Direct mode's variants have no depth: listed once.
                if (depth && v.direct) continue;
                keys.push_back(stereo_program_key(v));
            }
        }
    return keys;
}

}  // namespace panoview::renderer
