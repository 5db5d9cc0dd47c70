// panoview robot / panoview operator: the two ends of a link as two processes.
// Until the simulated robot exists (issue #3) the robot side replays a frame directory,
// restamped on its own clock as if captured now.
#include <spdlog/spdlog.h>

#include <atomic>
#include <csignal>
#include <cmath>
#include <map>
#include <thread>

#include "commands.hpp"
#include "panoview/core/error.hpp"
#include "panoview/io/camera_yaml.hpp"
#include "panoview/io/frame_index.hpp"
#include "panoview/io/image_io.hpp"
#include "panoview/net/endpoints.hpp"

namespace panoview::app {

namespace fs = std::filesystem;

namespace {

std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop = true; }

void add_link_options(CLI::App* c, net::LinkConfig& l, const char* dir) {
    const std::string d = dir;
    c->add_option("--link-delay-ms", l.delay_ms, "emulated one-way delay " + d)->capture_default_str();
    c->add_option("--link-jitter-ms", l.jitter_ms, "emulated delay jitter (SD) " + d)->capture_default_str();
    c->add_option("--link-loss", l.loss, "emulated datagram loss probability " + d)->capture_default_str();
    c->add_option("--link-bandwidth-mbps", l.bandwidth_mbps, "emulated bandwidth cap " + d + " (0 = none)")
        ->capture_default_str();
}

struct RobotOptions {
    std::string listen = "127.0.0.1:7800";
    fs::path frames = "assets/demo";
    double fps = 30;
    double encoder_hz = 100;
    double duration_s = 0;
    int jpeg_quality = 85;
    bool raw = false;
    net::LinkConfig link;
};

void run_robot(const RobotOptions& o) {
    const auto [host, port] = net::parse_address(o.listen);
    if (!(o.fps > 0 && o.fps <= 240)) throw Error("--fps", "must be in (0, 240]");
    if (!(o.encoder_hz > 0 && o.encoder_hz <= 1000)) throw Error("--encoder-hz", "must be in (0, 1000]");
    // Stereo pairs of the directory, grouped by capture time.
    std::map<TimeNs, std::array<std::optional<StampedFrame>, 2>> pairs;
    for (const auto& rec : io::read_frame_index(o.frames / "index.csv")) {
        StampedFrame f;
        f.stamp = rec.stamp;
        try {
            f.image = std::make_shared<Image>(io::read_image(rec.image));
        } catch (const Error& e) {
            throw Error((o.frames / "index.csv").string() + ":" + std::to_string(rec.line), e.what());
        }
        pairs[rec.stamp.capture_time_ns][int(rec.stamp.eye)] = f;
    }
    if (pairs.empty()) throw Error("robot", "no frames in " + o.frames.string());

    net::RobotEndpoint::Config cfg;
    cfg.host = host;
    cfg.port = port;
    cfg.link = o.link;
    cfg.jpeg_quality = o.jpeg_quality;
    cfg.encoding = o.raw ? net::ImageEncoding::RawBgr : net::ImageEncoding::Jpeg;
    cfg.description.robot_name = "panoview replay of " + o.frames.string();
    cfg.description.limits = HeadLimits::icub();
    cfg.description.cameras = {io::load_camera_yaml(o.frames / "left.yaml"), io::load_camera_yaml(o.frames / "right.yaml")};
    cfg.description.frame_rate_hz = o.fps;
    cfg.description.encoder_rate_hz = o.encoder_hz;
    net::RobotEndpoint robot(cfg);
    spdlog::info("robot: listening on {}:{} (TCP and UDP), replaying {} stereo instants from {} at {} fps", host,
                 robot.port(), pairs.size(), o.frames.string(), o.fps);

    std::atomic<std::uint64_t> commands{0};
    std::mutex mu;
    YprDeg last_command;
    robot.on_head_command([&](const net::HeadCommand& c) {
        ++commands;
        std::lock_guard<std::mutex> lk(mu);
        last_command = c.target;
    });
    robot.on_control([](net::ControlCommand c) { spdlog::info("robot: control command {}", int(c)); });

    std::signal(SIGINT, on_signal);
    std::signal(SIGTERM, on_signal);
    const TimeNs start = monotonic_now_ns();
    const TimeNs frame_period = TimeNs(1e9 / o.fps), encoder_period = TimeNs(1e9 / o.encoder_hz);
    TimeNs next_frame = start, next_state = start, next_report = start + 2'000'000'000;
    auto it = pairs.begin();
    YprDeg head = it->second[0] ? it->second[0]->stamp.head : it->second[1]->stamp.head;
    std::uint64_t seq = 0;
    while (!g_stop && (o.duration_s <= 0 || monotonic_now_ns() - start < TimeNs(o.duration_s * 1e9))) {
        const TimeNs now = monotonic_now_ns();
        if (now >= next_frame) {
            std::array<StampedFrame, 2> out;
            int n = 0;
            for (auto& f : it->second) {
                if (!f) continue;
                out[n] = *f;
                out[n].stamp.capture_time_ns = now;  // as if captured now, on this clock
                out[n].stamp.sequence = seq;
                head = out[n].stamp.head;
                ++n;
            }
            ++seq;
            robot.send_frame(out[0], n == 2 ? &out[1] : nullptr);
            if (++it == pairs.end()) it = pairs.begin();
            next_frame += frame_period;
        }
        if (now >= next_state) {
            robot.send_head_state(now, head);
            next_state += encoder_period;
        }
        if (now >= next_report) {
            YprDeg c;
            {
                std::lock_guard<std::mutex> lk(mu);
                c = last_command;
            }
            spdlog::info("robot: operator {}, {} head commands (last {:.1f}, {:.1f}, {:.1f}){}",
                         robot.operator_connected() ? "connected" : "not connected", commands.load(), c.yaw, c.pitch,
                         c.roll, robot.stats().format());
            next_report += 2'000'000'000;
        }
        std::this_thread::sleep_until(std::chrono::steady_clock::time_point(
            std::chrono::nanoseconds(std::min(next_frame, next_state))));
    }
    spdlog::info("robot: stopping{}", robot.stats().format());
}

struct OperatorOptions {
    std::string connect = "127.0.0.1:7800";
    double duration_s = 10;
    double command_hz = 30;
    double sweep_yaw_deg = 0;
    double sweep_hz = 0.2;
    bool warm_up = false;
    fs::path dump;
    net::LinkConfig link;
};

void run_operator(const OperatorOptions& o) {
    const auto [host, port] = net::parse_address(o.connect);
    if (!(o.command_hz > 0 && o.command_hz <= 1000)) throw Error("--command-hz", "must be in (0, 1000]");
    net::OperatorEndpoint::Config cfg;
    cfg.host = host;
    cfg.port = port;
    cfg.link = o.link;
    net::OperatorEndpoint op(cfg);
    spdlog::info("operator: connecting to {}:{}", host, port);
    std::signal(SIGINT, on_signal);
    std::signal(SIGTERM, on_signal);

    std::vector<io::FrameRecord> dumped;
    if (!o.dump.empty()) fs::create_directories(o.dump / "frames");
    bool wrote_cameras = false, sent_warm_up = false;
    std::uint64_t received = 0;
    const TimeNs start = monotonic_now_ns(), period = TimeNs(1e9 / o.command_hz);
    TimeNs next_command = start, next_report = start + 2'000'000'000;
    while (!g_stop && (o.duration_s <= 0 || monotonic_now_ns() - start < TimeNs(o.duration_s * 1e9))) {
        op.wait_for_frames(std::min<TimeNs>(period, 20'000'000));
        const TimeNs now = monotonic_now_ns();
        if (op.connected()) {
            if (o.warm_up && !sent_warm_up) {
                op.send_control(net::ControlCommand::WarmUp);
                sent_warm_up = true;
            }
            if (!wrote_cameras && !o.dump.empty()) {
                const auto d = op.description();
                io::save_camera_yaml(o.dump / "left.yaml", d->cameras[0]);
                io::save_camera_yaml(o.dump / "right.yaml", d->cameras[1]);
                wrote_cameras = true;
            }
            if (now >= next_command) {
                const double t = double(now - start) * 1e-9;
                op.send_head_command({o.sweep_yaw_deg * std::sin(2 * kPi * o.sweep_hz * t), 0, 0});
                next_command += period;
            }
        }
        for (const StampedFrame& f : op.take_frames()) {
            ++received;
            if (o.dump.empty()) continue;
            char name[64];
            std::snprintf(name, sizeof name, "frames/%s_%06llu.png", eye_name(f.stamp.eye),
                          (unsigned long long)f.stamp.sequence);
            io::FrameRecord r;
            r.stamp = f.stamp;
            r.image = o.dump / name;
            io::write_image(r.image, *f.image);
            dumped.push_back(r);
        }
        if (now >= next_report) {
            const auto c = op.clock_estimate();
            spdlog::info("operator: {}, {} frames; clock offset {:.3f} ms (rtt {:.3f} ms){}",
                         op.connected() ? "connected" : "not connected", received, ns_to_ms(c.offset_ns),
                         ns_to_ms(c.rtt_ns), op.stats().format());
            next_report += 2'000'000'000;
        }
    }
    if (!o.dump.empty()) {
        io::write_frame_index(o.dump / "index.csv", dumped);
        spdlog::info("operator: wrote {} frames to {} (panoview render --frames {})", dumped.size(), o.dump.string(),
                     o.dump.string());
    }
    spdlog::info("operator: stopping after {} frames{}", received, op.stats().format());
}

}  // namespace

