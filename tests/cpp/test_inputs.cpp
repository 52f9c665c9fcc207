// Every bad input refused up front (issue 11): one number syntax everywhere, keys
// given twice, --set values named as such, input files that are not files or not
// YAML or too large, limits, and the command line's own numbers. Each refusal is
// exit 2 with one line naming the file (or option) and the key.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <tuple>

#include "common/numbers.h"
#include "experiment/experiment_config.h"
#include "experiment/limits.h"
#include "experiment/results.h"
#include "test_util.h"

namespace msnav {
namespace {

namespace fs = std::filesystem;

std::string msnav() { return MSNAV_BIN; }
std::string smoke() { return test::source_path("experiments/smoke.yaml"); }

fs::path scratch_dir() {
  const fs::path dir = fs::temp_directory_path() / ("msnav-inputs-" + std::to_string(getpid()));
  fs::create_directories(dir);
  return dir;
}

// The one line msnav prints for `args`, which must exit 2.
std::string refusal(const std::string& args) {
  std::string out;
  EXPECT_EQ(test::run_command(msnav() + " " + args, &out), 2) << args << ": " << out;
  EXPECT_EQ(std::count(out.begin(), out.end(), '\n'), 1) << "one line of error: " << out;
  return out;
}

// The message load_experiment refuses `overrides` of the smoke experiment with.
std::string config_error(const std::vector<std::string>& overrides) {
  try {
    load_experiment(smoke(), overrides);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "(accepted)";
}

TEST(Inputs, IntegersAreDecimalAndInRange) {
  EXPECT_EQ(parse_decimal_integer("0"), 0);
  EXPECT_EQ(parse_decimal_integer("-12"), -12);
  EXPECT_EQ(parse_decimal_integer("9223372036854775807"), 9223372036854775807LL);
  for (const char* bad : {"", "-", "010", "00", "-01", "0x2", "+3", " 3", "3 ", "1e3", "2.0", "1_000", "9223372036854775808"})
    EXPECT_FALSE(parse_decimal_integer(bad)) << bad;
  EXPECT_EQ(parse_decimal_integer("4294967297"), 4294967297LL);  // a long long: refused by the range, not wrapped
  EXPECT_FALSE(parse_decimal_integer("4294967297", 1, 10000));
  EXPECT_EQ(parse_decimal_integer("10000", 1, 10000), 10000);
  EXPECT_EQ(integer_expectation(1, 10000), "expected a decimal integer in 1..10000");
}

TEST(Inputs, NumbersAreFiniteDecimals) {
  EXPECT_EQ(parse_decimal_number("0.5"), 0.5);
  EXPECT_EQ(parse_decimal_number(".5"), 0.5);
  EXPECT_EQ(parse_decimal_number("5."), 5.0);
  EXPECT_EQ(parse_decimal_number("-2.5e-3"), -2.5e-3);
  EXPECT_EQ(parse_decimal_number("1E+4"), 1e4);
  EXPECT_EQ(parse_decimal_number("0"), 0.0);
  EXPECT_EQ(parse_decimal_number("1e300"), 1e300);
  for (const char* bad : {"", ".", "-", "nan", "NaN", ".nan", "inf", "-inf", ".inf", "0x1p3", "0x10", "1e999", "1e-999",
                          "010", "00.5", "+1", " 1", "1 ", "1e", "1e+", "1,5", "1.2.3", "e5"})
    EXPECT_FALSE(parse_decimal_number(bad)) << bad;
}

// The values issue 11 names, given by --set: refused, naming the key and the --set.
TEST(Inputs, SetValuesAreParsedLikeTheFileAndNamedAsSet) {
  const std::string f = smoke() + ": ";
  EXPECT_EQ(config_error({"params.bvc_distances=4294967346"}),
            f + "params.bvc_distances (from --set params.bvc_distances=4294967346): expected a decimal integer in 2..500, "
                "got '4294967346'");
  EXPECT_EQ(config_error({"params.replay_steps=4294967297"}),
            f + "params.replay_steps (from --set params.replay_steps=4294967297): expected a decimal integer in 1..10000, "
                "got '4294967297'");
  EXPECT_EQ(config_error({"trials=010"}), f + "trials (from --set trials=010): expected a decimal integer in 1..100000, got '010'");
  EXPECT_EQ(config_error({"trials=0x2"}), f + "trials (from --set trials=0x2): expected a decimal integer in 1..100000, got '0x2'");
  EXPECT_EQ(config_error({"params.r_w=nan"}), f + "params.r_w (from --set params.r_w=nan): expected a finite decimal number, got 'nan'");
  EXPECT_EQ(config_error({"params.r_w=0x1p3"}),
            f + "params.r_w (from --set params.r_w=0x1p3): expected a finite decimal number, got '0x1p3'");
  EXPECT_EQ(config_error({"time_limit_minutes=1e12"}),
            f + "time_limit_minutes (from --set time_limit_minutes=1e12): must be at most 1440 minutes (got 1e12)");
  EXPECT_EQ(config_error({"maps.resolution=0.001"}),
            f + "maps.resolution (from --set maps.resolution=0.001): must be in 0.01..10 m (got 0.001)");
  // Within a --set mapping value, the key inside it.
  EXPECT_EQ(config_error({"params={r_w: 1e-3, d_safe: fast}"}),
            f + "params.d_safe (from --set params={r_w: 1e-3, d_safe: fast}): expected a finite decimal number, got 'fast'");
  // The same values in the file name their lines (fixtures in tests/fixtures/experiments).
}

TEST(Inputs, KeysGivenTwiceAreRefused) {
  EXPECT_EQ(config_error({"params={r_w: 1, r_w: 2}"}),
            "--set params={r_w: 1, r_w: 2}: r_w: is given twice, at lines 1 and 1 (a mapping may hold a key once)");
  // On the command line, a key set twice takes its last value (a script's --set after the user's).
  EXPECT_EQ(load_experiment(smoke(), {"trials=2", "trials=3"}).base().trials, 3);
  EXPECT_EQ(load_experiment(smoke(), {"trials=3", "trials=2"}).base().trials, 2);
}

TEST(Inputs, ASetOnTheCommandLineWinsOverTheProfile) {
  // authors_code sets the trace floor to 0 (the code has none); a --set of the same key,
  // before or after the profile's, keeps the command line's value at every scale.
  for (const auto& sets : {std::vector<std::string>{"profile=authors_code", "params.trace_floor=0.5"},
                           std::vector<std::string>{"params.trace_floor=0.5", "profile=authors_code"}}) {
    const Experiment e = load_experiment(smoke(), sets);
    ASSERT_FALSE(e.base().scales.empty());
    for (const auto& scale : e.base().scales) EXPECT_EQ(scale.params.trace_floor, 0.5);
    EXPECT_EQ(e.base().params.scale_cooldown, model::ScaleCooldown::as_coded);  // the rest of the profile
    // The result file's record of the variant names both, the command line's set last.
    EXPECT_EQ(e.variants[0].overrides, "{profile: authors_code, params.trace_floor: 0.5}");
  }
  for (const auto& scale : load_experiment(smoke(), {"profile=authors_code"}).base().scales)
    EXPECT_EQ(scale.params.trace_floor, 0.0);
  // Without a profile too, a set is recorded; the experiment's own keys (its seeds,
  // output, profile) and its tasks (trials, the name), every variant's alike, are not a
  // configuration's, and are recorded elsewhere: the tasks do change.
  const Experiment plain =
      load_experiment(smoke(), {"params.d_safe=0.8", "seed=3", "output=x.h5", "trials=4", "name=other"});
  EXPECT_EQ(plain.variants[0].overrides, "{params.d_safe: 0.8}");
  EXPECT_EQ(plain.base().trials, 4);
  EXPECT_EQ(plain.base().name, "other");
  EXPECT_EQ(load_experiment(smoke()).variants[0].overrides, "{}");
}

TEST(Inputs, ASetOfOneScaleWorksInAFileThatListsNoScales) {
  // The smoke experiment lists no scales (msnav's three). A --set of one scale by name
  // changes that scale alone, as the same set in a variant or a profile does; before,
  // the set made `scales` a map, and the file was refused.
  const Experiment plain = load_experiment(smoke());
  const Experiment set = load_experiment(smoke(), {"scales.medium.place_cells=500"});
  ASSERT_EQ(set.base().scales.size(), plain.base().scales.size());
  for (const auto& scale : set.base().scales)
    EXPECT_EQ(scale.params.place_cells, scale.name == "medium" ? 500 : plain.base().scale(scale.name).params.place_cells);
  EXPECT_EQ(set.variants[0].overrides, "{scales.medium.place_cells: 500}");
  // With a profile (which sets the medium scale itself), the command line's value wins.
  const Experiment both = load_experiment(smoke(), {"profile=authors_code", "scales.medium.place_cells=500"});
  EXPECT_EQ(both.base().scale("medium").params.place_cells, 500);
  EXPECT_EQ(config_error({"scales.huge.place_cells=500"}), "--set: scales.huge.place_cells: no entry named 'huge' in that list");
  // A variant's set of an unknown scale is refused, naming the file and the variant;
  // before, the set went to a detached node and the variant ran unchanged.
  const fs::path file = scratch_dir() / "unknown_scale.yaml";
  {
    std::ofstream(file) << "name: s\nkind: path_efficiency\nworlds: [" << test::source_path("worlds/env1_open.yaml")
                        << "]\nstrategies: [medium]\ntrials: 1\nseed: 1\nmapping: {oja_hours: 0.1, adjacency_hours: 0.1}\n"
                        << "time_limit_minutes: 1\n"
                        << "variants:\n  - {name: base}\n  - {name: wide, set: {scales.huge.place_cells: 9}}\n";
  }
  try {
    load_experiment(file.string());
    ADD_FAILURE() << "accepted";
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()), file.string() + ": variants.wide.set: scales.huge.place_cells: no entry named "
                                                      "'huge' in that list");
  }
}

TEST(Inputs, AParameterAddedLaterIsNamedOnlyWhenSet) {
  // loop_detector and trial_learning came after result files existed: at its default the
  // resolved config does not name one (so those files' configs and hashes still hold);
  // set, it is named, changes the hash, and, acting only after mapping, keeps the
  // mapping key.
  const Experiment plain = load_experiment(smoke());
  for (const auto& [name, value, fallback] : {std::tuple<std::string, std::string, std::string>{
                                                  "loop_detector", "as_coded", "decisions"},
                                              {"trial_learning", "oja_and_adjacency", "frozen"}}) {
    SCOPED_TRACE(name);
    const Experiment set = load_experiment(smoke(), {"params." + name + "=" + value});
    EXPECT_EQ(plain.base().resolved_yaml.find(name), std::string::npos);
    EXPECT_NE(set.base().resolved_yaml.find(name + ": " + value), std::string::npos);
    EXPECT_NE(plain.base().hash, set.base().hash);
    EXPECT_EQ(plain.base().mapping_key, set.base().mapping_key);
    EXPECT_EQ(load_experiment(smoke(), {"params." + name + "=" + fallback}).base().hash, plain.base().hash);
    EXPECT_NE(config_error({"params." + name + "=sometimes"}).find(name), std::string::npos);
  }
}

TEST(Inputs, InputFilesMustBeSmallYamlFiles) {
  const fs::path dir = scratch_dir();
  // A directory, by a YAML name.
  fs::create_directories(dir / "folder.yaml");
  std::string out = refusal("world check " + (dir / "folder.yaml").string());
  EXPECT_NE(out.find((dir / "folder.yaml").string() + ": the file is a directory, not a file"), std::string::npos) << out;
  out = refusal("run " + (dir / "folder.yaml").string() + " --quiet");
  EXPECT_NE(out.find("the file is a directory, not a file"), std::string::npos) << out;
  // /dev/zero is refused at once, not read for ever (were it read, ctest's time-out of
  // the test would end it, and fail it).
  out = refusal("world check /dev/zero");
  EXPECT_NE(out.find("/dev/zero: the file is not a YAML file (the name must end in .yaml or .yml)"), std::string::npos) << out;
  out = refusal("run " + smoke() + " --quiet --set 'worlds=[/dev/zero]'");
  EXPECT_NE(out.find("world file '/dev/zero' is not a YAML file"), std::string::npos) << out;
  // A YAML name over the cap: refused after reading 16 MiB, never parsed.
  const fs::path big = dir / "big.yaml";
  fs::remove(big);
  { std::ofstream(big) << "name: big\n"; }
  fs::resize_file(big, (16u << 20) + 1);
  out = refusal("world check " + big.string());
  EXPECT_NE(out.find(big.string() + ": the file is larger than 16 MiB, the cap on an input file"), std::string::npos) << out;
  fs::remove_all(dir);
}

// A file that is not YAML is never read, so no error can quote it.
TEST(Inputs, AFileThatIsNotYamlIsNeverQuoted) {
  const fs::path dir = scratch_dir();
  const fs::path secret = dir / "secret";
  { std::ofstream(secret) << "hunter2: the password\n"; }
  std::string out = refusal("run " + smoke() + " --quiet --set 'worlds=[" + secret.string() + "]'");
  EXPECT_EQ(out.find("hunter2"), std::string::npos) << out;
  EXPECT_NE(out.find("worlds[0] (from --set worlds=[" + secret.string() + "]): world file '" + secret.string() +
                     "' is not a YAML file"),
            std::string::npos)
      << out;
  out = refusal("world check " + secret.string());
  EXPECT_EQ(out.find("hunter2"), std::string::npos) << out;
  out = refusal("run " + smoke() + " --quiet --set 'worlds=[/etc/shadow]'");
  EXPECT_EQ(out.find("root"), std::string::npos) << out;
  EXPECT_NE(out.find("is not a YAML file"), std::string::npos) << out;
  fs::remove_all(dir);
}

TEST(Inputs, CommandLineNumbersAreFiniteDecimals) {
  const std::string world = test::source_path("worlds/env1_open.yaml");
  for (const char* pose : {"nan,0,0", "0,inf,0", "0,0,0x10", "1,2", "1,2,3,4", "1,,2"}) {
    const std::string out = refusal("scan " + world + " --pose " + pose);
    EXPECT_NE(out.find("--pose: expected X,Y,HEADING_DEG (finite decimal numbers), got '" + std::string(pose) + "'"),
              std::string::npos)
        << out;
  }
  std::string out = refusal("config " + smoke() + " --shard 0x1/2");
  EXPECT_NE(out.find("--shard: expected K/N"), std::string::npos) << out;
  // (CLI11 adds its "Run with --help" line to an option's error.)
  EXPECT_EQ(test::run_command(msnav() + " run " + smoke() + " --quiet --progress-every nan", &out), 2) << out;
  EXPECT_NE(out.find("--progress-every: expected a positive decimal number of seconds, got 'nan'"), std::string::npos) << out;
}

TEST(Inputs, AnOutputOrJournalThatIsADirectoryIsRefusedUpFront) {
  const fs::path dir = scratch_dir();
  const fs::path out_file = dir / "r.h5";
  fs::create_directories(out_file.string() + ".journal");
  std::string out = refusal("run " + smoke() + " --quiet --out " + out_file.string());
  EXPECT_NE(out.find(out_file.string() + ".journal: is a directory, not a file: choose another --out"), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(out_file));
  fs::remove_all(out_file.string() + ".journal");
  fs::create_directories(out_file);
  out = refusal("run " + smoke() + " --quiet --out " + out_file.string());
  EXPECT_NE(out.find(out_file.string() + ": is a directory, not a file"), std::string::npos) << out;
  fs::remove_all(out_file);
  { std::ofstream(dir / "plain") << "x"; }
  out = refusal("run " + smoke() + " --quiet --out " + (dir / "plain" / "r.h5").string());
  EXPECT_NE(out.find("is a file, not a directory"), std::string::npos) << out;
  fs::remove_all(dir);
}

// Smoke: scales of 2000, 500 and 250 cells, 50 BVC distances (400 BVCs), maps at
// 0.5 m in 20 x 20 m (1600 points), discovery limit 600 min at 0.192 s a step.
TEST(Inputs, ConfigPrintsTheMemoryEstimate) {
  std::string out;
  ASSERT_EQ(test::run_command(msnav() + " config " + smoke(), &out), 0) << out;
  // weights 4 (n 400 + 2 n^2 + 2 n) summed: 38922000 B; maps 4 (n + 1) 1600 summed: 17619200 B;
  // trajectory 13 x 187500 = 2437500 B.
  EXPECT_NE(out.find("# memory: about 56.2 MiB per task (model weights 37.1 MiB, one map set 16.8 MiB, one trajectory 2.3 MiB)\n"),
            std::string::npos)
      << out;
  const MemoryEstimate m = estimate_memory(load_experiment(smoke()).base());
  EXPECT_DOUBLE_EQ(m.weights, 38922000.0);
  EXPECT_DOUBLE_EQ(m.maps, 17619200.0);
  EXPECT_DOUBLE_EQ(m.trajectory, 2437500.0);
  // With the decisions kept: a decision every 10 steps at most, 18750, of 5 + 16 x 3 floats.
  const MemoryEstimate d = estimate_memory(load_experiment(smoke(), {"decisions=true"}).base());
  EXPECT_DOUBLE_EQ(d.trajectory, 2437500.0 + 18750.0 * 4 * (5 + 16 * 3));
  EXPECT_DOUBLE_EQ(d.weights, m.weights);
  // A trial that learns holds its own copy of the mapped weights beside them.
  const auto learning = estimate_memory(load_experiment(smoke(), {"params.trial_learning=oja_and_adjacency"}).base());
  EXPECT_DOUBLE_EQ(learning.weights, 2 * 38922000.0);
  // (A task beyond the machine's memory: fixture memory_beyond_machine.yaml.)
}

// r_w = 1e300 (inf as a float) overflows the Oja rule in mapping phase A: the tasks fail, their rows say why and name
// the variant's parameters, and msnav exits 1 (failed tasks), not with NaN results.
TEST(Inputs, ParametersThatOverflowTheModelFailTheTask) {
  const fs::path out = scratch_dir() / "overflow.h5";
  fs::remove(out);
  fs::remove(out.string() + ".journal");
  std::string log;
  const std::string args = " --quiet --set mapping.oja_hours=0.05 --set mapping.adjacency_hours=0.05 "
                           "--set time_limit_minutes=4 --set maps.resolution=1.0 --set params.r_w=1e300 --out ";
  EXPECT_EQ(test::run_command(msnav() + " run " + smoke() + args + out.string(), &log), 1) << log;
  ASSERT_TRUE(fs::exists(out)) << log;
  const auto rows = read_rows(out.string(), false);
  ASSERT_EQ(rows.size(), 8u);  // 2 worlds x 2 strategies x 2 trials
  for (const auto& r : rows) {
    EXPECT_TRUE(r.failed);
    EXPECT_EQ(r.error.rfind("mapping failed: the model's place-cell ", 0), 0u) << r.error;
    EXPECT_NE(r.error.find("are not finite after"), std::string::npos) << r.error;
    EXPECT_NE(r.error.find("(variant default; parameters not at their defaults: r_w=1.0e+300)"), std::string::npos)
        << r.error;  // the value as msnav config prints it
  }
  fs::remove_all(out.parent_path());
}

}  // namespace
}  // namespace msnav
