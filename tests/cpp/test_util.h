#pragma once
#include <filesystem>
#include <string>

#include "experiment/world_file.h"

namespace msnav::test {

inline std::string source_path(const std::string& relative) { return std::string(MSNAV_SOURCE_DIR) + "/" + relative; }
inline sim::WorldSpec paper_world(const std::string& name) { return load_world(source_path("worlds/" + name + ".yaml")); }
inline const char* kPaperWorlds[] = {"env1_open", "env2_one_obstacle", "env3_two_obstacles", "env4_occluded_goal"};

// The fragment a fixture's first line promises its error message holds: '# expect: ...'.
std::string expected_fragment(const std::filesystem::path& fixture);

// Runs a shell command, returns its exit code; its output goes to `output`.
int run_command(const std::string& command, std::string* output = nullptr);

}  // namespace msnav::test
