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

}  // namespace panoview::app
