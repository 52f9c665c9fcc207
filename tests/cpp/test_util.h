#pragma once
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include <vector>

#include "experiment/results.h"
#include "experiment/world_file.h"

namespace msnav::test {

inline std::string source_path(const std::string& relative) { return std::string(MSNAV_SOURCE_DIR) + "/" + relative; }
inline sim::WorldSpec paper_world(const std::string& name) { return load_world(source_path("worlds/" + name + ".yaml")); }
inline const char* kPaperWorlds[] = {"env1_open", "env2_one_obstacle", "env3_two_obstacles", "env4_occluded_goal"};

// A file's whole contents ("" when it cannot be read).
inline std::string text_of(const std::filesystem::path& p) {
  std::ifstream in(p);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

// The fragment a fixture's first line promises its error message holds: '# expect: ...'.
std::string expected_fragment(const std::filesystem::path& fixture);

// Runs a shell command, returns its exit code; its output goes to `output`.
int run_command(const std::string& command, std::string* output = nullptr);

// Two runs' rows are identical in everything but wall-clock time (compared in file
// order, with the trajectories and dominant scales): a GoogleTest failure otherwise.
void expect_same_rows(const std::vector<TrialRow>& a, const std::vector<TrialRow>& b);
// The same for two result files' rows, and their config hashes are equal.
void expect_same_results(const std::string& a, const std::string& b);

}  // namespace msnav::test
