#pragma once
// An experiment as a YAML file (schema: docs/experiments.md): validated, with
// `--set key=value` overrides applied, resolved into one canonical text whose hash
// identifies the experiment (shards and resumed runs must match it).
//
// An experiment has two dimensions beyond its tasks: variants (each a set of
// overrides of the base file, giving one complete ExperimentConfig) and root seeds.
// Every variant x root seed runs the same task list with the same task seeds.
#include <cstdint>
#include <string>
#include <vector>

#include "model/params.h"
#include "sim/simulation.h"
#include "sim/world_spec.h"

namespace msnav {

enum class ExperimentKind { path_efficiency, policy_learning };

struct WorldEntry {
  std::string path;  // as written in the experiment, relative to it
  std::string file;  // resolved path
  std::string text;  // the world file's contents
  sim::WorldSpec spec;
};

// One variant's complete configuration: everything a task needs but its seeds.
struct ExperimentConfig {
  std::string file;  // the experiment file
  std::string name;
  ExperimentKind kind = ExperimentKind::path_efficiency;
  std::vector<WorldEntry> worlds;
  std::vector<model::StrategySpec> strategies;
  std::vector<model::ScaleSpec> scales;
  model::ModelParams params;  // global parameters (behaviour; base of every scale)
  int trials = 0;             // path efficiency
  int runs = 0;               // policy learning
  int episodes = 0;
  double oja_hours = 0.0;
  double adjacency_hours = 0.0;
  double time_limit_minutes = 120.0;
  double discovery_limit_minutes = 600.0;  // cap on goal discovery / episode 0
  double map_resolution = 0.25;
  bool maps = true;
  std::vector<int> map_episodes{0, 5, 50};
  // Whether each trial's path (x, y, heading, dominant scale a step) is kept; without
  // it a result file holds the /trials table only (docs/experiments.md, Trajectories).
  bool trajectories = true;
  // Whether each trial also keeps its decisions (every exploitation decision's Q values
  // and predictions per scale, docs/results-format.md); needs trajectories.
  bool decisions = false;
  sim::RobotParams robot;

  std::string resolved_yaml;  // canonical text of this variant
  std::string hash;           // hex digest of resolved_yaml and the worlds' texts
  std::string mapping_key;    // equal for variants whose mapping phases are identical
  // Per world: equal for mappings one saved network serves (docs/results-format.md):
  // the mapping key without the map settings and the other worlds.
  std::vector<std::string> network_keys;

  const model::ScaleSpec& scale(const std::string& name) const;
  int scale_index(const std::string& name) const;
};

struct Variant {
  std::string name;
  std::string overrides;  // the variant's overrides as YAML (a flow mapping), "{}" for none
  ExperimentConfig config;
};

struct Experiment {
  std::string file;
  std::string name;
  ExperimentKind kind = ExperimentKind::path_efficiency;
  std::vector<std::uint64_t> root_seeds;
  std::vector<Variant> variants;  // at least one
  std::string output;             // resolved path ("" when the file names none)

  std::string resolved_yaml;  // canonical text of the whole experiment, output excluded
  std::string hash;           // hex digest of resolved_yaml and the worlds' texts

  // The first variant's configuration: worlds, strategies and counts are the same in all.
  const ExperimentConfig& base() const { return variants.front().config; }
  int variant_index(const std::string& name) const;
};

// Loads, applies overrides ("key.sub=value", value parsed as YAML) and validates.
Experiment load_experiment(const std::string& file, const std::vector<std::string>& overrides = {});

// The one rule for every name that reaches a results file (experiment, world,
// strategy, scale, variant): 1 to 63 letters, digits, '_' or '-', starting with a
// letter or digit. Returns an empty string when `name` follows it, else why not.
std::string name_rule_violation(const std::string& name);

const char* kind_name(ExperimentKind kind);
std::string hex64(std::uint64_t v);

}  // namespace msnav
