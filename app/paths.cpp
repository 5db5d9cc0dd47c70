#include "paths.hpp"

#include <cstdlib>
#include <sstream>
#include <string>

#include "panoview/core/error.hpp"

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

AtlasSize parse_atlas_size(const std::string& s) {
    AtlasSize a;
    char x = 0;
    std::istringstream in(s);
    if (!(in >> a.width >> x >> a.height) || x != 'x' || !in.eof() || a.width < 16 || a.height < 8 ||
        a.width > 16384 || a.height > 16384)
        throw Error("--atlas-size", "'" + s + "' is not WIDTHxHEIGHT (16x8 .. 16384x16384)");
    return a;
}

}  // namespace panoview::app
