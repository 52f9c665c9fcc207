// msnav: the command-line front end. Thin: each subcommand parses its arguments and
// calls into src/experiment.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <iostream>
#include <string>

#include "app/commands.h"
#include "app/suggestions.h"
#include "experiment/config_error.h"
#include "msnav_version.h"

int main(int argc, char** argv) {
  CLI::App app{"msnav: multiscale place-cell navigation experiments"};
  app.set_version_flag("--version", std::string("msnav ") + MSNAV_VERSION + " (" + MSNAV_GIT_COMMIT + ")");
  app.require_subcommand(1);
  msnav::app::register_commands(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // A mistyped subcommand or option: name it, with the closest known one.
    const std::string unknown = e.get_exit_code() == 0 ? "" : msnav::app::unknown_word_message(app);
    if (!unknown.empty()) {
      std::fprintf(stderr, "%s\nRun with --help for more information.\n", unknown.c_str());
      return 2;
    }
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  }
  try {
    return msnav::app::run_selected(app);
  } catch (const msnav::ConfigError& e) {
    std::fprintf(stderr, "msnav: error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "msnav: error: %s\n", e.what());
    return 1;
  }
}
