#include "test_util.h"

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <cstring>
#include <fstream>

namespace msnav::test {

std::string expected_fragment(const std::filesystem::path& fixture) {
  std::ifstream in(fixture);
  std::string first;
  std::getline(in, first);
  const std::string tag = "# expect: ";
  return first.rfind(tag, 0) == 0 ? first.substr(tag.size()) : "";
}

int run_command(const std::string& command, std::string* output) {
  FILE* pipe = popen((command + " 2>&1").c_str(), "r");
  if (!pipe) return -1;
  std::array<char, 4096> buf{};
  std::string out;
  while (fgets(buf.data(), buf.size(), pipe)) out += buf.data();
  const int status = pclose(pipe);
  if (output) *output = out;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

void expect_same_rows(const std::vector<TrialRow>& a, const std::vector<TrialRow>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    SCOPED_TRACE(a[i].variant + " " + a[i].world + " " + a[i].strategy + " " + std::to_string(a[i].index));
    EXPECT_EQ(a[i].world, b[i].world);
    EXPECT_EQ(a[i].strategy, b[i].strategy);
    EXPECT_EQ(a[i].run, b[i].run);
    EXPECT_EQ(a[i].index, b[i].index);
    EXPECT_EQ(a[i].attempt, b[i].attempt);
    EXPECT_EQ(a[i].seed, b[i].seed);
    EXPECT_EQ(a[i].steps, b[i].steps);
    EXPECT_EQ(a[i].reached_goal, b[i].reached_goal);
    EXPECT_EQ(a[i].timed_out, b[i].timed_out);
    EXPECT_EQ(a[i].sim_time_s, b[i].sim_time_s);
    EXPECT_EQ(a[i].failed, b[i].failed);
    EXPECT_EQ(a[i].exploring_steps, b[i].exploring_steps);
    EXPECT_TRUE(a[i].trajectory == b[i].trajectory);
    EXPECT_TRUE(a[i].dominant == b[i].dominant);
    // Bit for bit: a decision without a valid scale has a NaN heading.
    EXPECT_EQ(a[i].decision_width, b[i].decision_width);
    EXPECT_TRUE(a[i].decisions.size() == b[i].decisions.size() &&
                std::memcmp(a[i].decisions.data(), b[i].decisions.data(), 4 * a[i].decisions.size()) == 0);
  }
}

void expect_same_results(const std::string& a, const std::string& b) {
  expect_same_rows(read_rows(a, true), read_rows(b, true));
  EXPECT_EQ(read_header(a).config_hash, read_header(b).config_hash);
}

}  // namespace msnav::test
