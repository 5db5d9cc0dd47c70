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

}  // namespace panoview::app
