#pragma once
#include <stop_token>

#include <CLI/CLI.hpp>

namespace panoview::app {

// Each subcommand registers its options and returns the function that runs it.
void add_render_command(CLI::App& app);
void add_demo_data_command(CLI::App& app);
void add_info_command(CLI::App& app);
// The long-running ones stop when `stop` is requested (SIGINT, SIGTERM: app/signals.hpp).
void add_robot_command(CLI::App& app, std::stop_token stop);
void add_operator_command(CLI::App& app, std::stop_token stop);
void add_sim_command(CLI::App& app, std::stop_token stop);
void add_replay_commands(CLI::App& app);
void add_eval_command(CLI::App& app, std::stop_token stop);

// Options more than one subcommand shares.
/// --stereo-path (renderer::StereoPath's names), its help prefixed by `prefix`.
void add_stereo_path_option(CLI::App* c, std::string& path, const std::string& prefix = "");
/// --predict auto|off|MS: how far ahead the view is rendered (op::CompositorConfig::predict_ms:
/// auto -1, off 0, else the milliseconds, 0 to 200).
double parse_predict(const std::string& v);
void add_predict_option(CLI::App* c, std::string& predict, const std::string& prefix = "");

}  // namespace panoview::app