void add_link_commands(CLI::App& app) {
    auto r = std::make_shared<RobotOptions>();
    CLI::App* rc = app.add_subcommand("robot", "Run the robot side: listen, stream stereo frames and head state");
    rc->add_option("--listen", r->listen, "HOST:PORT to listen on (TCP and UDP)")->capture_default_str();
    rc->add_option("--frames", r->frames, "frame directory to replay (until the simulator exists)")->capture_default_str();
    rc->add_option("--fps", r->fps, "frame rate")->capture_default_str();
    rc->add_option("--encoder-hz", r->encoder_hz, "head state rate")->capture_default_str();
    rc->add_option("--duration", r->duration_s, "seconds to run (0 = until interrupted)")->capture_default_str();
    rc->add_option("--jpeg-quality", r->jpeg_quality, "JPEG quality 1..100")->capture_default_str();
    rc->add_flag("--raw", r->raw, "send raw BGR instead of JPEG");
    add_link_options(rc, r->link, "robot -> operator");
    rc->callback([r] { run_robot(*r); });

    auto o = std::make_shared<OperatorOptions>();
    CLI::App* oc = app.add_subcommand("operator", "Run the operator side: connect, receive frames, send head commands");
    oc->add_option("--connect", o->connect, "robot HOST:PORT")->capture_default_str();
    oc->add_option("--duration", o->duration_s, "seconds to run (0 = until interrupted)")->capture_default_str();
    oc->add_option("--command-hz", o->command_hz, "head command rate")->capture_default_str();
    oc->add_option("--sweep-yaw", o->sweep_yaw_deg, "command a yaw sine of this amplitude (degrees)")->capture_default_str();
    oc->add_option("--sweep-hz", o->sweep_hz, "frequency of that sine")->capture_default_str();
    oc->add_flag("--warm-up", o->warm_up, "ask the robot for its warm-up sweep at connect");
    oc->add_option("--dump", o->dump, "write received frames as a frame directory (for panoview render)");
    add_link_options(oc, o->link, "operator -> robot");
    oc->callback([o] { run_operator(*o); });
}

}  // namespace panoview::app
