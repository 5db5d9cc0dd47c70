#include "paths.hpp"

#include <cstdlib>
#include <string>

namespace panoview::app {

namespace fs = std::filesystem;

static fs::path env_or(const char* var, const char* fallback) {
    const char* v = std::getenv(var);
    return (v && *v) ? fs::path(v) : fs::path(fallback);
}

fs::path shader_dir() { return env_or("PANOVIEW_SHADER_DIR", PANOVIEW_DEFAULT_SHADER_DIR); }
fs::path asset_dir() { return env_or("PANOVIEW_ASSET_DIR", PANOVIEW_DEFAULT_ASSET_DIR); }

fs::path hmd_profile_path(const std::string& s) {
    const fs::path p(s);
    std::error_code ec;
    if (p.has_extension() || fs::exists(p, ec)) return p;
    return asset_dir() / "hmd" / (s + ".json");
}

}  // namespace panoview::app
