#include "app/commands.h"

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "common/angles.h"
#include "common/numbers.h"
#include "experiment/config_error.h"
#include "experiment/experiment_config.h"
#include "experiment/limits.h"
#include "experiment/output_file.h"
#include "experiment/profiles.h"
#include "experiment/results.h"
#include "experiment/runner.h"
#include "experiment/tasks.h"
#include "experiment/world_file.h"
#include "sim/simulation.h"

namespace msnav::app {

namespace {

struct Options {
  std::string world;
  std::string pose;
  std::string experiment;
  std::string out;
  int threads = 0;
  std::string shard;
  std::vector<std::string> sets;
  bool quiet = false;
  double progress_seconds = 30.0;
  bool output_only = false;
  std::string merge_out;
  std::string profile;
  std::vector<std::string> merge_inputs;
  bool any_build = false;
  std::vector<std::string> networks;
  bool count_only = false;
};
Options opts;
std::string command_line;
std::map<const CLI::App*, std::function<int()>> actions;

sim::Pose2 parse_pose(const std::string& text) {
  std::stringstream in(text);
  std::vector<double> v;
  std::string item;
  while (std::getline(in, item, ',')) {
    const auto number = parse_decimal_number(item);
    if (!number) throw ConfigError("--pose", "", "expected X,Y,HEADING_DEG (finite decimal numbers), got '" + text + "'");
    v.push_back(*number);
  }
  if (v.size() != 3) throw ConfigError("--pose", "", "expected X,Y,HEADING_DEG (finite decimal numbers), got '" + text + "'");
  return {v[0], v[1], deg_to_rad(v[2])};
}

int cmd_scan() {
  const sim::WorldSpec world = load_world(opts.world);
  const sim::Pose2 pose = parse_pose(opts.pose);
  if (sim::point_blocked(world, pose.x, pose.y))
    throw ConfigError("--pose", "", "the pose is outside the arena or inside a wall of " + opts.world);
  sim::Simulation simulation(world, sim::RobotParams{});
  simulation.place(pose);
  std::vector<double> ranges(simulation.rangefinder().beams());
  simulation.scan(ranges);
  for (int j = 0; j < static_cast<int>(ranges.size()); ++j)
    std::printf("%.9f %.9f\n", simulation.rangefinder().beam_angle(j), ranges[j]);
  return 0;
}

int cmd_world_check() {
  const sim::WorldSpec world = load_world(opts.world);
  std::printf("ok %s\n", world_summary(world).c_str());
  return 0;
}

// "K/N", or "N" with K from SLURM_ARRAY_TASK_ID.
void parse_shard(const std::string& text, RunOptions& o) {
  auto bad = [&] { throw ConfigError("--shard", "", "expected K/N with 0 <= K < N (or N, with K from SLURM_ARRAY_TASK_ID), got '" + text + "'"); };
  auto to_int = [&](const std::string& s) {
    const auto v = parse_decimal_integer(s, 0, 1000000);
    if (!v) bad();
    return static_cast<int>(*v);
  };
  const auto slash = text.find('/');
  if (slash == std::string::npos) {
    const char* env = std::getenv("SLURM_ARRAY_TASK_ID");
    if (!env) throw ConfigError("--shard", "", "'" + text + "' gives no K and SLURM_ARRAY_TASK_ID is not set");
    o.shard_index = to_int(env);
    o.shard_count = to_int(text);
  } else {
    o.shard_index = to_int(text.substr(0, slash));
    o.shard_count = to_int(text.substr(slash + 1));
  }
  if (o.shard_count < 1 || o.shard_index < 0 || o.shard_index >= o.shard_count) bad();
}

// The result file, its journal and its folder must be able to be what they are: a
// directory in the way is refused up front, not met by the writer.
void check_output_path(const std::string& out) {
  namespace fs = std::filesystem;
  std::error_code ec;  // (a path that cannot be examined is left to the writer's own error)
  // "newdir/" names a folder, not a file: refused before anything is created.
  if (!out.empty() && out.back() == '/')
    throw ConfigError(out, "", "names a directory, not a file: give the result file's name (e.g. " + out + "result.h5)");
  for (const std::string& p : {out, out + ".journal", lock_path(out)})
    if (fs::is_directory(p, ec)) throw ConfigError(p, "", "is a directory, not a file: choose another --out");
  const fs::path parent = fs::path(out).parent_path();
  for (fs::path p = parent; !p.empty(); p = p.parent_path()) {
    if (fs::exists(p, ec) && !fs::is_directory(p, ec))
      throw ConfigError(out, "", "cannot be written: " + p.string() + " is a file, not a directory");
    if (p == p.parent_path()) break;
  }
}

int cmd_run() {
  const Experiment config = load_experiment(opts.experiment, opts.sets);
  RunOptions o;
  o.command_line = command_line;
  o.out = opts.out;
  o.threads = opts.threads;
  o.quiet = opts.quiet;
  o.progress_seconds = opts.progress_seconds;
  if (!opts.shard.empty()) parse_shard(opts.shard, o);
  o.networks = opts.networks;
  check_output_path(output_path(config, o));
  return run_experiment(config, o);
}

int cmd_map() {
  const Experiment config = load_experiment(opts.experiment, opts.sets);
  if (opts.count_only) {
    std::printf("%zu\n", all_mappings(config).size());
    return 0;
  }
  MapOptions o;
  o.command_line = command_line;
  o.out = opts.out;
  o.threads = opts.threads;
  o.quiet = opts.quiet;
  o.progress_seconds = opts.progress_seconds;
  if (!opts.shard.empty()) {
    RunOptions shard;
    parse_shard(opts.shard, shard);
    o.shard_index = shard.shard_index;
    o.shard_count = shard.shard_count;
  }
  if (!opts.out.empty()) check_output_path(opts.out);
  return map_experiment(config, o);
}

int cmd_config() {
  const Experiment config = load_experiment(opts.experiment, opts.sets);
  RunOptions o;
  o.out = opts.out;
  if (!opts.shard.empty()) parse_shard(opts.shard, o);
  if (opts.output_only) {
    std::printf("%s\n", output_path(config, o).c_str());
  } else {
    const std::string out = config.output.empty() && o.out.empty() ? "(none: give --out)" : output_path(config, o);
    std::printf("# config_hash: %s\n# output: %s\n# memory: about %s\n%s", config.hash.c_str(), out.c_str(),
                describe(estimate_memory(config)).c_str(), config.resolved_yaml.c_str());
  }
  return 0;
}

int cmd_profile() {
  if (!opts.profile.empty() && !find_profile(opts.profile)) {
    std::string list;
    for (const auto& p : profiles()) list += (list.empty() ? "" : ", ") + p.name;
    throw ConfigError("profile", opts.profile, "no such profile (known: " + list + ")");
  }
  std::printf("%s", profiles_yaml(opts.profile).c_str());
  return 0;
}

int cmd_merge() {
  check_output_path(opts.merge_out);
  const std::filesystem::path parent = std::filesystem::path(opts.merge_out).parent_path();
  if (!parent.empty()) std::filesystem::create_directories(parent);
  if (merge_results(opts.merge_out, opts.merge_inputs, opts.any_build))
    std::printf("merged %zu shards into %s\n", opts.merge_inputs.size(), opts.merge_out.c_str());
  return 0;
}

// The options run and map share: the experiment, its output, threads, shard, --set.
void add_experiment_options(CLI::App* command, const char* out_help, const char* shard_help) {
  command->add_option("experiment", opts.experiment, "Experiment YAML file")->required();
  command->add_option("--out", opts.out, out_help);
  command->add_option("--threads", opts.threads, "Worker threads (default: the machine's cores)")
      ->check(CLI::Range(1, 1024));
  command->add_option("--shard", opts.shard, shard_help);
  command->add_option("--set", opts.sets, "Override a key of the experiment: key=value (dotted, e.g. params.d_safe=0.8)");
  command->add_flag("--quiet", opts.quiet, "No progress output");
  command->add_option("--progress-every", opts.progress_seconds,
                      "Seconds between progress lines when standard error is not a terminal (default 30)")
      ->check(CLI::Validator(
          [](std::string& text) {
            const auto v = parse_decimal_number(text);
            return v && *v > 0 ? std::string() : "expected a positive decimal number of seconds, got '" + text + "'";
          },
          "SECONDS"));
}

}  // namespace

void register_commands(CLI::App& app) {
  CLI::App* scan = app.add_subcommand("scan", "Print the 720 ranges of a scan at a pose: 'angle_rad range_m' per beam");
  scan->add_option("world", opts.world, "World YAML file")->required();
  scan->add_option("--pose", opts.pose, "X,Y,HEADING_DEG")->required();
  actions[scan] = cmd_scan;

  CLI::App* world = app.add_subcommand("world", "World files");
  world->require_subcommand(1);
  CLI::App* check = world->add_subcommand("check", "Validate a world file and print a one-line summary");
  check->add_option("world", opts.world, "World YAML file")->required();
  actions[check] = cmd_world_check;

  CLI::App* run = app.add_subcommand("run", "Run an experiment (resumes an interrupted run of the same command)");
  add_experiment_options(run, "Result file (default: the experiment's output)",
                         "Run slice K of N (K/N, 0-based; or N with K from SLURM_ARRAY_TASK_ID)");
  run->add_option("--networks", opts.networks,
                  "Use the networks saved by msnav map instead of mapping (repeatable: one file per map shard)");
  actions[run] = cmd_run;

  CLI::App* map = app.add_subcommand(
      "map", "Run the mapping phases of a path-efficiency experiment and save the learned networks (for run --networks)");
  add_experiment_options(map, "Network file to write",
                         "Map slice K of N of the distinct mappings (K/N, or N with K from SLURM_ARRAY_TASK_ID)");
  map->add_flag("--count", opts.count_only, "Print the number of distinct mappings (world x root seed x mapping) and exit");
  actions[map] = cmd_map;

  CLI::App* config = app.add_subcommand("config", "Validate an experiment and print it fully resolved");
  config->add_option("experiment", opts.experiment, "Experiment YAML file")->required();
  config->add_option("--set", opts.sets, "Override a key, as for run");
  config->add_option("--out", opts.out, "As for run");
  config->add_option("--shard", opts.shard, "As for run");
  config->add_flag("--output-path", opts.output_only, "Print only the result file's path");
  actions[config] = cmd_config;

  CLI::App* profile = app.add_subcommand("profile", "Print the named profiles (or one) and the overrides of each choice, as YAML");
  profile->add_option("name", opts.profile, "Profile name (default: all)");
  actions[profile] = cmd_profile;

  CLI::App* merge = app.add_subcommand("merge", "Merge the shard files of one experiment into one result file");
  merge->add_option("out", opts.merge_out, "Merged result file")->required();
  merge->add_option("shards", opts.merge_inputs, "Shard files")->required();
  merge->add_flag("--any-build", opts.any_build,
                  "Merge shards computed by builds of different numerics (the file's numerics attribute says so)");
  actions[merge] = cmd_merge;
}

void set_command_line(int argc, char** argv) {
  command_line.clear();
  for (int i = 0; i < argc; ++i) command_line += (i ? " " : "") + std::string(argv[i]);
}

int run_selected(CLI::App& app) {
  for (auto& [sub, action] : actions) {
    if (sub->parsed()) return action();
  }
  std::fprintf(stderr, "%s", app.help().c_str());
  return 2;
}

}  // namespace msnav::app
