#pragma once
#include <string>

#include "experiment/world_file.h"

namespace msnav::test {

inline std::string source_path(const std::string& relative) { return std::string(MSNAV_SOURCE_DIR) + "/" + relative; }
inline sim::WorldSpec paper_world(const std::string& name) { return load_world(source_path("worlds/" + name + ".yaml")); }
inline const char* kPaperWorlds[] = {"env1_open", "env2_one_obstacle", "env3_two_obstacles", "env4_occluded_goal"};

// Runs a shell command, returns its exit code; its output goes to `output`.
int run_command(const std::string& command, std::string* output = nullptr);

}  // namespace msnav::test
