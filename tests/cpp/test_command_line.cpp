// The command line: suggestions for a mistyped subcommand or option, numbers in their
// shortest exact form, and --out without an output key.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "common/numbers.h"
#include "common/rng.h"
#include "test_util.h"

namespace msnav {
namespace {

namespace fs = std::filesystem;
const std::string kMsnav = MSNAV_BIN;
constexpr auto npos = std::string::npos;

std::string smoke() { return test::source_path("experiments/smoke.yaml"); }

TEST(Cli, AMistypedSubcommandGetsTheClosestName) {
  struct Case {
    std::string args, want;
  };
  for (const Case& c : {Case{"rnu", "msnav: error: unknown command 'rnu'; did you mean 'run'?"},
                        Case{"rnu " + smoke() + " --threads 2", "did you mean 'run'?"},
                        Case{"confg " + smoke(), "did you mean 'config'?"},
                        Case{"mrege out.h5 a.h5", "did you mean 'merge'?"},
                        Case{"world chek worlds/env1_open.yaml", "msnav world: error: unknown command 'chek'; did you mean 'check'?"},
                        Case{"frobnicate", "unknown command 'frobnicate' (the commands: scan, world, run, config, profile, merge)"},
                        Case{"", "msnav: error: a command is needed (the commands: scan, world, run, config, profile, merge)"},
                        Case{"world", "msnav world: error: a command is needed (the commands: check)"}}) {
    std::string out;
    EXPECT_EQ(test::run_command(kMsnav + " " + c.args, &out), 2) << c.args;
    EXPECT_NE(out.find(c.want), npos) << c.args << ": " << out;
    EXPECT_NE(out.find("--help"), npos) << out;
  }
}

TEST(Cli, AMistypedOptionGetsTheClosestName) {
  struct Case {
    std::string args, want;
  };
  for (const Case& c : {Case{"run " + smoke() + " --thread 2", "msnav run: error: unknown option '--thread'; did you mean '--threads'?"},
                        Case{"run " + smoke() + " --output x.h5", "did you mean '--out'?"},
                        Case{"run " + smoke() + " --qiet", "did you mean '--quiet'?"},
                        Case{"config " + smoke() + " --sett trials=1", "did you mean '--set'?"},
                        Case{"scan worlds/env1_open.yaml --pos 0,0,0", "did you mean '--pose'?"},
                        Case{"run " + smoke() + " --zzzzzz", "unknown option '--zzzzzz' (the options of msnav run: --help, -h, --out"}}) {
    std::string out;
    EXPECT_EQ(test::run_command(kMsnav + " " + c.args, &out), 2) << c.args;
    EXPECT_NE(out.find(c.want), npos) << c.args << ": " << out;
  }
  // What CLI11 says well stays CLI11's: a missing argument, help.
  std::string out;
  EXPECT_EQ(test::run_command(kMsnav + " run", &out), 2);
  EXPECT_NE(out.find("experiment is required"), npos) << out;
  EXPECT_EQ(test::run_command(kMsnav + " run --help", &out), 0);
  EXPECT_NE(out.find("--quiet"), npos) << out;
}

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

// A tiny experiment without an output key, in a scratch folder.
fs::path no_output_experiment(const std::string& mapping_hours) {
  const fs::path dir = fs::temp_directory_path() / ("msnav-cli-" + std::to_string(getpid()));
  fs::create_directories(dir);
  const fs::path file = dir / "no_output.yaml";
  std::ofstream(file) << "name: no_output\nkind: path_efficiency\nworlds: [" << test::source_path("worlds/env1_open.yaml")
                      << "]\nscales: [{name: large, sigma_r: 4.0, place_cells: 250}]\nstrategies: [large]\ntrials: 1\n"
                      << "mapping: {oja_hours: " << mapping_hours
                      << ", adjacency_hours: " << mapping_hours << "}\ntime_limit_minutes: 2\nseed: 1\nmaps: {enabled: false}\n";
  return file;
}

TEST(Cli, AnExperimentWithoutAnOutputKeyRunsWithOutAlone) {
  const fs::path file = no_output_experiment("0.01");
  const fs::path h5 = file.parent_path() / "given.h5";
  fs::remove(h5);
  std::string out;
  EXPECT_EQ(test::run_command(kMsnav + " config " + file.string(), &out), 0) << out;
  EXPECT_NE(out.find("# output: (none: give --out)"), npos) << out;
  EXPECT_EQ(test::run_command(kMsnav + " config " + file.string() + " --output-path", &out), 2);
  EXPECT_NE(out.find("give one with --out"), npos) << out;
  EXPECT_EQ(test::run_command(kMsnav + " run " + file.string() + " --quiet", &out), 2);
  EXPECT_NE(out.find("give one with --out"), npos) << out;
  EXPECT_EQ(test::run_command(kMsnav + " config " + file.string() + " --out " + h5.string() + " --output-path", &out), 0);
  EXPECT_EQ(out, h5.string() + "\n");
  const int code = test::run_command(kMsnav + " run " + file.string() + " --quiet --out " + h5.string(), &out);
  EXPECT_TRUE(code == 0 || code == 1) << out;
  EXPECT_TRUE(fs::exists(h5)) << out;
}

}  // namespace
}  // namespace msnav
