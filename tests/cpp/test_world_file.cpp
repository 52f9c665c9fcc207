// Every malformed world fixture gets one clear error naming the file and the key,
// and `msnav world check` exits non-zero; the paper's worlds load as docs/worlds.md gives them.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "common/angles.h"
#include "experiment/world_file.h"
#include "test_util.h"

namespace msnav {
namespace {


TEST(WorldFile, EveryMalformedFixtureGetsItsClearError) {
  int count = 0;
  for (const auto& entry : std::filesystem::directory_iterator(test::source_path("tests/fixtures/worlds"))) {
    const auto path = entry.path().string();
    ++count;
    std::string message;
    try {
      load_world(path);
      ADD_FAILURE() << path << " loaded without error";
    } catch (const ConfigError& e) {
      message = e.what();
    }
    EXPECT_NE(message.find(path), std::string::npos) << message;
    const std::string fragment = test::expected_fragment(entry.path());
    if (!fragment.empty()) {
      EXPECT_NE(message.find(fragment), std::string::npos) << "want '" << fragment << "' in: " << message;
    }

    std::string output;
    const int code = test::run_command(std::string(MSNAV_BIN) + " world check " + path, &output);
    EXPECT_EQ(code, 2) << output;
    EXPECT_NE(output.find(path), std::string::npos) << output;
    EXPECT_EQ(std::count(output.begin(), output.end(), '\n'), 1) << "one line of error: " << output;
  }
  EXPECT_GE(count, 15);
}

TEST(WorldFile, MissingFileIsAClearError) {
  std::string output;
  EXPECT_EQ(test::run_command(std::string(MSNAV_BIN) + " world check /nonexistent/world.yaml", &output), 2);
  EXPECT_NE(output.find("/nonexistent/world.yaml"), std::string::npos) << output;
}

TEST(WorldFile, PaperWorldsMatchTheModel) {
  const auto e2 = test::paper_world("env2_one_obstacle");
  ASSERT_EQ(e2.walls.size(), 3u);
  EXPECT_DOUBLE_EQ(e2.walls[1].cx, 2.089);
  EXPECT_DOUBLE_EQ(e2.walls[1].cy, 3.911);
  EXPECT_DOUBLE_EQ(e2.walls[1].length, 3.0);
  EXPECT_NEAR(e2.walls[1].yaw, deg_to_rad(105), 1e-15);
  EXPECT_DOUBLE_EQ(e2.goal.x, 7.0);
  const auto e3 = test::paper_world("env3_two_obstacles");
  ASSERT_EQ(e3.walls.size(), 2u);
  EXPECT_DOUBLE_EQ(e3.walls[0].cy, 4.0);
  EXPECT_DOUBLE_EQ(e3.walls[1].cy, -4.0);
  const auto e4 = test::paper_world("env4_occluded_goal");
  ASSERT_EQ(e4.walls.size(), 1u);
  EXPECT_DOUBLE_EQ(e4.walls[0].length, 9.0);
  EXPECT_DOUBLE_EQ(e4.goal.x, 2.0);
  EXPECT_DOUBLE_EQ(e4.goal.y, -2.0);
  for (const char* name : test::kPaperWorlds) {
    const auto w = test::paper_world(name);
    EXPECT_EQ(w.name, name);
    EXPECT_DOUBLE_EQ(w.start.x, -8.0);
    EXPECT_DOUBLE_EQ(w.start.y, 8.0);
    EXPECT_DOUBLE_EQ(w.goal_discovery_start.x, -8.0);
    EXPECT_DOUBLE_EQ(w.size_x, 20.0);
    EXPECT_DOUBLE_EQ(w.goal.radius, 0.5);
  }
  std::string output;
  EXPECT_EQ(test::run_command(std::string(MSNAV_BIN) + " world check " + test::source_path("worlds/env2_one_obstacle.yaml"), &output), 0);
  EXPECT_NE(output.find("3 obstacle walls"), std::string::npos) << output;
}

TEST(Cli, ScanPrintsSevenHundredTwentyBeams) {
  std::string output;
  ASSERT_EQ(test::run_command(std::string(MSNAV_BIN) + " scan " + test::source_path("worlds/env1_open.yaml") + " --pose 2,-3,90", &output), 0);
  std::istringstream in(output);
  double angle, range;
  int n = 0;
  double first_range = 0;
  while (in >> angle >> range) {
    if (n == 0) first_range = range;
    ++n;
  }
  EXPECT_EQ(n, 720);
  EXPECT_NEAR(first_range, 8.0, 1e-6);  // beam 0 points east whatever the heading
  EXPECT_EQ(test::run_command(std::string(MSNAV_BIN) + " --version", &output), 0);
  EXPECT_NE(output.find("msnav 0.1.0"), std::string::npos);
}

TEST(Cli, VersionNamesTheCommitThatWasBuilt) {
  // Stamped at build time, not configure time: results must not name an older commit.
  std::string head, output;
  if (test::run_command("git -C " MSNAV_SOURCE_DIR " rev-parse --short=12 HEAD 2>/dev/null", &head) != 0 || head.size() < 12)
    GTEST_SKIP() << "the source is not a git checkout";
  head = head.substr(0, 12);
  ASSERT_EQ(test::run_command(std::string(MSNAV_BIN) + " --version", &output), 0);
  EXPECT_NE(output.find("(" + head), std::string::npos) << output << " does not name HEAD " << head;
}

}  // namespace
}  // namespace msnav
