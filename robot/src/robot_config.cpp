#include <nlohmann/json.hpp>

#include <fstream>

#include "panoview/core/error.hpp"
#include "panoview/io/camera_yaml.hpp"
#include "panoview/io/json_file.hpp"
#include "panoview/robot/source.hpp"

namespace panoview::robot {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {
YprDeg ypr(const json& j) { return {j.at(0).get<double>(), j.at(1).get<double>(), j.at(2).get<double>()}; }
}  // namespace

RobotConfig load_robot_config(const fs::path& file) {
    const std::string where = "robot config " + file.string();
    const json j = io::read_json(file, "robot config");
    RobotConfig c;
    try {
        c.name = j.value("name", c.name);
        const auto& h = j.at("head");
        const auto& lim = h.at("limits_deg");
        auto range = [&](const char* k, double& lo, double& hi) {
            lo = lim.at(k).at(0).get<double>();
            hi = lim.at(k).at(1).get<double>();
        };
        range("yaw", c.guard.limits.yaw_min, c.guard.limits.yaw_max);
        range("pitch", c.guard.limits.pitch_min, c.guard.limits.pitch_max);
        range("roll", c.guard.limits.roll_min, c.guard.limits.roll_max);
        c.guard.margin_deg = h.value("margin_deg", c.guard.margin_deg);
        if (h.contains("max_velocity_deg_s")) c.guard.max_velocity_deg_s = ypr(h["max_velocity_deg_s"]);
        if (h.contains("max_accel_deg_s2")) c.guard.max_accel_deg_s2 = ypr(h["max_accel_deg_s2"]);
        if (h.contains("watchdog")) {
            const auto& w = h["watchdog"];
            c.guard.watchdog_ns = TimeNs(w.value("timeout_ms", 500.0) * 1e6);
            const std::string mode = w.value("mode", "hold");
            if (mode == "hold") c.guard.watchdog = GuardConfig::Watchdog::Hold;
            else if (mode == "return_to_centre") c.guard.watchdog = GuardConfig::Watchdog::ReturnToCentre;
            else throw Error(where, "head.watchdog.mode must be hold or return_to_centre");
            c.guard.return_velocity_deg_s = w.value("return_velocity_deg_s", c.guard.return_velocity_deg_s);
        }
        if (h.contains("mechanics")) {
            const auto& m = h["mechanics"];
            c.mechanics = MechanicsConfig::preset(m.value("preset", "direct"));
            if (m.contains("delay_ms")) c.mechanics.delay_ns = TimeNs(m["delay_ms"].get<double>() * 1e6);
            if (m.contains("slew_deg_s")) c.mechanics.slew_deg_s = ypr(m["slew_deg_s"]);
            if (m.contains("lag_tau_s")) c.mechanics.lag_tau_s = m["lag_tau_s"].get<double>();
        }
        if (h.contains("encoders")) {
            const auto& e = h["encoders"];
            c.encoders.rate_hz = e.value("rate_hz", c.encoders.rate_hz);
            c.encoders.noise_deg = e.value("noise_deg", c.encoders.noise_deg);
            c.encoders.quantum_deg = e.value("quantum_deg", c.encoders.quantum_deg);
            c.encoders.stamp_offset_ns = TimeNs(e.value("stamp_offset_ms", 0.0) * 1e6);
            c.encoders.seed = e.value("seed", c.encoders.seed);
        }
        if (j.contains("warm_up")) {
            c.warm_up_fraction = j["warm_up"].value("corner_fraction", c.warm_up_fraction);
            c.warm_up_dwell_ns = TimeNs(j["warm_up"].value("dwell_ms", 400.0) * 1e6);
            if (!(c.warm_up_fraction > 0 && c.warm_up_fraction <= 1) || c.warm_up_dwell_ns < 0)
                throw Error(where, "warm_up.corner_fraction must be in (0, 1] and dwell_ms >= 0");
        }
        const auto& cams = j.at("cameras");
        c.fps = cams.value("fps", c.fps);
        c.distort = cams.value("distort", c.distort);
        c.cameras[0] = io::load_camera_yaml(file.parent_path() / cams.at("left").get<std::string>());
        c.cameras[1] = io::load_camera_yaml(file.parent_path() / cams.at("right").get<std::string>());
    } catch (const json::exception& e) {
        throw Error(where, std::string("missing or malformed key: ") + e.what());
    }
    c.guard.validate(where);
    c.mechanics.validate(where);
    c.encoders.validate(where);
    if (!(c.fps > 0 && c.fps <= 240)) throw Error(where, "cameras.fps must be in (0, 240]");
    return c;
}

}  // namespace panoview::robot
