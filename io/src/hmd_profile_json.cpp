#include "panoview/io/hmd_profile_json.hpp"

#include <nlohmann/json.hpp>

#include <fstream>

#include "panoview/core/error.hpp"
#include "panoview/io/json_file.hpp"

namespace panoview::io {

namespace fs = std::filesystem;
using nlohmann::json;

HmdProfile load_hmd_profile(const fs::path& file) {
    const std::string where = "hmd profile " + file.string();
    const json j = read_json(file, "hmd profile");
    HmdProfile h;
    try {
        h.name = j.at("name").get<std::string>();
        h.source = j.value("source", "");
        h.eye_width_px = j.at("eye_resolution").at(0).get<int>();
        h.eye_height_px = j.at("eye_resolution").at(1).get<int>();
        h.refresh_hz = j.at("refresh_hz").get<double>();
        const double panel_w = j.at("screen_size_m").at(0).get<double>();
        const double panel_h = j.at("screen_size_m").at(1).get<double>();
        h.viewport_width_m = panel_w / 2;
        h.viewport_height_m = panel_h;
        h.eye_to_screen_m = j.at("eye_to_screen_m").get<double>();
        const double sep = j.at("lens_separation_m").get<double>();
        // Lens height measured from the panel's bottom edge, as OpenHMD reports it.
        const double vpos = j.value("lens_vertical_position_m", panel_h / 2);
        h.lens[0].centre_m = {h.viewport_width_m - sep / 2, panel_h - vpos};
        h.lens[1].centre_m = {sep / 2, panel_h - vpos};
        // OpenHMD's examples normalise the radius by the larger of the two lens-centre
        // x offsets so that r = 1 at the nasal edge.
        h.warp_scale_m = j.value("warp_scale_m", std::max(h.lens[0].centre_m.x(), h.lens[1].centre_m.x()));
        const auto k = j.at("distortion_k");
        if (k.size() != 4) throw Error(where, "distortion_k needs 4 values");
        for (int i = 0; i < 4; ++i) h.distortion_k[i] = k.at(i).get<double>();
        const auto a = j.value("aberration", json::array({1.0, 1.0, 1.0}));
        if (a.size() != 3) throw Error(where, "aberration needs 3 values (r, g, b)");
        for (int i = 0; i < 3; ++i) h.aberration[i] = a.at(i).get<double>();
        if (j.contains("eye_calibration_deg")) {
            for (int e = 0; e < 2; ++e) {
                const auto& c = j["eye_calibration_deg"].at(e);
                h.eye_calibration[e] = {c.at(0).get<double>(), c.at(1).get<double>(), c.at(2).get<double>()};
            }
        }
    } catch (const json::exception& e) {
        throw Error(where, std::string("missing or malformed key: ") + e.what());
    }
    h.validate(where);
    return h;
}

}  // namespace panoview::io
