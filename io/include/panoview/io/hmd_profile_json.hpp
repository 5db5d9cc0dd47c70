#pragma once
// HMD profiles as JSON data files (assets/hmd/*.json); docs/hmd-profiles.md lists the keys.
#include <filesystem>

#include "panoview/core/hmd_profile.hpp"

namespace panoview::io {

HmdProfile load_hmd_profile(const std::filesystem::path& file);

}  // namespace panoview::io
