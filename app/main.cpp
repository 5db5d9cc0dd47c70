// panoview: low-latency stereoscopic VR teleoperation. Subcommands in commands.hpp.
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <csignal>

#include <CLI/CLI.hpp>

#include "commands.hpp"
#include "signals.hpp"
#include "panoview/core/error.hpp"

int main(int argc, char** argv) {
    // Before any thread: SIGINT and SIGTERM become a stop request for the running command.
    panoview::app::SignalStop signals;
    CLI::App app{"panoview " PANOVIEW_VERSION ": panoramic stereo reconstruction for robot teleoperation"};
    app.require_subcommand(1);
    std::string log_level = "info";
    app.add_option("--log-level", log_level, "trace, debug, info, warn, error")->capture_default_str();
    app.parse_complete_callback([&] { spdlog::set_level(spdlog::level::from_str(log_level)); });
    // Logs go to stderr (stdout stays free for data); a closed pipe or socket must not
    // kill a network process: write errors are handled where they happen.
    spdlog::set_default_logger(spdlog::stderr_color_mt("panoview"));
    spdlog::set_pattern("[%H:%M:%S.%e] [%^%l%$] %v");
    std::signal(SIGPIPE, SIG_IGN);
    panoview::app::add_render_command(app);
    panoview::app::add_demo_data_command(app);
    panoview::app::add_info_command(app);
    panoview::app::add_robot_command(app, signals.token());
    panoview::app::add_operator_command(app, signals.token());
    panoview::app::add_sim_command(app, signals.token());
    panoview::app::add_replay_commands(app);
    panoview::app::add_eval_command(app, signals.token());
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        return app.exit(e);
    } catch (const panoview::Error& e) {
        spdlog::error("{}", e.what());
        return 1;
    } catch (const std::exception& e) {
        spdlog::error("unexpected error: {}", e.what());
        return 1;
    }
    return 0;
}
