#pragma once
#include <CLI/CLI.hpp>

namespace panoview::app {

// Each subcommand registers its options and returns the function that runs it.
void add_render_command(CLI::App& app);
void add_demo_data_command(CLI::App& app);
void add_info_command(CLI::App& app);
void add_link_commands(CLI::App& app);
void add_replay_commands(CLI::App& app);
void add_eval_command(CLI::App& app);

// Options more than one subcommand shares.
/// --stereo-path (renderer::StereoPath's names), its help prefixed by `prefix`.
void add_stereo_path_option(CLI::App* c, std::string& path, const std::string& prefix = "");
/// --predict auto|off|MS: how far ahead the view is rendered (op::CompositorConfig::predict_ms:
/// auto -1, off 0, else the milliseconds, 0 to 200).
double parse_predict(const std::string& v);
void add_predict_option(CLI::App* c, std::string& predict, const std::string& prefix = "");

}  // namespace panoview::app
