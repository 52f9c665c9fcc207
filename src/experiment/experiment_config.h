#pragma once
// An experiment as a YAML file (schema: docs/experiments.md): validated, with
// `--set key=value` overrides applied, resolved into one canonical text whose hash
// identifies the experiment (shards and resumed runs must match it).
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
  std::uint64_t seed = 0;
  std::string output;  // resolved path
  double map_resolution = 0.25;
  bool maps = true;
  std::vector<int> map_episodes{0, 5, 50};
  sim::RobotParams robot;

  std::string resolved_yaml;  // canonical text, output excluded
  std::string hash;           // hex digest of resolved_yaml and the worlds' texts

  const model::ScaleSpec& scale(const std::string& name) const;
  int scale_index(const std::string& name) const;
};

// Loads, applies overrides ("key.sub=value", value parsed as YAML) and validates.
ExperimentConfig load_experiment(const std::string& file, const std::vector<std::string>& overrides = {});

const char* kind_name(ExperimentKind kind);
std::string hex64(std::uint64_t v);

}  // namespace msnav
