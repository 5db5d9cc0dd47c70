// panoview eval: the paper's comparison, direct against panoramic, from the simulator's
// ground truth (docs/evaluation.md). Each run is `panoview sim` in-process with a scripted
// head motion; the robot's true head orientation, every spliced frame and every display
// frame are collected, and per display frame:
//   β_off: the angle between where the image at the centre of view is shown and where it
//          belongs (direct: the HMD pose against the robot's true head at capture;
//          panoramic: the frame's stamped pose against that truth);
//   perceived latency: how long ago the operator looked where the shown image looks
//          (direct), or nothing more (panoramic: the image is placed where it belongs),
//          plus that display frame's own motion-to-photon (its frames.csv line) in both;
//          and the age of what is shown.
// Step-turn runs also measure latency the paper's way: the displayed pictures are "filmed"
// at 60 fps and the frames between a head turn's onset and the picture changing counted.
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "depth_probe.hpp"
#include "link_options.hpp"
#include "panoview/core/error.hpp"
#include "panoview/core/panorama_geometry.hpp"
#include "panoview/eval/measures.hpp"
#include "panoview/robot/source.hpp"
#include "paths.hpp"
#include "provenance.hpp"

namespace panoview::app {

namespace {

using eval::stat;
using eval::Stat;

struct Preset {
    std::string name, description;
    double delay_ms, jitter_ms, loss;
    std::string mechanics;
};

const std::vector<Preset>& all_presets() {
    static const std::vector<Preset> p{
        {"paper",
         "the paper's stated conditions: direct position control with the slew limiter disabled (its Section IV.D) and "
         "both machines on one local network (Section III), taken as 1 +- 0.3 ms each way",
         1, 0.3, 0, "direct"},
        {"stock", "as paper, but the iCub's stock, slew-limited head controller (the paper: up to 500 ms of delay)", 1, 0.3,
         0, "stock"},
        {"remote", "a wide-area link: 100 +- 20 ms each way, the direct controller", 100, 20, 0, "direct"},
        {"lan", "an office network: 10 +- 1 ms each way, the direct controller", 10, 1, 0, "direct"},
        {"long", "a long-distance link: 300 +- 30 ms each way, the direct controller", 300, 30, 0, "direct"},
        {"wifi", "lossy Wi-Fi: 30 +- 15 ms each way, 3% of datagrams lost, the direct controller", 30, 15, 0.03, "direct"}};
    return p;
}

const Preset& preset(const std::string& name) {
    for (const auto& p : all_presets())
        if (p.name == name) return p;
    throw Error("--preset", "unknown preset '" + name + "' (paper, stock, remote, lan, long, wifi, all)");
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
    bool filmed = true;        ///< step-turn runs measured by filming the output (the paper's method)
    double step_period_s = 6;  ///< a turn every half period; the holds let the robot settle
    double fill_step_deg = 40; ///< the fill runs' step turns: beyond the cameras' half field
    bool predict_runs = true;  ///< beyond the paper: panoramic runs rendered for the predicted photon time
};

/// The command that gives these options, every one spelled out: the report's "regenerate
/// with" line (defaults change; a spelled-out command does not).
std::string command_line(const EvalOptions& o) {
    auto list = [](const auto& v) {
        std::string s;
        for (const auto& x : v) s += (s.empty() ? "" : ",") + fmt::format("{}", x);
        return s;
    };
    std::string c = fmt::format(
        "panoview eval --preset {} --motion {} --period {} --trials {} --duration {} --amplitude {} --hmd {} "
        "--atlas-size {} --fps {} --encoder-noise {} --encoder-quantum {:.6g} --step-period {} --fill-step {}",
        list(o.presets), list(o.motions), list(o.periods), o.trials, o.duration_s, o.amplitude_deg, o.hmd, o.atlas, o.fps,
        o.encoder_noise_deg, o.encoder_quantum_deg, o.step_period_s, o.fill_step_deg);
    if (!o.stamp_offsets_ms.empty()) c += " --stamp-offsets " + list(o.stamp_offsets_ms);
    c += o.warm_up ? "" : " --no-warm-up";
    c += o.fill_runs ? "" : " --no-fill-runs";
    c += o.filmed ? "" : " --no-filmed";
    c += o.predict_runs ? "" : " --no-predict-runs";
    return c + " --out " + o.out.string();
}

// One run's conditions.
struct RunSpec {
    const Preset* preset = nullptr;
    std::string mode, motion;
    double period_s = 8;
    int trial = 0;
    double amplitude_deg = 30;
    double stamp_offset_ms = 0;
    bool warm_up = true;
    std::string tag;  ///< appended to the run's name
    bool predict = false;  ///< render for the predicted photon time (the paper's method: not)
};

// Object distances for beta_off with the eyes' parallax (0 = infinitely far).
constexpr std::array<double, 6> kDepthsM{0.3, 0.5, 1.0, 3.0, 10.0, 0.0};
// Panoramic mode's rows beyond the sphere seen from a still head (docs/depth.md): the
// sphere with the head swaying (eval::head_sway_m), and the depth-aware panorama with
// each source, still and swaying.
constexpr std::array<const char*, 5> kDepthRows{"sphere, head swaying", "depth true", "depth true, head swaying",
                                                "depth stereo", "depth stereo, head swaying"};
constexpr std::array<const char*, 5> kDepthRowKeys{"sphere_sway", "true", "true_sway", "stereo", "stereo_sway"};
std::string depth_name(double d) { return d > 0 ? fmt::format("{:g} m", d) : std::string("far"); }

struct FrameEval {
    double t_s;              ///< from the first evaluated display frame
    YprDeg hmd, shown, truth;
    double beta_yaw, beta_pitch, beta;  ///< deg: shown-vs-truth offset (signed components, total angle)
    double age_ms, perceived_ms;
    double mtp_ms = 0;  ///< this display frame's own pose-sample-to-photon time
    double speed_deg_s;  ///< the operator's head speed at this display frame
    /// beta_off of the point on the camera's axis at each of kDepthsM, with the eyes'
    /// parallax: from where the operator's eye is, shown against true direction.
    std::array<double, kDepthsM.size()> beta_depth{};
    /// Panoramic: the same for kDepthRows (unset in direct mode).
    std::array<std::array<double, kDepthsM.size()>, kDepthRows.size()> beta_depth_rows{};
};

struct Run {
    std::string preset, mode, motion;
    double period_s;
    int trial;
    double stamp_offset_ms = 0;
    std::vector<FrameEval> frames;
    std::uint64_t uncovered = 0;  ///< panoramic display frames whose centre no frame covered yet
    std::uint64_t no_photon_time = 0;  ///< display frames left out: their present time never completed
    double mtp_ms = 0;
    Series::Summary photon_error_deg;  ///< panoramic: the view rendered against the head when seen
    double predicted_ms = 0;           ///< p50 of the horizon used (prediction runs)
    bool warm_up = true;
    /// Panoramic: how long the centre of view stayed unseen each time it turned to where
    /// no frame had reached (ms, from the first such display frame to the first covered one).
    std::vector<double> fill_ms;
    /// Step runs: each turn's latency by the paper's method (ms, whole 60 fps film frames).
    std::vector<double> filmed_ms;
    std::size_t filmed_discarded = 0;  ///< onsets whose picture had not settled before
    /// Coverage of the reachable field by the left eye's spliced frames, per display frame.
    std::vector<std::pair<double, double>> coverage;  ///< (t_s, fraction)
    std::string name;
};

// index -> motion_to_photon_ms of every display frame in a display loop's frames.csv
// (operator/latency.hpp writes it); frames whose present never completed are absent.
std::map<std::uint64_t, double> read_motion_to_photon(const fs::path& csv) {
    std::ifstream in(csv);
    if (!in) throw Error("eval", "cannot read " + csv.string());
    auto fields = [](const std::string& line) {
        std::vector<std::string> v;
        for (std::size_t a = 0, b; a <= line.size(); a = b + 1) {
            b = line.find(',', a);
            if (b == std::string::npos) b = line.size();
            v.push_back(line.substr(a, b - a));
        }
        return v;
    };
    std::string line;
    std::getline(in, line);
    const std::vector<std::string> names = fields(line);
    auto col = [&](const char* name) {
        const auto it = std::find(names.begin(), names.end(), name);
        if (it == names.end()) throw Error("eval", csv.string() + ": no column " + name);
        return std::size_t(it - names.begin());
    };
    const std::size_t ci = col("index"), cp = col("pose_ns"), cr = col("presented_ns"), cm = col("motion_to_photon_ms");
    std::map<std::uint64_t, double> out;
    while (std::getline(in, line)) {
        const std::vector<std::string> v = fields(line);
        if (v.size() < names.size()) continue;
        try {
            if (std::stoll(v[cp]) < 0 || std::stoll(v[cr]) < 0) continue;
            out[std::stoull(v[ci])] = std::stod(v[cm]);
        } catch (const std::exception&) {
            throw Error("eval", csv.string() + ": unreadable line '" + line + "'");
        }
    }
    return out;
}

Run run_one(const EvalOptions& o, const RunSpec& spec, const robot::RobotConfig& robot_cfg,
            const std::vector<RangeProbe>& probes, std::stop_token stop) {
    const Preset& p = *spec.preset;
    const std::string& mode = spec.mode;
    const std::array<CameraModel, 2>& cams = robot_cfg.cameras;
    Run run;
    run.preset = p.name;
    run.mode = mode;
    run.motion = spec.motion;
    run.period_s = spec.period_s;
    run.trial = spec.trial;
    run.stamp_offset_ms = spec.stamp_offset_ms;
    run.warm_up = spec.warm_up;
    run.name = fmt::format("{}_{}_{}_{:.0f}s_{}{}", p.name, mode, spec.motion, spec.period_s, spec.trial, spec.tag);
    SimOptions s;
    s.robot.link = {p.delay_ms, p.jitter_ms, p.loss, 0, std::uint64_t(1000 + spec.trial)};
    s.op.link = {p.delay_ms, p.jitter_ms, 0, 0, std::uint64_t(2000 + spec.trial)};
    s.robot.mechanics = p.mechanics;
    s.robot.encoder_offset_ms = spec.stamp_offset_ms;
    s.robot.encoder_noise_deg = o.encoder_noise_deg;
    s.robot.encoder_quantum_deg = o.encoder_quantum_deg;
    s.robot.fps = o.fps;
    s.op.mode = mode;
    s.op.motion = spec.motion;
    s.op.amplitude_deg = spec.amplitude_deg;
    s.op.period_s = spec.period_s;
    s.op.duration_s = o.duration_s + (run.warm_up ? 12 : 0);
    s.op.warm_up = run.warm_up;
    s.op.hmd = o.hmd;
    s.op.atlas_size = o.atlas;
    // The paper's method, as it measured it: the view rendered at the pose as sampled (its
    // direct mode shows images at the HMD pose, its panoramic mode's figures leave the
    // display loop's own lag to the motion-to-photon time). Prediction runs are apart.
    s.op.predict = spec.predict ? "auto" : "off";
    s.op.status = false;
    s.op.record_every = 0;
    s.op.video.clear();
    s.op.render_dir = o.out / "runs" / run.name;

    std::mutex mu;
    eval::Track truth, hmd;
    std::vector<FrameStamp> spliced;
    struct Shown {
        TimeNs t;
        YprDeg hmd;   ///< the head as sampled
        YprDeg view;  ///< the view rendered (predicted, in prediction runs): where its centre looks
        std::optional<FrameStamp> frame;  ///< direct mode: the newest left frame
        std::size_t spliced = 0;          ///< panoramic mode: left frames spliced by then
        std::uint64_t index = 0;          ///< the display loop's, for its frames.csv line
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
    // Filming (step runs): every displayed picture, reduced on the display thread.
    std::vector<TimeNs> display_ns;  ///< by display-loop index
    std::vector<std::pair<std::uint64_t, eval::Signature>> pictures;
    if (o.filmed && spec.motion == "step") {
        s.op.view_every = 1;
        s.op.on_view = [&](std::uint64_t n, const Image& img) { pictures.emplace_back(n, eval::signature(img)); };
    }
    s.op.on_frame = [&](const op::DisplayFrame& d) {
        display_ns.push_back(d.display_ns);
        if (d.warm_up) return;
        Shown x{d.display_ns, d.sampled, d.hmd, std::nullopt, 0, d.index};
        hmd.push_back({d.display_ns, d.sampled});
        // Only what happened is kept here: this runs on the display loop, so the geometry
        // that finds panoramic mode's frame waits until the run is over.
        if (direct && d.newest_capture_ns[0] >= 0) x.frame = d.newest_stamp[0];
        x.spliced = spliced.size();
        shown.push_back(x);
    };
    s.op.on_finish = [&](const op::LatencyLog& log) {
        const auto it = log.series().find("motion-to-photon");
        run.mtp_ms = it == log.series().end() ? 0 : it->second.summary().p50;
        if (const auto e = log.angles().find("view error at photon"); e != log.angles().end())
            run.photon_error_deg = e->second.summary();
        if (const auto h = log.series().find("prediction"); h != log.series().end()) run.predicted_ms = h->second.summary().p50;
    };
    if (stop.stop_requested()) throw Error("eval", "interrupted");
    run_sim(s, stop);

    std::lock_guard<std::mutex> lk(mu);
    if (truth.empty() || shown.empty()) throw Error("eval", "a run produced no data (" + s.op.render_dir.string() + ")");
    // Each display frame's own pose-sample-to-photon time, from the display loop's
    // frames.csv (docs/latency.md): not the run's median copied onto every frame.
    const std::map<std::uint64_t, double> photon_ms = read_motion_to_photon(s.op.render_dir / "frames.csv");
    if (!direct)
        for (auto& x : shown) {
            // The newest left frame spliced by then that covers the centre of the left eye's view.
            const Vec3 dir = rotation_from_ypr(x.view) * Vec3(1, 0, 0);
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
    if (!pictures.empty()) {
        std::vector<eval::View> views;
        for (const auto& [n, sig] : pictures)
            if (n < display_ns.size() && display_ns[n] >= t0) views.push_back({display_ns[n], sig});
        std::sort(views.begin(), views.end(), [](const eval::View& a, const eval::View& b) { return a.t < b.t; });
        std::vector<YprDeg> hmd_at;
        for (TimeNs t = t0; t <= hmd.back().t; t += eval::kFilmFrameNs) hmd_at.push_back(eval::sample_at(hmd, t));
        const auto filmed = eval::film(views, hmd_at, t0);
        run.filmed_ms = filmed.latency_ms;
        run.filmed_discarded = filmed.discarded;
    }
    {
        robot::CoverageTracker cover(cams[0], robot_cfg.guard.limits, 1.0);
        std::size_t added = 0;
        for (const auto& x : shown) {
            for (; added < x.spliced && added < spliced.size(); ++added) cover.add(spliced[added].head);
            run.coverage.emplace_back(double(x.t - t0) * 1e-9, cover.fraction());
        }
    }
    {
        std::vector<std::pair<TimeNs, bool>> covered;
        for (const auto& x : shown) covered.emplace_back(x.t, x.frame.has_value());
        run.fill_ms = eval::fill_episodes_ms(covered);
    }
    std::size_t evaluated = 0;  // panoramic frames evaluated: picks each one's stereo range
    for (const auto& x : shown) {
        if (!x.frame) {
            ++run.uncovered;
            continue;
        }
        const TimeNs tc = x.frame->capture_time_ns;
        if (tc < truth.front().t) continue;
        const auto photon = photon_ms.find(x.index);
        if (photon == photon_ms.end()) {
            ++run.no_photon_time;  // its GPU times never completed: no motion-to-photon to add
            continue;
        }
        FrameEval f;
        f.mtp_ms = photon->second;
        f.t_s = double(x.t - t0) * 1e-9;
        f.hmd = x.hmd;
        f.truth = eval::sample_at(truth, tc);
        // Where the image is shown: head-locked at the HMD pose (direct), or at its stamp.
        f.shown = direct ? x.hmd : x.frame->head;
        const eval::BetaOff b = eval::beta_off(f.shown, f.truth);
        f.beta_yaw = b.yaw;
        f.beta_pitch = b.pitch;
        f.beta = b.angle;
        f.age_ms = ns_to_ms(x.t - tc);
        for (std::size_t k = 0; k < kDepthsM.size(); ++k)
            f.beta_depth[k] = eval::beta_with_parallax(cams[0], f.truth, f.shown, f.hmd, direct, radius, kDepthsM[k]);
        if (!direct) {
            // Each frame takes one of the stereo matcher's measured ranges in turn (its
            // noise, not only its median); a distance it could not match is the sphere.
            const Vec3 sway = eval::head_sway_m(f.t_s);
            for (std::size_t k = 0; k < kDepthsM.size(); ++k) {
                const double d = kDepthsM[k];
                const RangeProbe& pr = probes[k];
                const double est_true = pr.truth_m;
                const double est_stereo = pr.stereo_m.empty() ? 0.0 : pr.stereo_m[evaluated % pr.stereo_m.size()];
                auto& rows = f.beta_depth_rows;
                rows[0][k] = eval::beta_with_parallax(cams[0], f.truth, f.shown, f.hmd, false, radius, d, sway);
                rows[1][k] = eval::beta_with_depth(cams[0], f.truth, f.shown, f.hmd, radius, d, est_true);
                rows[2][k] = eval::beta_with_depth(cams[0], f.truth, f.shown, f.hmd, radius, d, est_true, sway);
                rows[3][k] = eval::beta_with_depth(cams[0], f.truth, f.shown, f.hmd, radius, d, est_stereo);
                rows[4][k] = eval::beta_with_depth(cams[0], f.truth, f.shown, f.hmd, radius, d, est_stereo, sway);
            }
            ++evaluated;
        }
        {
            const TimeNs dt = 20'000'000;  // the head's speed over the last 20 ms of the HMD track
            f.speed_deg_s = rotation_angle_deg(eval::sample_at(hmd, x.t - dt), x.hmd) / (double(dt) * 1e-9);
        }
        if (direct) {
            // When did the operator last look where this image looks? (the most recent pose
            // within 0.5 deg of it, searched back at 2 ms; else the closest in 4 s)
            f.perceived_ms = ns_to_ms(eval::look_back_ns(hmd, x.t, f.truth)) + f.mtp_ms;
        } else {
            f.perceived_ms = f.mtp_ms;
        }
        run.frames.push_back(f);
    }
    return run;
}

void write_run_csv(const fs::path& p, const Run& r) {
    std::ofstream f(p);
    f << "t_s,hmd_yaw,hmd_pitch,shown_yaw,shown_pitch,true_yaw,true_pitch,beta_yaw_deg,beta_pitch_deg,beta_deg,age_ms,"
         "perceived_ms,speed_deg_s,mtp_ms";
    for (double d : kDepthsM) f << ",beta_" << (d > 0 ? fmt::format("{:g}m", d) : std::string("far")) << "_deg";
    f << '\n';
    for (const auto& x : r.frames) {
        f << x.t_s << ',' << x.hmd.yaw << ',' << x.hmd.pitch << ',' << x.shown.yaw << ',' << x.shown.pitch << ','
          << x.truth.yaw << ',' << x.truth.pitch << ',' << x.beta_yaw << ',' << x.beta_pitch << ',' << x.beta << ','
          << x.age_ms << ',' << x.perceived_ms << ',' << x.speed_deg_s << ',' << x.mtp_ms;
        for (double b : x.beta_depth) f << ',' << b;
        f << '\n';
    }
}

void plot(const fs::path& dir, const std::string& png, const std::string& title, const std::vector<std::pair<fs::path, std::string>>& series,
          int column, const std::string& ylabel) {
    const fs::path script = dir / (png + ".gp");
    std::ofstream g(script);
    auto quoted = [](std::string t) {  // gnuplot's single-quoted strings double a quote
        for (std::size_t i = t.find('\''); i != std::string::npos; i = t.find('\'', i + 2)) t.insert(i, 1, '\'');
        return t;
    };
    g << "set terminal png size 1000,420 noenhanced\nset output '" << (dir / (png + ".png")).string() << "'\n"
      << "set datafile separator ','\nset title '" << quoted(title) << "'\nset xlabel 'time (s)'\nset ylabel '" << ylabel
      << "'\nset grid\nset key outside right\nplot ";
    for (std::size_t i = 0; i < series.size(); ++i)
        g << (i ? ", " : "") << "'" << series[i].first.string() << "' using 1:" << column << " skip 1 with lines lw 2 title '"
          << series[i].second << "'";
    g << "\n";
    g.close();
    const std::string cmd = "gnuplot '" + script.string() + "' 2>&1";
    if (std::system(cmd.c_str()) != 0) spdlog::warn("eval: gnuplot failed on {} (is gnuplot-nox installed?)", script.string());
}

void run_eval(const EvalOptions& o, std::stop_token stop) {
    std::vector<Preset> ps;
    for (const auto& n : o.presets)
        if (n == "all") ps = all_presets();
        else ps.push_back(preset(n));
    for (const auto& m : o.motions) op::ScriptedMotion::parse_kind(m);  // a typo fails before an hour of runs
    if (o.trials < 1) throw Error("--trials", "must be at least 1");
    const auto robot_cfg = robot::load_robot_config(asset_dir() / "robots/icub.json");
    fs::create_directories(o.out / "runs");
    // Before the runs: the report names what its numbers were measured with.
    const Provenance prov = read_provenance();
    // The depth sources, measured at the parallax table's distances (docs/depth.md).
    const std::vector<RangeProbe> probes =
        probe_ranges(robot_cfg.cameras, std::vector<double>(kDepthsM.begin(), kDepthsM.end()));
    // Every run, planned first so the progress bar knows the whole.
    struct Planned {
        RunSpec spec;
        std::vector<Run>* into;
    };
    std::vector<Run> runs, filmed_runs, offset_runs, fill_runs, predict_runs;
    std::vector<Planned> plan;
    for (const auto& p : ps)
        for (const std::string mode : {"direct", "panoramic"}) {
            for (const auto& motion : o.motions)
                for (double period : o.periods)
                    for (int trial = 0; trial < o.trials; ++trial)
                        plan.push_back({{&p, mode, motion, period, trial, o.amplitude_deg, 0, o.warm_up, ""}, &runs});
            // The paper's own latency method: step turns, the output filmed.
            if (o.filmed)
                for (int trial = 0; trial < o.trials; ++trial)
                    plan.push_back({{&p, mode, "step", o.step_period_s, trial, o.amplitude_deg, 0, o.warm_up, ""}, &filmed_runs});
        }
    const std::size_t total = plan.size() - (o.filmed ? ps.size() * 2 * std::size_t(o.trials) : 0);
    // Beyond the paper: panoramic mode with the encoders' stamps off the truth.
    for (double off : o.stamp_offsets_ms)
        plan.push_back({{&ps.front(), "panoramic", o.motions.front(), o.periods.front(), 0, o.amplitude_deg, off, o.warm_up,
                         fmt::format("_offset{:.0f}ms", off)},
                        &offset_runs});
    // Beyond the paper: panoramic mode rendered for the predicted photon time, each motion
    // once, against the same motion's first panoramic run as the paper renders it.
    if (o.predict_runs)
        for (const auto& motion : o.motions)
            plan.push_back({{&ps.front(), "panoramic", motion, o.periods.front(), 0, o.amplitude_deg, 0, o.warm_up,
                             "_predicted", true},
                            &predict_runs});
    // Beyond the paper: how long a newly seen region waits for its first frame. Without the
    // warm-up the runs themselves turn to unseen regions; with it, extra runs without, and
    // step turns wider than the cameras' half field.
    if (o.warm_up && o.fill_runs) {
        for (const auto& motion : o.motions)
            plan.push_back({{&ps.front(), "panoramic", motion, o.periods.front(), 0, o.amplitude_deg, 0, false, "_no_warm_up"},
                            &fill_runs});
        plan.push_back({{&ps.front(), "panoramic", "step", o.step_period_s, 0, o.fill_step_deg, 0, false, "_no_warm_up"},
                        &fill_runs});
    }
    std::size_t done = 0;
    const auto level = spdlog::get_level();
    spdlog::set_level(spdlog::level::warn);  // the runs' own logs would bury the progress bar
    for (const auto& [spec, into] : plan) {
        const int w = 30, filled = int(double(done) / double(plan.size()) * w);
        std::fprintf(stderr, "\reval [%s%s] %zu/%zu  %s %s %s %.0fs #%d%s        ", std::string(filled, '#').c_str(),
                     std::string(w - filled, '.').c_str(), done, plan.size(), spec.preset->name.c_str(), spec.mode.c_str(),
                     spec.motion.c_str(), spec.period_s, spec.trial + 1, spec.tag.c_str());
        into->push_back(run_one(o, spec, robot_cfg, probes, stop));
        ++done;
        const Run& r = into->back();
        write_run_csv(o.out / "runs" / (r.name + ".csv"), r);
        std::ofstream cov(o.out / "runs" / (r.name + "_coverage.csv"));
        cov << "t_s,reachable_covered_pct\n";
        for (const auto& [t, f] : r.coverage) cov << t << ',' << 100 * f << '\n';
    }
    std::fprintf(stderr, "\reval [%s] %zu/%zu runs done%60s\n", std::string(30, '#').c_str(), done, plan.size(), "");
    spdlog::set_level(level);

    // The report.
    nlohmann::json summary;
    std::ofstream md(o.out / "report.md");
    md << "# panoview eval: direct against panoramic\n\nEvery figure from the simulator's ground truth (docs/evaluation.md). "
       << "Runs: " << total << " (" << o.motions.size() << " motions x " << o.periods.size() << " speeds x " << o.trials
       << " trials per mode and preset), " << o.duration_s << " s each after the warm-up, amplitude " << o.amplitude_deg
       << " deg, HMD profile " << o.hmd << ", atlas " << o.atlas << ", cameras at " << o.fps << " fps.\n\n";
    md << "## Measured with\n\n" << provenance_markdown(prov) << "\nRegenerate with `" << command_line(o)
       << "` (or `scripts/eval-report.sh`, which also updates docs/evaluation.md).\n\n";
    summary["provenance"] = provenance_json(prov);
    summary["command"] = command_line(o);
    md << "## Table I: perceived latency (ms)\n\n| preset | mode | mean | SD | min | max | frames |\n|---|---|---|---|---|---|---|\n";
    md << "| paper (filmed HMD) | direct | 702 | 155 | 510 | 1080 | 10 trials |\n| paper (filmed HMD) | panoramic | 55.4 | 27.4 | 5 | 165 | 10 trials |\n";
    for (const auto& p : ps)
        for (const std::string mode : {"direct", "panoramic"}) {
            std::vector<double> v;
            std::uint64_t left_out = 0;
            for (const auto& r : runs)
                if (r.preset == p.name && r.mode == mode) {
                    for (const auto& f : r.frames) v.push_back(f.perceived_ms);
                    left_out += r.no_photon_time;
                }
            const Stat s = stat(v);
            md << fmt::format("| {} | {} | {:.1f} | {:.1f} | {:.1f} | {:.1f} | {}{} |\n", p.name, mode, s.mean, s.sd, s.min, s.max,
                              s.n, left_out ? fmt::format(" (+{} without a present time)", left_out) : "");
            summary[p.name][mode]["perceived_ms"] = {{"mean", s.mean}, {"sd", s.sd}, {"min", s.min}, {"max", s.max},
                                                     {"n", s.n}, {"left_out", left_out}};
        }
    for (const auto& p : ps)
        if (p.name == "paper" && summary["paper"]["direct"]["perceived_ms"]["n"].get<std::size_t>() > 0) {
            const double ours = summary["paper"]["direct"]["perceived_ms"]["mean"].get<double>();
            md << fmt::format(
                "\nDirect mode under the paper's stated conditions: {:.0f} ms here against the paper's 702 ms ({:+.0f} ms). "
                "Nothing is tuned to match. What the paper's pipeline had that this simulation does not model: the iCub "
                "cameras' driver and YARP's image transport, undistortion and rendering in its own pipeline, the Oculus "
                "SDK's and the DK2's display path (here a headless present), the mechanics of the real neck under its "
                "custom controller (here the simulated direct controller), and its measurement's own camera.\n",
                ours, ours - 702.0);
        }
    if (o.filmed) {
        md << "\n### The same by the paper's method\n\nStep turns of " << o.amplitude_deg << " deg every "
           << o.step_period_s / 2 << " s; the displayed pictures filmed at 60 fps; film frames counted from the turn's "
              "onset (the head 0.5 deg from rest) to the first picture that differs from the one before it by more than "
              "3x its change at rest (and 2 grey levels). Onsets whose picture was still changing a lot (the robot still "
              "settling) are left out.\n\n"
              "| preset | mode | mean | SD | min | max | turns (left out) |\n|---|---|---|---|---|---|---|\n";
        md << "| paper (filmed HMD) | direct | 702 | 155 | 510 | 1080 | 10 trials |\n| paper (filmed HMD) | panoramic | 55.4 | "
              "27.4 | 5 | 165 | 10 trials |\n";
        for (const auto& p : ps)
            for (const std::string mode : {"direct", "panoramic"}) {
                std::vector<double> v;
                std::size_t discarded = 0;
                for (const auto& r : filmed_runs)
                    if (r.preset == p.name && r.mode == mode) {
                        v.insert(v.end(), r.filmed_ms.begin(), r.filmed_ms.end());
                        discarded += r.filmed_discarded;
                    }
                const Stat sf = stat(v);
                md << fmt::format("| {} | {} | {:.1f} | {:.1f} | {:.1f} | {:.1f} | {} ({}) |\n", p.name, mode, sf.mean, sf.sd,
                                  sf.min, sf.max, sf.n, discarded);
                summary[p.name][mode]["filmed_ms"] = {{"mean", sf.mean}, {"sd", sf.sd}, {"min", sf.min},
                                                      {"max", sf.max}, {"n", sf.n}, {"left_out", discarded}};
            }
    }
    md << "\n## Net rotation error β_off (deg)\n\nThe angle between where the image at the centre of view is shown and "
          "where it belongs. The paper: about ±15 in direct mode, about ±2.5 in panoramic mode, which are ranges of the "
          "signed error; beside the RMS of the angle, the signed error along the axis the motion moves (yaw; pitch for the "
          "vertical motion) as its central 95 % (2.5th to 97.5th percentile) and its extremes.\n\n"
          "| preset | motion | mode | RMS | max abs | signed, central 95 % | signed, min / max | mean age of what is shown (ms) "
          "| frames |\n|---|---|---|---|---|---|---|---|---|\n";
    for (const auto& p : ps)
        for (const auto& motion : o.motions)
            for (const std::string mode : {"direct", "panoramic"}) {
                std::vector<double> b, a, signed_err;
                std::uint64_t uncovered = 0;
                const bool pitch_axis = motion == "vertical";
                for (const auto& r : runs)
                    if (r.preset == p.name && r.mode == mode && r.motion == motion) {
                        for (const auto& f : r.frames) {
                            b.push_back(f.beta);
                            a.push_back(f.age_ms);
                            signed_err.push_back(pitch_axis ? f.beta_pitch : f.beta_yaw);
                        }
                        uncovered += r.uncovered;
                    }
                const Stat sb = stat(b), sa = stat(a);
                const eval::SignedRange sr = eval::signed_range(signed_err);
                md << fmt::format("| {} | {} | {} | {:.2f} | {:.2f} | {:+.2f} to {:+.2f} | {:+.2f} / {:+.2f} | {:.0f} | {}{} |\n",
                                  p.name, motion, mode, sb.rms, sb.max, sr.p2_5, sr.p97_5, sr.min, sr.max, sa.mean, sb.n,
                                  uncovered ? fmt::format(" (+{} with the centre not yet seen)", uncovered) : "");
                summary[p.name][mode]["beta_deg"][motion] = {{"rms", sb.rms}, {"max", sb.max}, {"n", sb.n}};
                summary[p.name][mode]["beta_signed_deg"][motion] = {{"axis", pitch_axis ? "pitch" : "yaw"},
                                                                     {"p2_5", sr.p2_5},
                                                                     {"p97_5", sr.p97_5},
                                                                     {"min", sr.min},
                                                                     {"max", sr.max},
                                                                     {"n", sr.n}};
                summary[p.name][mode]["age_ms"][motion] = sa.mean;
            }
    md << "\n## β_off with the eyes' parallax, by object distance (deg)\n\nThe eyes sit off the neck's rotation centre, "
          "so turning the head also moves them, and the panorama sphere (3 m) is exact only for points on it. For the point "
          "on the capturing eye's axis at each distance: the angle between where it is drawn and where it belongs, both seen "
          "from the operator's eye position at display time (the simulated encoders' noise and quantisation are in the "
          "stamps). The panoramic rows below it: the head also swaying (a seated operator: ±10 cm sideways, ±3 cm "
          "forward, ±2 cm up, `eval::head_sway_m`), and the depth-aware panorama (docs/depth.md), whose splice puts the "
          "point at the range its source gave: the simulator's true range, or the robot side's stereo matcher's, "
          "measured on a photograph at each distance (each frame takes one of its matched ranges in turn; a distance "
          "it could not match, and the far point, keep the sphere).\n\n| preset | mode |";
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
            if (mode == "panoramic")
                for (std::size_t row = 0; row < kDepthRows.size(); ++row) {
                    md << "| " << p.name << " | panoramic, " << kDepthRows[row] << " |";
                    for (std::size_t k = 0; k < kDepthsM.size(); ++k) {
                        std::vector<double> b;
                        for (const auto& r : runs)
                            if (r.preset == p.name && r.mode == mode)
                                for (const auto& f : r.frames) b.push_back(f.beta_depth_rows[row][k]);
                        const Stat sb = stat(b);
                        md << fmt::format(" {:.2f} / {:.2f} |", sb.rms, sb.max);
                        summary[p.name][mode]["beta_parallax_" + std::string(kDepthRowKeys[row])][depth_name(kDepthsM[k])] =
                            {{"rms", sb.rms}, {"max", sb.max}, {"n", sb.n}};
                    }
                    md << "\n";
                }
        }
    {
        md << "\nThe depth sources at those distances (a photograph facing the left eye; the stereo matcher's ranges "
              "over the 21 × 21 half-resolution pixels about the image centre):\n\n| distance | true range (m) | stereo "
              "matched | stereo median (m) | stereo 5–95 % (m) |\n|---|---|---|---|---|\n";
        for (const RangeProbe& pr : probes) {
            if (!(pr.distance_m > 0)) continue;
            std::vector<double> s = pr.stereo_m;
            std::sort(s.begin(), s.end());
            auto q = [&s](double f) { return s.empty() ? 0.0 : s[std::min(s.size() - 1, std::size_t(f * double(s.size())))]; };
            md << fmt::format("| {} | {:.3f} | {:.0f} % | {:.3f} | {:.3f}–{:.3f} |\n", depth_name(pr.distance_m), pr.truth_m,
                              100.0 * double(s.size()) / double(std::max<std::size_t>(1, pr.stereo_pixels)), q(0.5), q(0.05),
                              q(0.95));
            summary["depth_sources"][depth_name(pr.distance_m)] = {
                {"true_m", pr.truth_m}, {"stereo_matched", double(s.size()) / double(std::max<std::size_t>(1, pr.stereo_pixels))},
                {"stereo_median_m", q(0.5)}, {"stereo_p5_m", q(0.05)}, {"stereo_p95_m", q(0.95)}};
        }
    }
    {
        std::vector<const Run*> src;
        for (const auto& r : fill_runs) src.push_back(&r);
        if (src.empty())
            for (const auto* set : {&runs, &filmed_runs})
                for (const auto& r : *set)
                    if (r.mode == "panoramic" && r.preset == ps.front().name) src.push_back(&r);
        md << "\n## Filling newly seen regions (panoramic)\n\nEach time the centre of view turned to where no frame had "
              "reached yet: how long until a frame covered it (ms, display time; "
           << (fill_runs.empty() ? "the runs above" : "runs without the warm-up sweep") << ", " << ps.front().name
           << " preset).\n\n| motion | episodes | mean | max | unseen display frames |\n|---|---|---|---|---|\n";
        std::vector<std::string> fill_motions = o.motions;
        if (o.filmed || !fill_runs.empty()) fill_motions.push_back("step");
        for (const auto& motion : fill_motions) {
            std::vector<double> v;
            std::uint64_t unseen = 0;
            for (const Run* r : src)
                if (r->motion == motion) {
                    v.insert(v.end(), r->fill_ms.begin(), r->fill_ms.end());
                    unseen += r->uncovered;
                }
            const Stat sf = stat(v);
            md << fmt::format("| {} | {} | {:.0f} | {:.0f} | {} |\n", motion, sf.n, sf.mean, sf.max, unseen);
            summary["fill_ms"][motion] = {{"n", sf.n}, {"mean", sf.mean}, {"max", sf.max}, {"unseen_frames", unseen}};
        }
        // Coverage of the reachable field over time in the same runs.
        md << "\nCoverage of the reachable field (every direction the head's limits let the left eye see, 1 deg grid) by the "
              "left eye's spliced frames, in the same runs (`runs/*_coverage.csv`):\n\n| run | at 1 s | at 5 s | at the end |\n"
              "|---|---|---|---|\n";
        auto at = [](const Run& r, double t) {
            double f = 0;
            for (const auto& [ts, c] : r.coverage)
                if (ts <= t) f = c;
            return 100 * f;
        };
        for (const Run* r : src) {
            if (r->coverage.empty()) continue;
            md << fmt::format("| {} | {:.0f} % | {:.0f} % | {:.0f} % |\n", r->name, at(*r, 1), at(*r, 5), 100 * r->coverage.back().second);
            summary["coverage_pct"][r->name] = {{"1s", at(*r, 1)}, {"5s", at(*r, 5)}, {"end", 100 * r->coverage.back().second}};
        }
        std::vector<std::pair<fs::path, std::string>> series;
        for (const Run* r : src)
            if (!r->coverage.empty()) series.push_back({o.out / "runs" / (r->name + "_coverage.csv"), r->motion});
        if (!series.empty()) {
            plot(o.out, "coverage", "reachable field covered by the left eye's frames", series, 2, "covered (%)");
            md << "\n![coverage](coverage.png)\n";
        }
    }
    // Panoramic over direct, the regression test's figures (and a reader's first question).
    for (const auto& p : ps) {
        // A ratio over no frames on either side is undefined: null, so no check can pass
        // on it (a CLI test reading it as 0 would have passed vacuously).
        auto ratio = [](const nlohmann::json& a, const nlohmann::json& b, const char* value) -> nlohmann::json {
            auto num = [](const nlohmann::json& j, const char* k) {
                return j.is_object() && j.contains(k) && j[k].is_number() ? j[k].get<double>() : 0.0;
            };
            const double d = num(b, value);
            if (num(a, "n") <= 0 || num(b, "n") <= 0 || !(d > 0)) return nullptr;
            return num(a, value) / d;
        };
        auto& pano = summary[p.name]["panoramic"];
        auto& dir = summary[p.name]["direct"];
        for (const auto& motion : o.motions)
            summary[p.name]["panoramic_over_direct"]["beta_rms"][motion] =
                ratio(pano["beta_deg"][motion], dir["beta_deg"][motion], "rms");
        summary[p.name]["panoramic_over_direct"]["perceived_mean"] = ratio(pano["perceived_ms"], dir["perceived_ms"], "mean");
        if (o.filmed)
            summary[p.name]["panoramic_over_direct"]["filmed_mean"] = ratio(pano["filmed_ms"], dir["filmed_ms"], "mean");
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
    if (!predict_runs.empty()) {
        md << "\n## The view against the head when it is seen: prediction\n\nPanoramic mode; the angle between the view "
              "rendered and the simulated head's true orientation when the picture is seen (docs/latency.md). As the paper "
              "renders it (the pose as sampled) and rendered for the predicted photon time (`--predict auto`).\n\n"
              "| motion | as sampled: mean / p95 / max (deg) | predicted: mean / p95 / max (deg) | horizon p50 (ms) | "
              "frames |\n|---|---|---|---|---|\n";
        double sum_a = 0, sum_b = 0;
        std::uint64_t n_a = 0, n_b = 0;
        for (const auto& pr : predict_runs) {
            const auto same = std::find_if(runs.begin(), runs.end(), [&](const Run& r) {
                return r.preset == pr.preset && r.mode == "panoramic" && r.motion == pr.motion && r.period_s == pr.period_s &&
                       r.trial == 0;
            });
            if (same == runs.end()) continue;
            const auto& a = same->photon_error_deg;
            const auto& b = pr.photon_error_deg;
            md << fmt::format("| {} | {:.2f} / {:.2f} / {:.2f} | {:.2f} / {:.2f} / {:.2f} | {:.1f} | {} / {} |\n", pr.motion,
                              a.mean, a.p95, a.max, b.mean, b.p95, b.max, pr.predicted_ms, a.count, b.count);
            auto j = [](const Series::Summary& x) {
                return nlohmann::json{{"mean", x.mean}, {"p95", x.p95}, {"max", x.max}, {"n", x.count}};
            };
            summary["prediction"][pr.motion] = {{"sampled", j(a)}, {"predicted", j(b)}, {"horizon_p50_ms", pr.predicted_ms}};
            sum_a += a.mean * double(a.count);
            sum_b += b.mean * double(b.count);
            n_a += a.count;
            n_b += b.count;
        }
        if (n_a > 0 && n_b > 0) {
            const double ma = sum_a / double(n_a), mb = sum_b / double(n_b);
            summary["prediction"]["all"] = {{"sampled", {{"mean", ma}, {"n", n_a}}},
                                            {"predicted", {{"mean", mb}, {"n", n_b}}},
                                            {"predicted_over_sampled", ma > 0 ? mb / ma : 0.0}};
            md << fmt::format("| all | {:.2f} | {:.2f} | | {} / {} |\n", ma, mb, n_a, n_b);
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
                       {"fill_runs", o.fill_runs}, {"predict_runs", o.predict_runs}, {"command", command_line(o)},
                       {"provenance", provenance_json(prov)}};
    std::ofstream(o.out / "config.json") << cfg.dump(2) << '\n';
    spdlog::info("eval: wrote {} (report.md, summary.json, config.json, plots, runs/)", o.out.string());
}

}  // namespace

void add_eval_command(CLI::App& app, std::stop_token stop) {
    auto o = std::make_shared<EvalOptions>();
    CLI::App* c = app.add_subcommand("eval", "Direct against panoramic in the simulator: latency and rotation error from ground truth");
    c->add_option("--out", o->out, "report directory")->capture_default_str();
    c->add_option("--preset", o->presets, "paper, stock, remote, lan, long, wifi or all (repeatable)")->delimiter(',')->capture_default_str();
    c->add_option("--motion", o->motions, "horizontal, vertical, freeform, step (repeatable)")->delimiter(',')->capture_default_str();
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
    c->add_flag("--filmed,!--no-filmed", o->filmed,
                "also step-turn runs whose latency is measured the paper's way (the output filmed at 60 fps)")
        ->capture_default_str();
    c->add_option("--step-period", o->step_period_s, "step-turn runs: a turn every half of this many seconds")
        ->capture_default_str();
    c->add_option("--fill-step", o->fill_step_deg, "fill runs: the step turns' size (degrees)")->capture_default_str();
    c->add_flag("--predict-runs,!--no-predict-runs", o->predict_runs,
                "beyond the paper: each motion once more in panoramic mode, rendered for the predicted photon time")
        ->capture_default_str();
    c->callback([o, stop] { run_eval(*o, stop); });
}

}  // namespace panoview::app
