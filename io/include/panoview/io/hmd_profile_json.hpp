#pragma once
// HMD profiles as JSON data files (assets/hmd/*.json); docs/hmd-profiles.md lists the keys.
#include <filesystem>
#include <string>

#include "panoview/core/hmd_profile.hpp"

namespace panoview::io {

HmdProfile load_hmd_profile(const std::filesystem::path& file);
/// The file's numbers as they stand (load_hmd_profile = make_hmd_profile of these).
HmdDescription load_hmd_description(const std::filesystem::path& file);
/// A description as a profile file (the keys load_hmd_description reads); what a headset
/// reports through OpenHMD is kept this way, in recordings and for editing.
std::string hmd_description_json(const HmdDescription& d);
void save_hmd_description(const std::filesystem::path& file, const HmdDescription& d);

}  // namespace panoview::io
