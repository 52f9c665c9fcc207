// The command line: suggestions for a mistyped subcommand or option, numbers in their
// shortest exact form, --out without an output key, and the progress a run reports
// (its phase, simulated time and ETA) on a terminal and in a log.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <thread>

#include "common/numbers.h"
#include "common/rng.h"
#include "experiment/progress.h"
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
                        Case{"frobnicate", "unknown command 'frobnicate' (the commands: scan, world, run, map, config, profile, merge)"},
                        Case{"", "msnav: error: a command is needed (the commands: scan, world, run, map, config, profile, merge)"},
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
  EXPECT_NE(out.find("--progress-every"), npos) << out;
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

// ---------------------------------------------------------------- progress

TEST(Progress, TheEtaOfMappingIsKnownBeforeAnyTrialFinishes) {
  WorkTally t[kWorkKinds];
  // Two mappings a quarter done after 10 s each; eight trials not started, none finished.
  t[0].active = {{10.0, 0.25}, {10.0, 0.25}};
  t[1].unstarted = 8;
  Eta eta = estimate_eta(t, 2);
  EXPECT_FALSE(eta.known);
  EXPECT_TRUE(eta.partial);
  EXPECT_EQ(eta.of, "mapping");
  EXPECT_DOUBLE_EQ(eta.seconds, 30.0);
  // One trial took 4 s: the seven others and the one under way (1 s so far) share 2 workers.
  t[0].active.clear();
  t[0].finished = 2;
  t[1] = {};
  t[1].unstarted = 6;
  t[1].finished = 1;
  t[1].finished_wall_s = 4.0;
  t[1].active = {{1.0, -1.0}};
  eta = estimate_eta(t, 2);
  EXPECT_TRUE(eta.known);
  EXPECT_DOUBLE_EQ(eta.seconds, (6 * 4.0 + 3.0) / 2);
  // The last long piece bounds the ETA from below, however many workers there are.
  WorkTally last[kWorkKinds];
  last[2].active = {{50.0, 0.5}};
  eta = estimate_eta(last, 8);
  EXPECT_DOUBLE_EQ(eta.seconds, 50.0);
  // Nothing known yet.
  WorkTally none[kWorkKinds];
  none[1].active = {{1.0, -1.0}};
  EXPECT_FALSE(estimate_eta(none, 2).known);
  EXPECT_FALSE(estimate_eta(none, 2).partial);
}

TEST(Progress, ALineNamesThePhaseTheSimulatedTimeAndTheEta) {
  const int pieces[kWorkKinds] = {1, 4, 0};
  ProgressBoard board(2, pieces);
  ProgressSlot* map = board.start(WorkKind::mapping, "env1_open mapping", 3 * 3600.0, 3 * 3600.0);
  map->begin_phase(Phase::oja);
  map->advance(5400.0, 1000);
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  std::string line = board.line(0, 4, 2.0);
  EXPECT_NE(line.find("[0/4] 500 steps/s, elapsed 2s, ETA "), npos) << line;
  EXPECT_NE(line.find(" for the mapping | env1_open mapping: oja 1h30m of 3h00m simulated"), npos) << line;
  map->begin_phase(Phase::adjacency);
  map->advance(60.0, 10);
  EXPECT_NE(board.line(0, 4, 2.0).find("adjacency 1m00s of 3h00m simulated"), npos);
  EXPECT_NEAR(map->fraction(), (3 * 3600.0 + 60.0) / (6 * 3600.0), 1e-12);
  map->begin_phase(Phase::discovery);
  map->advance(3000.0, 10);
  EXPECT_NE(board.line(0, 4, 2.0).find("goal discovery, 50m00s simulated"), npos);
  // As much discovery again is guessed to be left.
  EXPECT_NEAR(map->fraction(), (6 * 3600.0 + 3000.0) / (6 * 3600.0 + 6000.0), 1e-12);
  board.finish(map);
  ProgressSlot* trial = board.start(WorkKind::trial, "env1_open large trial 0");
  trial->begin_phase(Phase::trial);
  trial->advance(30.0, 5);
  line = board.line(0, 4, 3.0);
  EXPECT_NE(line.find("env1_open large trial 0: 30s simulated"), npos) << line;
  EXPECT_NE(line.find("ETA ?"), npos) << line;  // no trial has finished yet
  EXPECT_EQ(board.steps(), 1025);
  EXPECT_LT(board.line(0, 4, 3.0, 30).size(), 30u);
  board.finish(trial);
  EXPECT_EQ(board.line(1, 4, 3.0).find(" | "), npos);  // nothing under way

  const int runs[kWorkKinds] = {0, 0, 1};
  ProgressBoard policy(1, runs);
  ProgressSlot* run = policy.start(WorkKind::run, "env1_open small run 0", 0.0, 0.0, 51);
  run->begin_phase(Phase::episode, 17);
  run->advance(90.0, 1);
  EXPECT_NE(policy.line(0, 1, 1.0).find("env1_open small run 0: episode 17 of 51, 1m30s simulated"), npos);
  EXPECT_DOUBLE_EQ(run->fraction(), 17.0 / 51);
  policy.finish(run);
}

