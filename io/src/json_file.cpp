#include "panoview/io/json_file.hpp"

#include <fstream>

#include "panoview/core/error.hpp"

namespace panoview::io {

nlohmann::json read_json(const std::filesystem::path& file, const std::string& what) {
    const std::string where = what + " " + file.string();
    std::ifstream in(file);
    if (!in) throw Error(where, "cannot open");
    try {
        return nlohmann::json::parse(in);
    } catch (const nlohmann::json::exception& e) {
        throw Error(where, std::string("not valid JSON: ") + e.what());
    }
}

}  // namespace panoview::io
