// The command line: msnav config's numbers in their shortest exact form.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>

#include "common/numbers.h"
#include "common/rng.h"
#include "test_util.h"

namespace msnav {
namespace {

const std::string kMsnav = MSNAV_BIN;
constexpr auto npos = std::string::npos;

std::string smoke() { return test::source_path("experiments/smoke.yaml"); }

TEST(Numbers, ShortestTextReadsBackExactly) {
  EXPECT_EQ(shortest(0.3), "0.3");
  EXPECT_EQ(shortest(0.096), "0.096");
  EXPECT_EQ(shortest(25.0), "25");
  EXPECT_EQ(shortest(0.0), "0");
  EXPECT_EQ(shortest(-2.5), "-2.5");
  EXPECT_EQ(shortest(1e-4), "0.0001");
  EXPECT_EQ(shortest(1e6), "1000000");
  EXPECT_EQ(shortest(1e-6), "1.0e-06");  // a point, so that YAML 1.1 (PyYAML) reads a number
  EXPECT_EQ(shortest(1.5e-7), "1.5e-07");
  EXPECT_EQ(shortest(1e20), "1.0e+20");
  EXPECT_EQ(shortest(0.70710678118654752), "0.7071067811865476");
  Rng rng(7);
  for (int i = 0; i < 20000; ++i) {
    const double v = rng.uniform(-1.0, 1.0) * std::pow(10.0, std::floor(rng.uniform(-30.0, 30.0)));
    const std::string text = shortest(v);
    EXPECT_EQ(std::strtod(text.c_str(), nullptr), v) << text;
  }
}

TEST(Cli, ConfigPrintsNumbersInTheirShortestExactForm) {
  std::string out;
  ASSERT_EQ(test::run_command(kMsnav + " config " + smoke() + " --set params.d_safe=0.7", &out), 0) << out;
  for (const char* want : {"g_pb: 0.3\n", "r_w: 0.096\n", "d_safe: 0.7\n", "alpha_pb: 0.7071067811865476\n",
                           "trace_floor: 1.0e-06\n", "reward_clamp: 1000000\n", "sigma_r: 0.5\n", "oja_hours: 0.25"}) {
    EXPECT_NE(out.find(want), npos) << "want '" << want << "' in:\n" << out;
  }
  EXPECT_EQ(out.find("9999999"), npos) << out;
  EXPECT_EQ(out.find("0000000001"), npos) << out;
}

}  // namespace
}  // namespace msnav
