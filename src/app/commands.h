#pragma once
#include <CLI/CLI.hpp>

namespace msnav::app {

void register_commands(CLI::App& app);
// Runs the subcommand the user chose; returns the process exit code.
int run_selected(CLI::App& app);

}  // namespace msnav::app
