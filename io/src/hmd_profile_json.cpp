#include "panoview/io/hmd_profile_json.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <fstream>

#include "panoview/core/error.hpp"
#include "panoview/io/json_file.hpp"

namespace panoview::io {

namespace fs = std::filesystem;
using nlohmann::json;

HmdDescription load_hmd_description(const fs::path& file) {
    const std::string where = "hmd profile " + file.string();
    const json j = read_json(file, "hmd profile");
    HmdDescription d;
    try {
        d.name = j.at("name").get<std::string>();
        d.source = j.value("source", "");
        d.eye_width_px = j.at("eye_resolution").at(0).get<int>();
        d.eye_height_px = j.at("eye_resolution").at(1).get<int>();
        d.refresh_hz = j.at("refresh_hz").get<double>();
        d.screen_width_m = j.at("screen_size_m").at(0).get<double>();
        d.screen_height_m = j.at("screen_size_m").at(1).get<double>();
        d.eye_to_screen_m = j.at("eye_to_screen_m").get<double>();
        d.lens_separation_m = j.at("lens_separation_m").get<double>();
        if (j.contains("lens_vertical_position_m")) d.lens_vertical_position_m = j["lens_vertical_position_m"].get<double>();
        if (j.contains("warp_scale_m")) d.warp_scale_m = j["warp_scale_m"].get<double>();
        const auto& k = j.at("distortion_k");
        if (k.size() != 4) throw Error(where, "distortion_k needs 4 values");
        for (int i = 0; i < 4; ++i) d.distortion_k[i] = k.at(i).get<double>();
        const json a = j.value("aberration", json::array({1.0, 1.0, 1.0}));
        if (a.size() != 3) throw Error(where, "aberration needs 3 values (r, g, b)");
        for (int i = 0; i < 3; ++i) d.aberration[i] = a.at(i).get<double>();
        if (j.contains("eye_calibration_deg")) {
            for (int e = 0; e < 2; ++e) {
                const auto& c = j["eye_calibration_deg"].at(e);
                d.eye_calibration[e] = {c.at(0).get<double>(), c.at(1).get<double>(), c.at(2).get<double>()};
            }
        }
    } catch (const json::exception& e) {
        throw Error(where, std::string("missing or malformed key: ") + e.what());
    }
    return d;
}

HmdProfile load_hmd_profile(const fs::path& file) {
    return make_hmd_profile(load_hmd_description(file), "hmd profile " + file.string());
}

std::string hmd_description_json(const HmdDescription& d) {
    nlohmann::ordered_json j;  // in the order docs/hmd-profiles.md lists the keys
    j["name"] = d.name;
    j["source"] = d.source;
    j["eye_resolution"] = {d.eye_width_px, d.eye_height_px};
    j["refresh_hz"] = d.refresh_hz;
    j["screen_size_m"] = {d.screen_width_m, d.screen_height_m};
    j["lens_separation_m"] = d.lens_separation_m;
    if (d.lens_vertical_position_m) j["lens_vertical_position_m"] = *d.lens_vertical_position_m;
    j["eye_to_screen_m"] = d.eye_to_screen_m;
    if (d.warp_scale_m) j["warp_scale_m"] = *d.warp_scale_m;
    j["distortion_k"] = d.distortion_k;
    j["aberration"] = d.aberration;
    const bool calibrated = std::any_of(d.eye_calibration.begin(), d.eye_calibration.end(), [](const YprDeg& c) {
        return c.yaw != 0 || c.pitch != 0 || c.roll != 0;
    });
    if (calibrated) {
        for (const auto& c : d.eye_calibration) j["eye_calibration_deg"].push_back({c.yaw, c.pitch, c.roll});
    }
    // nlohmann writes doubles so that they read back to the bit: a profile saved and loaded
    // again is the same profile.
    return j.dump(2) + "\n";
}

void save_hmd_description(const fs::path& file, const HmdDescription& d) {
    std::ofstream out(file, std::ios::binary);
    out << hmd_description_json(d);
    if (!out) throw Error("hmd profile " + file.string(), "cannot write");
}

}  // namespace panoview::io
