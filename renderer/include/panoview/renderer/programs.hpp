#pragma once
// The renderer's shader programs and their #define variants, in one list: used by the
// renderer to build them and by the build-time shader check to compile every variant.
#include <string>
#include <vector>

#include "panoview/gl/shader_compiler.hpp"

namespace panoview::renderer {

struct ProgramVariant {
    bool direct = false;     ///< DIRECT_MODE: newest frame head-locked
    bool chromatic = false;  ///< CHROMATIC: one lookup per colour channel
    bool footprint = false;  ///< OVERLAY_FOOTPRINT
    bool age_tint = false;   ///< OVERLAY_AGE_TINT (no effect in direct mode)
    /// Where the stereo pass's atlas coordinates come from (renderer/cpu/lens_grid.hpp): each
    /// pixel's own ray, INTERPOLATED_LOOKUP (the grid vertices' coordinates) or
    /// INTERPOLATED_DIRECTION (the vertices' directions, mapped per pixel; panoramic mode
    /// only). In direct mode, Coordinates are the newest frame's camera coordinates
    /// (renderer/cpu/direct_lens_grid.hpp).
    enum class Lookup { PerPixel, Coordinates, Directions };
    Lookup lookup = Lookup::PerPixel;
    /// UNSEEN_ONLY: cells that look only at never-filled atlas (renderer/cpu/atlas_coverage.hpp),
    /// or in direct mode outside the newest frame, skip the lookups, which would read
    /// zeros; interpolated lookups only.
    bool unseen = false;
    /// DIRECT_BORDER: direct mode's cells across the newest frame's border (interpolated
    /// camera coordinates, each pixel tested against the border; renderer/cpu/direct_lens_grid.hpp).
    bool border = false;
    /// COVERED: interpolated cells whose lookups all read fully covered atlas skip the
    /// unseen grid's blend, which could not show there.
    bool covered = false;
    /// QUADRATIC_BLOCKS: panoramic interpolated cells, drawn for the lens grid's quadratic
    /// blocks (renderer/cpu/lens_grid.hpp; RendererConfig::lens_grid_quadratic).
    bool quadratic = false;
    /// DEPTH: panoramic lookups move from the proxy sphere to the surface the atlas's
    /// depth names (docs/depth.md; RendererConfig::depth).
    bool depth = false;
    /// DEPTH_EDGE: with DEPTH, interpolated cells over an object's edge (the depth under
    /// them spans more than their vertices can stand in for) look each pixel's depth up;
    /// other interpolated cells take it at their vertices (renderer/cpu/depth_span_map.hpp).
    bool depth_edge = false;
};

/// Which of the renderer's optional cell kinds a variant list includes.
struct VariantSet {
    bool interpolation = true;  ///< the lens grid's interpolated and direction cells
    bool unseen_cells = true;   ///< cells that skip their lookups (UNSEEN_ONLY)
    bool direct_grid = true;    ///< direct mode's grid (INTERPOLATED_LOOKUP, DIRECT_BORDER)
    bool covered_cells = true;  ///< cells that skip the unseen grid's blend (COVERED)
    bool quadratic_blocks = true;  ///< blocks that bend quadratically (QUADRATIC_BLOCKS) beside linear ones
    bool depth = false;            ///< panoramic variants with DEPTH (instead of without)
};

/// The splice program; with `depth`, its DEPTH variant (writes the atlas's depth too).
std::string splice_program_key(bool depth = false);
std::string stereo_program_key(const ProgramVariant& v);
/// Stages of a program by key; throws panoview::Error for an unknown key.
std::vector<gl::ShaderSource> program_sources(const std::string& key);
/// Every distinct stereo variant for a panel with or without chromatic aberration and the
/// cell kinds in `set`.
std::vector<ProgramVariant> stereo_variants(bool chromatic, const VariantSet& set = {});
std::vector<std::string> all_program_keys();

}  // namespace panoview::renderer
