#pragma once
// The task list of an experiment and the seeds of its tasks. A task is one trial
// (path efficiency) or one run of episodes (policy learning) of one variant, root
// seed, world and strategy. Its seed depends on the root seed and on what names the
// task, never on the variant: every variant meets the same random draws.
#include <cstdint>
#include <string>
#include <vector>

#include "experiment/experiment_config.h"
#include "experiment/results.h"

namespace msnav {

struct Task {
  int id = 0;
  int variant = 0;
  int seed_index = 0;  // into Experiment::root_seeds
  int world = 0;
  int strategy = 0;
  int run = 0;
  int trial = 0;  // -1 for a policy-learning run (all its episodes)
  std::uint64_t seed = 0;
};

// Root seed, then world, variant, strategy and trial (or run): a contiguous slice
// holds the variants of one world and seed together, so they share its mappings.
std::vector<Task> all_tasks(const Experiment& e);

std::uint64_t task_seed(std::uint64_t root_seed, const std::string& experiment, const std::string& world,
                        const std::string& strategy, int run, int trial);
std::uint64_t mapping_seed(std::uint64_t root_seed, const std::string& experiment, const std::string& world);
// Attempt 0 is the task seed itself; a replacement attempt a > 0 draws afresh.
std::uint64_t attempt_seed(std::uint64_t seed, int attempt);

// A row naming the task, its index (trial or episode) and attempt, results empty.
TrialRow make_row(const Experiment& e, const Task& t, int index, int attempt);

// One distinct mapping of a path-efficiency experiment: a world mapped for a root
// seed under one mapping key. `variant` is the first variant (in config order) with
// that key; every variant with the same key uses its network.
struct Mapping {
  int variant = 0;
  int seed_index = 0;
  int world = 0;
};

// Every distinct mapping in task order (root seed, world, variant); none for policy
// learning. The mapping a task uses, and the mappings a set of tasks uses.
std::vector<Mapping> all_mappings(const Experiment& e);
Mapping mapping_of(const Experiment& e, const Task& t);
std::vector<Mapping> mappings_of(const Experiment& e, const std::vector<Task>& tasks);

// Where the maps of a mapped world are stored: under the first variant (in config
// order) that shares the mapping; the others link to it (map_links).
std::string mapping_map_path(const Experiment& e, int variant, int seed_index, int world);
std::vector<std::pair<std::string, std::string>> mapping_map_links(const Experiment& e);

}  // namespace msnav
