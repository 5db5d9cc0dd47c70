#pragma once
// Reading a JSON data file with panoview's error style (nlohmann::json).
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

namespace panoview::io {

/// Parses `file`; errors read "WHAT FILE: cannot open" or "...: not valid JSON: ...".
nlohmann::json read_json(const std::filesystem::path& file, const std::string& what);

}  // namespace panoview::io
