// panoview eval: the paper's comparison, direct against panoramic, from the simulator's
// ground truth (docs/evaluation.md). Each run is `panoview sim` in-process with a scripted
// head motion; the robot's true head orientation, every spliced frame and every display
// frame are collected, and per display frame:
//   β_off: the angle between where the image at the centre of view is shown and where it
//          belongs (direct: the HMD pose against the robot's true head at capture;
//          panoramic: the frame's stamped pose against that truth);
//   perceived latency: how long ago the operator looked where the shown image looks
//          (direct), or nothing more (panoramic: the image is placed where it belongs),
//          plus the run's motion-to-photon in both; and the age of what is shown.
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <mutex>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "link_options.hpp"
#include "panoview/core/error.hpp"
#include "panoview/core/panorama_geometry.hpp"
#include "paths.hpp"

namespace panoview::app {

namespace {

struct Preset {
    std::string name, description;
    double delay_ms, jitter_ms, loss;
    std::string mechanics;
};

const std::vector<Preset>& all_presets() {
    static const std::vector<Preset> p{
        {"paper", "the paper's conditions: the iCub's stock controller, 100 +- 20 ms each way", 100, 20, 0, "stock"},
        {"lan", "a LAN: 10 +- 1 ms each way, the direct controller", 10, 1, 0, "direct"},
        {"long", "a long-distance link: 300 +- 30 ms each way, the direct controller", 300, 30, 0, "direct"},
        {"wifi", "lossy Wi-Fi: 30 +- 15 ms each way, 3% of datagrams lost, the direct controller", 30, 15, 0.03, "direct"}};
    return p;
}

const Preset& preset(const std::string& name) {
    for (const auto& p : all_presets())
        if (p.name == name) return p;
    throw Error("--preset", "unknown preset '" + name + "' (paper, lan, long, wifi, all)");
}

struct EvalOptions {
    fs::path out = "out/eval";
    std::vector<std::string> presets{"paper"};
    std::vector<std::string> motions{"horizontal", "vertical", "freeform"};
    std::vector<double> periods{8, 4};
    int trials = 2;
    double duration_s = 10;
    double amplitude_deg = 30;
    bool warm_up = true;
    std::string hmd = "dk2-quarter";
    std::string atlas = "2048x1024";
    double fps = 15;
    std::vector<double> stamp_offsets_ms;  ///< beyond the paper: encoder stamp misalignment runs
    /// The simulated neck encoders' jitter, which reaches the stamps (and so beta_off):
    /// assumed values, see docs/evaluation.md.
    double encoder_noise_deg = 0.03;
    double encoder_quantum_deg = 360.0 / 4096;
    bool fill_runs = true;  ///< with the warm-up on: also panoramic runs without it, to time filling
};

// Object distances for beta_off with the eyes' parallax (0 = infinitely far).
constexpr std::array<double, 5> kDepthsM{0.5, 1.0, 3.0, 10.0, 0.0};
std::string depth_name(double d) { return d > 0 ? fmt::format("{:g} m", d) : std::string("far"); }

struct Sample {
    TimeNs t;
    YprDeg ypr;
};

YprDeg sample_at(const std::vector<Sample>& s, TimeNs t) {
    return interpolate_at(s.begin(), s.end(), t, [](const Sample& x) { return x.t; }, [](const Sample& x) { return x.ypr; });
}

double angle_deg(const YprDeg& a, const YprDeg& b) {
    const Mat3 d = rotation_from_ypr(a).transpose() * rotation_from_ypr(b);
    return std::acos(std::clamp((d.trace() - 1) / 2, -1.0, 1.0)) * 180 / M_PI;
}

struct FrameEval {
    double t_s;              ///< from the first evaluated display frame
    YprDeg hmd, shown, truth;
    double beta_yaw, beta_pitch, beta;  ///< deg: shown-vs-truth offset (signed components, total angle)
    double age_ms, perceived_ms;
    double speed_deg_s;  ///< the operator's head speed at this display frame
    /// beta_off of the point on the camera's axis at each of kDepthsM, with the eyes'
    /// parallax: from where the operator's eye is, shown against true direction.
    std::array<double, kDepthsM.size()> beta_depth{};
};

// The angle (deg) between where the point on the capturing eye's optical axis, depth_m
// away (0: infinitely far), is shown and where it belongs, both seen from the operator's
// eye position now. The eyes sit off the neck's rotation centre, so every head rotation
// also moves them: the panorama sphere (radius) is right only for points on it.
double beta_with_parallax(const CameraModel& cam, const YprDeg& truth, const YprDeg& shown, const YprDeg& hmd,
                          bool direct, double radius_m, double depth_m) {
    const Vec3 t = cam.extrinsics.t_head_eye_m;
    const Vec3 axis = rotation_from_ypr(cam.extrinsics.R_head_eye_deg) * Vec3(1, 0, 0);
    const Mat3 Rt = rotation_from_ypr(truth), Rh = rotation_from_ypr(hmd);
    const Vec3 eye_now = Rh * t - t;
    const Vec3 u = Rt * axis;
    const Vec3 belongs = depth_m > 0 ? Vec3(Rt * t - t + depth_m * u - eye_now) : u;
    Vec3 drawn;
    if (direct) {
        drawn = Rh * axis;  // head-locked, straight along the eye's axis
    } else {
        // Spliced from the stamped pose onto the sphere, viewed from the eye now.
        const Mat3 Rs = rotation_from_ypr(shown);
        drawn = radius_m * sphere_direction(Rs * t - t, Rs * axis, radius_m) - eye_now;
    }
    return rad_to_deg(angle_between(drawn, belongs));
}

struct Run {
    std::string preset, mode, motion;
    double period_s;
    int trial;
    double stamp_offset_ms = 0;
    std::vector<FrameEval> frames;
    std::uint64_t uncovered = 0;  ///< panoramic display frames whose centre no frame covered yet
    double mtp_ms = 0;
    bool warm_up = true;
    /// Panoramic: how long the centre of view stayed unseen each time it turned to where
    /// no frame had reached (ms, from the first such display frame to the first covered one).
    std::vector<double> fill_ms;
};

struct Stat {
    double mean = 0, sd = 0, min = 0, max = 0, rms = 0;
    std::size_t n = 0;
};
Stat stat(const std::vector<double>& v) {
    Stat s;
    s.n = v.size();
    if (v.empty()) return s;
    s.min = *std::min_element(v.begin(), v.end());
    s.max = *std::max_element(v.begin(), v.end());
    double sum = 0, sq = 0;
    for (double x : v) {
        sum += x;
        sq += x * x;
    }
    s.mean = sum / double(v.size());
    s.rms = std::sqrt(sq / double(v.size()));
    s.sd = std::sqrt(std::max(0.0, sq / double(v.size()) - s.mean * s.mean));
    return s;
}

Run run_one(const EvalOptions& o, const Preset& p, const std::string& mode, const std::string& motion, double period,
            int trial, const std::array<CameraModel, 2>& cams, double stamp_offset_ms = 0,
            std::optional<bool> warm_up = std::nullopt) {
    Run run{p.name, mode, motion, period, trial, stamp_offset_ms, {}, 0, 0, warm_up.value_or(o.warm_up), {}};
    SimOptions s;
    s.robot.link = {p.delay_ms, p.jitter_ms, p.loss, 0, std::uint64_t(1000 + trial)};
    s.op.link = {p.delay_ms, p.jitter_ms, 0, 0, std::uint64_t(2000 + trial)};
    s.robot.mechanics = p.mechanics;
    s.robot.encoder_offset_ms = stamp_offset_ms;
    s.robot.encoder_noise_deg = o.encoder_noise_deg;
    s.robot.encoder_quantum_deg = o.encoder_quantum_deg;
    s.robot.fps = o.fps;
    s.op.mode = mode;
    s.op.motion = motion;
    s.op.amplitude_deg = o.amplitude_deg;
    s.op.period_s = period;
    s.op.duration_s = o.duration_s + (run.warm_up ? 12 : 0);
    s.op.warm_up = run.warm_up;
    s.op.hmd = o.hmd;
    s.op.atlas_size = o.atlas;
    s.op.status = false;
    s.op.record_every = 0;
    s.op.video.clear();
    s.op.render_dir = o.out / "runs" / fmt::format("{}_{}_{}_{:.0f}s_{}{}{}", p.name, mode, motion, period, trial,
                                                   stamp_offset_ms != 0 ? fmt::format("_offset{:.0f}ms", stamp_offset_ms) : "",
                                                   run.warm_up == o.warm_up ? "" : "_no_warm_up");

    std::mutex mu;
    std::vector<Sample> truth, hmd;
    std::vector<FrameStamp> spliced;
    struct Shown {
        TimeNs t;
        YprDeg hmd;
        std::optional<FrameStamp> frame;  ///< direct mode: the newest left frame
        std::size_t spliced = 0;          ///< panoramic mode: left frames spliced by then
    };
    std::vector<Shown> shown;
    s.robot.on_truth = [&](TimeNs t, const YprDeg& y) {
        std::lock_guard<std::mutex> lk(mu);
        truth.push_back({t, y});
    };
    s.op.on_spliced = [&](const FrameStamp& f) {
        if (f.eye == Eye::Left) spliced.push_back(f);
    };
    const bool direct = mode == "direct";
    const double radius = 3.0;
    s.op.on_frame = [&](const op::DisplayFrame& d) {
        if (d.warm_up) return;
        Shown x{d.display_ns, d.hmd, std::nullopt};
        hmd.push_back({d.display_ns, d.hmd});
        // Only what happened is kept here: this runs on the display loop, so the geometry
        // that finds panoramic mode's frame waits until the run is over.
        if (direct && d.newest_capture_ns[0] >= 0) x.frame = d.newest_stamp[0];
        x.spliced = spliced.size();
        shown.push_back(x);
    };
    s.op.on_finish = [&](const op::LatencyLog& log) {
        const auto it = log.series().find("motion-to-photon");
        run.mtp_ms = it == log.series().end() ? 0 : it->second.summary().p50;
    };
    run_sim(s);

    std::lock_guard<std::mutex> lk(mu);
    if (truth.empty() || shown.empty()) throw Error("eval", "a run produced no data (" + s.op.render_dir.string() + ")");
    if (!direct)
        for (auto& x : shown) {
            // The newest left frame spliced by then that covers the centre of the left eye's view.
            const Vec3 dir = rotation_from_ypr(x.hmd) * Vec3(1, 0, 0);
            const auto& K = cams[0].intrinsics;
            const std::size_t first = x.spliced > 400 ? x.spliced - 400 : 0;
            for (std::size_t i = x.spliced; i-- > first;) {
                const auto px = camera_pixel_for_direction(place_camera(cams[0], spliced[i].head), dir, radius);
                if (px && px->x() >= 0 && px->y() >= 0 && px->x() <= K.width - 1 && px->y() <= K.height - 1) {
                    x.frame = spliced[i];
                    break;
                }
            }
        }
    const TimeNs t0 = shown.front().t;
    std::optional<TimeNs> unseen_since;
    for (const auto& x : shown) {
        if (!x.frame) {
            ++run.uncovered;
            if (!unseen_since) unseen_since = x.t;
            continue;
        }
        if (unseen_since) {
            run.fill_ms.push_back(ns_to_ms(x.t - *unseen_since));  // an episode still open at the end is left out
            unseen_since.reset();
        }
        const TimeNs tc = x.frame->capture_time_ns;
        if (tc < truth.front().t) continue;
        FrameEval f;
        f.t_s = double(x.t - t0) * 1e-9;
        f.hmd = x.hmd;
        f.truth = sample_at(truth, tc);
        // Where the image is shown: head-locked at the HMD pose (direct), or at its stamp.
        f.shown = direct ? x.hmd : x.frame->head;
        f.beta_yaw = std::remainder(f.shown.yaw - f.truth.yaw, 360.0);
        f.beta_pitch = f.shown.pitch - f.truth.pitch;
        f.beta = angle_deg(f.shown, f.truth);
        f.age_ms = ns_to_ms(x.t - tc);
        for (std::size_t k = 0; k < kDepthsM.size(); ++k)
            f.beta_depth[k] = beta_with_parallax(cams[0], f.truth, f.shown, f.hmd, direct, radius, kDepthsM[k]);
        {
            const TimeNs dt = 20'000'000;  // the head's speed over the last 20 ms of the HMD track
            f.speed_deg_s = angle_deg(sample_at(hmd, x.t - dt), x.hmd) / (double(dt) * 1e-9);
        }
        if (direct) {
            // When did the operator last look where this image looks? Search back at 2 ms
            // for the most recent pose within 0.5 deg of it (else the closest in 4 s).
            TimeNs best_t = x.t;
            double best = 1e9;
            for (TimeNs t = x.t; t >= std::max(x.t - 4'000'000'000, hmd.front().t); t -= 2'000'000) {
                const double a = angle_deg(sample_at(hmd, t), f.truth);
                if (a < best) {
                    best = a;
                    best_t = t;
                }
                if (a < 0.5) break;
            }
            f.perceived_ms = ns_to_ms(x.t - best_t) + run.mtp_ms;
        } else {
            f.perceived_ms = run.mtp_ms;
        }
        run.frames.push_back(f);
    }
    return run;
}

void write_run_csv(const fs::path& p, const Run& r) {
    std::ofstream f(p);
    f << "t_s,hmd_yaw,hmd_pitch,shown_yaw,shown_pitch,true_yaw,true_pitch,beta_yaw_deg,beta_pitch_deg,beta_deg,age_ms,"
         "perceived_ms,speed_deg_s";
    for (double d : kDepthsM) f << ",beta_" << (d > 0 ? fmt::format("{:g}m", d) : std::string("far")) << "_deg";
    f << '\n';
    for (const auto& x : r.frames) {
        f << x.t_s << ',' << x.hmd.yaw << ',' << x.hmd.pitch << ',' << x.shown.yaw << ',' << x.shown.pitch << ','
          << x.truth.yaw << ',' << x.truth.pitch << ',' << x.beta_yaw << ',' << x.beta_pitch << ',' << x.beta << ','
          << x.age_ms << ',' << x.perceived_ms << ',' << x.speed_deg_s;
        for (double b : x.beta_depth) f << ',' << b;
        f << '\n';
    }
}

void plot(const fs::path& dir, const std::string& png, const std::string& title, const std::vector<std::pair<fs::path, std::string>>& series,
          int column, const std::string& ylabel) {
    const fs::path script = dir / (png + ".gp");
    std::ofstream g(script);
    g << "set terminal png size 1000,420 noenhanced\nset output '" << (dir / (png + ".png")).string() << "'\n"
      << "set datafile separator ','\nset title '" << title << "'\nset xlabel 'time (s)'\nset ylabel '" << ylabel
      << "'\nset grid\nset key outside right\nplot ";
    for (std::size_t i = 0; i < series.size(); ++i)
        g << (i ? ", " : "") << "'" << series[i].first.string() << "' using 1:" << column << " skip 1 with lines lw 2 title '"
          << series[i].second << "'";
    g << "\n";
    g.close();
    const std::string cmd = "gnuplot '" + script.string() + "' 2>&1";
    if (std::system(cmd.c_str()) != 0) spdlog::warn("eval: gnuplot failed on {} (is gnuplot-nox installed?)", script.string());
}

void run_eval(const EvalOptions& o) {
    std::vector<Preset> ps;
    for (const auto& n : o.presets)
        if (n == "all") ps = all_presets();
        else ps.push_back(preset(n));
    for (const auto& m : o.motions) op::ScriptedMotion::parse_kind(m);  // a typo fails before an hour of runs
    if (o.trials < 1) throw Error("--trials", "must be at least 1");
    const auto robot_cfg = robot::load_robot_config(asset_dir() / "robots/icub.json");
    fs::create_directories(o.out / "runs");
    const std::size_t total = ps.size() * 2 * o.motions.size() * o.periods.size() * std::size_t(o.trials);
    std::size_t done = 0;
    std::vector<Run> runs;
    const auto level = spdlog::get_level();
    spdlog::set_level(spdlog::level::warn);  // the runs' own logs would bury the progress bar
    for (const auto& p : ps)
        for (const std::string mode : {"direct", "panoramic"})
            for (const auto& motion : o.motions)
                for (double period : o.periods)
                    for (int trial = 0; trial < o.trials; ++trial) {
                        const int w = 30, filled = int(double(done) / double(total) * w);
                        std::fprintf(stderr, "\reval [%s%s] %zu/%zu  %s %s %s %.0fs #%d        ", std::string(filled, '#').c_str(),
                                     std::string(w - filled, '.').c_str(), done, total, p.name.c_str(), mode.c_str(),
                                     motion.c_str(), period, trial + 1);
                        runs.push_back(run_one(o, p, mode, motion, period, trial, robot_cfg.cameras));
                        ++done;
                        const Run& r = runs.back();
                        write_run_csv(o.out / "runs" / fmt::format("{}_{}_{}_{:.0f}s_{}.csv", r.preset, r.mode, r.motion, r.period_s, r.trial), r);
                    }
    // Beyond the paper: panoramic mode with the encoders' stamps off the truth.
    std::vector<Run> offset_runs;
    for (double off : o.stamp_offsets_ms) {
        std::fprintf(stderr, "\reval: stamp offset %+.0f ms (panoramic, %s)%40s", off, o.motions.front().c_str(), "");
        offset_runs.push_back(run_one(o, ps.front(), "panoramic", o.motions.front(), o.periods.front(), 0, robot_cfg.cameras, off));
    }
    // Beyond the paper: how long a newly seen region waits for its first frame. Without the
    // warm-up the runs themselves turn to unseen regions; with it, extra runs without.
    std::vector<Run> fill_runs;
    if (o.warm_up && o.fill_runs)
        for (const auto& motion : o.motions) {
            std::fprintf(stderr, "\reval: filling without the warm-up (panoramic, %s)%40s", motion.c_str(), "");
            fill_runs.push_back(run_one(o, ps.front(), "panoramic", motion, o.periods.front(), 0, robot_cfg.cameras, 0, false));
        }
    std::fprintf(stderr, "\reval [%s] %zu/%zu runs done%40s\n", std::string(30, '#').c_str(), done, total, "");
    spdlog::set_level(level);

    // The report.
    nlohmann::json summary;
    std::ofstream md(o.out / "report.md");
    md << "# panoview eval: direct against panoramic\n\nEvery figure from the simulator's ground truth (docs/evaluation.md). "
       << "Runs: " << total << " (" << o.motions.size() << " motions x " << o.periods.size() << " speeds x " << o.trials
       << " trials per mode and preset), " << o.duration_s << " s each after the warm-up, amplitude " << o.amplitude_deg
       << " deg, HMD profile " << o.hmd << ", atlas " << o.atlas << ", cameras at " << o.fps << " fps.\n\n";
    md << "## Table I: perceived latency (ms)\n\n| preset | mode | mean | SD | min | max | frames |\n|---|---|---|---|---|---|---|\n";
    md << "| paper (filmed HMD) | direct | 702 | 155 | 510 | 1080 | 10 trials |\n| paper (filmed HMD) | panoramic | 55.4 | 27.4 | 5 | 165 | 10 trials |\n";
    for (const auto& p : ps)
        for (const std::string mode : {"direct", "panoramic"}) {
            std::vector<double> v;
            for (const auto& r : runs)
                if (r.preset == p.name && r.mode == mode)
                    for (const auto& f : r.frames) v.push_back(f.perceived_ms);
            const Stat s = stat(v);
            md << fmt::format("| {} | {} | {:.1f} | {:.1f} | {:.1f} | {:.1f} | {} |\n", p.name, mode, s.mean, s.sd, s.min, s.max, s.n);
            summary[p.name][mode]["perceived_ms"] = {{"mean", s.mean}, {"sd", s.sd}, {"min", s.min}, {"max", s.max}, {"n", s.n}};
        }
    md << "\n## Net rotation error β_off (deg)\n\nThe angle between where the image at the centre of view is shown and "
          "where it belongs. The paper: about ±15 in direct mode, about ±2.5 in panoramic mode.\n\n"
          "| preset | motion | mode | RMS | max abs | mean age of what is shown (ms) | frames |\n|---|---|---|---|---|---|---|\n";
    for (const auto& p : ps)
        for (const auto& motion : o.motions)
            for (const std::string mode : {"direct", "panoramic"}) {
                std::vector<double> b, a;
                std::uint64_t uncovered = 0;
                for (const auto& r : runs)
                    if (r.preset == p.name && r.mode == mode && r.motion == motion) {
                        for (const auto& f : r.frames) {
                            b.push_back(f.beta);
                            a.push_back(f.age_ms);
                        }
                        uncovered += r.uncovered;
                    }
                const Stat sb = stat(b), sa = stat(a);
                md << fmt::format("| {} | {} | {} | {:.2f} | {:.2f} | {:.0f} | {}{} |\n", p.name, motion, mode, sb.rms, sb.max,
                                  sa.mean, sb.n, uncovered ? fmt::format(" (+{} with the centre not yet seen)", uncovered) : "");
                summary[p.name][mode]["beta_deg"][motion] = {{"rms", sb.rms}, {"max", sb.max}, {"n", sb.n}};
                summary[p.name][mode]["age_ms"][motion] = sa.mean;
            }
    md << "\n## β_off with the eyes' parallax, by object distance (deg)\n\nThe eyes sit off the neck's rotation centre, "
          "so turning the head also moves them, and the panorama sphere (3 m) is exact only for points on it. For the point "
          "on the capturing eye's axis at each distance: the angle between where it is drawn and where it belongs, both seen "
          "from the operator's eye position at display time (the simulated encoders' noise and quantisation are in the "
          "stamps).\n\n| preset | mode |";
    for (double d : kDepthsM) md << ' ' << depth_name(d) << " RMS / max |";
    md << "\n|---|---|";
    for (std::size_t k = 0; k < kDepthsM.size(); ++k) md << "---|";
    md << "\n";
    for (const auto& p : ps)
        for (const std::string mode : {"direct", "panoramic"}) {
            md << "| " << p.name << " | " << mode << " |";
            for (std::size_t k = 0; k < kDepthsM.size(); ++k) {
                std::vector<double> b;
                for (const auto& r : runs)
                    if (r.preset == p.name && r.mode == mode)
                        for (const auto& f : r.frames) b.push_back(f.beta_depth[k]);
                const Stat sb = stat(b);
                md << fmt::format(" {:.2f} / {:.2f} |", sb.rms, sb.max);
                summary[p.name][mode]["beta_parallax"][depth_name(kDepthsM[k])] = {{"rms", sb.rms}, {"max", sb.max}, {"n", sb.n}};
            }
            md << "\n";
        }
    {
        std::vector<const Run*> src;
        for (const auto& r : fill_runs) src.push_back(&r);
        if (src.empty())
            for (const auto& r : runs)
                if (r.mode == "panoramic") src.push_back(&r);
        md << "\n## Filling newly seen regions (panoramic)\n\nEach time the centre of view turned to where no frame had "
              "reached yet: how long until a frame covered it (ms, display time; "
           << (fill_runs.empty() ? "the runs above" : "runs without the warm-up sweep") << ", " << ps.front().name
           << " preset).\n\n| motion | episodes | mean | max | unseen display frames |\n|---|---|---|---|---|\n";
        for (const auto& motion : o.motions) {
            std::vector<double> v;
            std::uint64_t unseen = 0;
            for (const Run* r : src)
                if (r->motion == motion && (fill_runs.empty() ? r->preset == ps.front().name : true)) {
                    v.insert(v.end(), r->fill_ms.begin(), r->fill_ms.end());
                    unseen += r->uncovered;
                }
            const Stat sf = stat(v);
            md << fmt::format("| {} | {} | {:.0f} | {:.0f} | {} |\n", motion, sf.n, sf.mean, sf.max, unseen);
            summary["fill_ms"][motion] = {{"n", sf.n}, {"mean", sf.mean}, {"max", sf.max}, {"unseen_frames", unseen}};
        }
    }
    // Panoramic over direct, the regression test's figures (and a reader's first question).
    for (const auto& p : ps) {
        auto ratio = [&](const nlohmann::json& a, const nlohmann::json& b) {
            const double d = b.get<double>();
            return d > 0 ? a.get<double>() / d : 0.0;
        };
        for (const auto& motion : o.motions)
            summary[p.name]["panoramic_over_direct"]["beta_rms"][motion] =
                ratio(summary[p.name]["panoramic"]["beta_deg"][motion]["rms"], summary[p.name]["direct"]["beta_deg"][motion]["rms"]);
        summary[p.name]["panoramic_over_direct"]["perceived_mean"] =
            ratio(summary[p.name]["panoramic"]["perceived_ms"]["mean"], summary[p.name]["direct"]["perceived_ms"]["mean"]);
    }
    md << "\n## β_off against head speed (all motions)\n\n| preset | mode | speed (deg/s) | RMS | max | frames |\n|---|---|---|---|---|---|\n";
    const std::vector<std::pair<double, double>> bins{{0, 10}, {10, 20}, {20, 30}, {30, 45}, {45, 1e9}};
    for (const auto& p : ps)
        for (const std::string mode : {"direct", "panoramic"})
            for (const auto& [lo, hi] : bins) {
                std::vector<double> b;
                for (const auto& r : runs)
                    if (r.preset == p.name && r.mode == mode)
                        for (const auto& f : r.frames)
                            if (f.speed_deg_s >= lo && f.speed_deg_s < hi) b.push_back(f.beta);
                if (b.empty()) continue;
                const Stat sb = stat(b);
                const std::string range = hi > 1e8 ? fmt::format("{:.0f}+", lo) : fmt::format("{:.0f}-{:.0f}", lo, hi);
                md << fmt::format("| {} | {} | {} | {:.2f} | {:.2f} | {} |\n", p.name, mode, range, sb.rms, sb.max, sb.n);
                summary[p.name][mode]["beta_by_speed"][range] = {{"rms", sb.rms}, {"max", sb.max}, {"n", sb.n}};
            }
    if (!offset_runs.empty()) {
        md << "\n## Panoramic β_off against encoder stamp misalignment\n\nThe simulated encoders stamp their samples "
              "this far off the truth (camera and encoder clocks disagreeing); frames are then spliced where the head was "
              "not.\n\n| stamp offset (ms) | RMS | max | frames |\n|---|---|---|---|\n";
        for (const auto& r : offset_runs) {
            std::vector<double> b;
            for (const auto& f : r.frames) b.push_back(f.beta);
            const Stat sb = stat(b);
            md << fmt::format("| {:+.0f} | {:.2f} | {:.2f} | {} |\n", r.stamp_offset_ms, sb.rms, sb.max, sb.n);
            summary["stamp_offset"][fmt::format("{:.0f}", r.stamp_offset_ms)] = {{"rms", sb.rms}, {"max", sb.max}, {"n", sb.n}};
        }
    }
    md << "\n## Fig. 5: β_off over time\n\n";
    for (const auto& p : ps)
        for (const auto& motion : o.motions) {
            std::vector<std::pair<fs::path, std::string>> series;
            for (const std::string mode : {"direct", "panoramic"})
                series.push_back({o.out / "runs" / fmt::format("{}_{}_{}_{:.0f}s_0.csv", p.name, mode, motion, o.periods.front()), mode});
            const std::string png = fmt::format("beta_{}_{}", p.name, motion);
            const int column = motion == "vertical" ? 9 : 8;  // the axis the motion moves
            plot(o.out, png, fmt::format("{} motion, {} preset: beta_off ({}), period {:.0f} s", motion, p.name,
                                         motion == "vertical" ? "pitch" : "yaw", o.periods.front()),
                 series, column, "beta_off (deg)");
            md << "![" << png << "](" << png << ".png)\n\n";
        }
    md << "## Configuration\n\n";
    for (const auto& p : ps) md << "- " << p.name << ": " << p.description << "\n";
    md << "\nPer-frame data: `runs/*.csv` (one per run); every run's own display-loop files (frames.csv, eye_frames.csv, "
          "summary.json) in `runs/*/`.\n";
    std::ofstream(o.out / "summary.json") << summary.dump(2) << '\n';
    nlohmann::json cfg{{"presets", o.presets}, {"motions", o.motions}, {"periods_s", o.periods}, {"trials", o.trials},
                       {"duration_s", o.duration_s}, {"amplitude_deg", o.amplitude_deg}, {"warm_up", o.warm_up},
                       {"hmd", o.hmd}, {"atlas", o.atlas}, {"fps", o.fps}, {"stamp_offsets_ms", o.stamp_offsets_ms},
                       {"encoder_noise_deg", o.encoder_noise_deg}, {"encoder_quantum_deg", o.encoder_quantum_deg},
                       {"fill_runs", o.fill_runs}};
    std::ofstream(o.out / "config.json") << cfg.dump(2) << '\n';
    spdlog::info("eval: wrote {} (report.md, summary.json, config.json, plots, runs/)", o.out.string());
}

}  // namespace

void add_eval_command(CLI::App& app) {
    auto o = std::make_shared<EvalOptions>();
    CLI::App* c = app.add_subcommand("eval", "Direct against panoramic in the simulator: latency and rotation error from ground truth");
    c->add_option("--out", o->out, "report directory")->capture_default_str();
    c->add_option("--preset", o->presets, "paper, lan, long, wifi or all (repeatable)")->delimiter(',')->capture_default_str();
    c->add_option("--motion", o->motions, "horizontal, vertical, freeform (repeatable)")->delimiter(',')->capture_default_str();
    c->add_option("--period", o->periods, "motion periods in seconds: the speeds (repeatable)")->delimiter(',')->capture_default_str();
    c->add_option("--trials", o->trials, "trials per condition (different link seeds)")->capture_default_str();
    c->add_option("--duration", o->duration_s, "seconds per run after the warm-up")->capture_default_str();
    c->add_option("--amplitude", o->amplitude_deg, "motion amplitude (degrees)")->capture_default_str();
    c->add_flag("--warm-up,!--no-warm-up", o->warm_up, "the warm-up sweep first (about 12 s per run)")->capture_default_str();
    c->add_option("--hmd", o->hmd, "HMD profile")->capture_default_str();
    c->add_option("--atlas-size", o->atlas, "panorama atlas per eye")->capture_default_str();
    c->add_option("--fps", o->fps, "the simulated cameras' frame rate")->capture_default_str();
    c->add_option("--stamp-offsets", o->stamp_offsets_ms,
                  "also panoramic runs with the encoders' stamps this many ms off the truth (e.g. 0,20,50)")
        ->delimiter(',');
    c->add_option("--encoder-noise", o->encoder_noise_deg, "simulated encoder noise, SD in degrees")->capture_default_str();
    c->add_option("--encoder-quantum", o->encoder_quantum_deg, "simulated encoder quantisation step, degrees")
        ->capture_default_str();
    c->add_flag("--fill-runs,!--no-fill-runs", o->fill_runs,
                "with the warm-up: also panoramic runs without it, to time how newly seen regions fill")
        ->capture_default_str();
    c->callback([o] { run_eval(*o); });
}

}  // namespace panoview::app
