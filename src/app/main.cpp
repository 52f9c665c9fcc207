// msnav: the command-line front end. Thin: each subcommand parses its arguments and
// calls into src/experiment.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <iostream>
#include <string>

#include "app/commands.h"
#include "app/suggestions.h"
#include "experiment/config_error.h"
#include "experiment/hdf5.h"
#include "msnav_version.h"

int main(int argc, char** argv) {
#if defined(MSNAV_ARCH) && defined(__x86_64__)
  // A build for x86-64-v3 on an older CPU would die of an illegal instruction.
  if (std::string(MSNAV_ARCH) == "x86-64-v3" &&
      !(__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma") && __builtin_cpu_supports("bmi2"))) {
    std::fprintf(stderr,
                 "msnav: this build needs a CPU with AVX2 and FMA (x86-64-v3); this CPU has not. Rebuild with "
                 "-DMSNAV_ARCH=portable (docs/numerics.md: other numbers).\n");
    return 2;
  }
#endif
  msnav::h5::start_library();
  CLI::App app{"msnav: multiscale place-cell navigation experiments"};
  app.set_version_flag("--version", std::string("msnav ") + MSNAV_VERSION + " (" + MSNAV_GIT_COMMIT + ")");
  app.require_subcommand(1);
  msnav::app::set_command_line(argc, argv);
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
