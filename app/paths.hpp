#pragma once
#include <filesystem>
#include <string>

#include "panoview/core/panorama_geometry.hpp"

namespace panoview::app {

/// Shader directory: $PANOVIEW_SHADER_DIR, else the source tree's shaders/.
std::filesystem::path shader_dir();
/// Asset directory: $PANOVIEW_ASSET_DIR, else the source tree's assets/.
std::filesystem::path asset_dir();
/// An HMD profile by name (assets/hmd/NAME.json) or by path.
std::filesystem::path hmd_profile_path(const std::string& name_or_path);
/// "WIDTHxHEIGHT" (the --atlas-size options); throws panoview::Error naming the text.
AtlasSize parse_atlas_size(const std::string& s);

}  // namespace panoview::app
