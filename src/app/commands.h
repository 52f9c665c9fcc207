#pragma once
#include <CLI/CLI.hpp>

namespace msnav::app {

void register_commands(CLI::App& app);
// The command line as typed, recorded in the result files a run writes.
void set_command_line(int argc, char** argv);
// Runs the subcommand the user chose; returns the process exit code.
int run_selected(CLI::App& app);

}  // namespace msnav::app