TEST(Progress, ALogGetsALineWithThePhaseAndAnEtaEveryFewSeconds) {
  // Standard error is a pipe here, as in a Slurm log.
  const fs::path file = no_output_experiment("0.3");
  const fs::path h5 = file.parent_path() / "progress.h5";
  fs::remove(h5);
  fs::remove(h5.string() + ".journal");
  std::string out;
  const int code =
      test::run_command(kMsnav + " run " + file.string() + " --threads 1 --progress-every 0.05 --out " + h5.string(), &out);
  EXPECT_TRUE(code == 0 || code == 1) << out;
  // Which mapping phase a tick lands in depends on the machine's speed; the
  // board's unit test above covers every phase's wording.
  EXPECT_TRUE(std::regex_search(
      out, std::regex("env1_open mapping: (oja [^|\\n]* of [^|\\n]* simulated|adjacency [^|\\n]* of [^|\\n]* "
                      "simulated|goal discovery, [^|\\n]* simulated)")))
      << out;
  EXPECT_NE(out.find(" for the mapping | "), npos) << out;  // an ETA while mapping
  EXPECT_TRUE(std::regex_search(out, std::regex("\\] [1-9][0-9]* steps/s"))) << out;  // mapping steps count
  EXPECT_NE(out.find("[1/1] env1_open large trial 0: "), npos) << out;  // the line per task stays
  EXPECT_EQ(out.find('\r'), npos) << "no terminal redraws in a log";
}

TEST(Progress, MapDrawsTheSameLinesWhileItMaps) {
  const fs::path file = no_output_experiment("0.3");
  const fs::path h5 = file.parent_path() / "progress_networks.h5";
  fs::remove(h5);
  std::string out;
  ASSERT_EQ(
      test::run_command(kMsnav + " map " + file.string() + " --threads 1 --progress-every 0.05 --out " + h5.string(), &out),
      0)
      << out;
  // The ETA is known from the mapping's planned phases alone (nothing else is to run).
  EXPECT_TRUE(std::regex_search(out, std::regex("(^|\n)\\[0/1\\] [0-9]+ steps/s, elapsed [0-9hms]+, ETA [0-9hms]+ \\| "
                                                "env1_open mapping: (oja|adjacency|goal discovery)")))
      << out;
  EXPECT_TRUE(std::regex_search(out, std::regex("\\[1/1\\] mapped env1_open, [0-9.]+ s\n"))) << out;
  EXPECT_NE(out.find("wrote " + h5.string() + " (1 of 1 networks"), npos) << out;
  EXPECT_EQ(out.find('\r'), npos) << "no terminal redraws in a log";
  fs::remove(h5);
}

}  // namespace
}  // namespace msnav
