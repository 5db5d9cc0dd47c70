// panoview sim: robot, emulated link and operator in one process. The simulated iCub is
// served on loopback by the robot's own loop (on a thread of its own) and the operator's
// display loop renders it, headless or in a window.
#include <cstdlib>
#include <future>
#include <thread>

#include "commands.hpp"
#include "link_options.hpp"

namespace panoview::app {

// Robot, emulated link and operator in one process: the simulated iCub served on
// loopback, the operator's display loop rendering it (headless, or in a window).

void run_sim(SimOptions s, std::stop_token stop) {
    s.robot.listen = "127.0.0.1:0";
    s.robot.duration_s = 0;  // until the operator is done
    std::promise<std::uint16_t> port;
    s.robot.on_listening = [&port](std::uint16_t p) { port.set_value(p); };
    std::exception_ptr robot_error;
    // The robot stops when the operator is done, or when the whole run is asked to.
    std::stop_source robot_stop;
    const std::stop_callback forward(stop, [&robot_stop] { robot_stop.request_stop(); });
    std::thread robot([&] {
        try {
            run_robot(s.robot, robot_stop.get_token());
        } catch (...) {
            robot_error = std::current_exception();
            try {
                port.set_value(0);
            } catch (...) {
            }
        }
    });
    const std::uint16_t p = port.get_future().get();
    if (p == 0) {
        robot.join();
        std::rethrow_exception(robot_error);
    }
    s.op.connect = "127.0.0.1:" + std::to_string(p);
    try {
        run_operator(s.op, stop);
    } catch (...) {
        robot_stop.request_stop();
        robot.join();
        throw;
    }
    robot_stop.request_stop();
    robot.join();
    if (robot_error) std::rethrow_exception(robot_error);
}


void add_sim_command(CLI::App& app, std::stop_token stop) {
    auto sim = std::make_shared<SimOptions>();
    sim->robot.link.delay_ms = 100;  // paper-like: hundreds of ms round trip
    sim->robot.link.jitter_ms = 20;
    sim->op.render_dir = "out/sim";
    sim->op.video = "out/sim/hmd.avi";
    sim->op.duration_s = 20;
    sim->op.record_every = 5;
    sim->op.warm_up = true;
    CLI::App* sc = app.add_subcommand("sim", "Robot, emulated link and operator in one process (the simulated iCub)");
    sc->add_option("--out", sim->op.render_dir, "output directory (frames.csv, summary.json, PNGs)")->capture_default_str();
    sc->add_flag("--no-video", sim->no_video, "PNGs (view_NNNNNN.png in --out) instead of a video");
    sc->add_flag("--headless", sim->headless, "no window even with a display");
    add_display_options(sc, sim->op, "");
    add_stream_options(sc, sim->robot);
    add_link_options(sc, sim->robot.link, "(delay and jitter: each way; loss and bandwidth: robot -> operator)");
    sc->callback([sim, stop] {
        SimOptions s = *sim;
        s.op.link.delay_ms = s.robot.link.delay_ms;
        s.op.link.jitter_ms = s.robot.link.jitter_ms;
        s.op.robot_link = s.robot.link;
        s.op.depth = s.robot.depth;  // the operator draws with the depth the robot sends
        if (s.no_video) s.op.video.clear();
        // Windowed when there is a display, headless when there is none (an OpenXR run binds
        // headless unless --window asks for the GLX binding).
        const char* display = std::getenv("DISPLAY");
        if (s.headless) s.op.window = false;
        else if (!s.op.window && s.op.xr == "none" && display && *display) s.op.window = s.op.window_fallback = true;
        if (!s.op.video.empty()) fs::create_directories(s.op.video.parent_path().empty() ? fs::path(".") : s.op.video.parent_path());
        run_sim(s, stop);
    });
}

}  // namespace panoview::app
