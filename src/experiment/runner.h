#pragma once
// Runs an experiment: the task list (or one shard of it) fanned out over TBB
// workers, every finished trial journaled at once, the result file written
// through a temporary and renamed when complete. Re-running resumes.
#include <string>

#include "experiment/experiment_config.h"

namespace msnav {

struct RunOptions {
  std::string out;   // empty: the experiment's output (with a shard suffix when sharded)
  int threads = 0;   // 0: the machine's cores
  int shard_index = 0;
  int shard_count = 1;
  bool quiet = false;
};

// Returns the exit code: 0 all finished, 1 some task failed, 130 interrupted.
int run_experiment(const ExperimentConfig& config, const RunOptions& options);

// The output path a run writes to.
std::string output_path(const ExperimentConfig& config, const RunOptions& options);

// Seeds: one root seed, hashed with everything that names a task.
std::uint64_t task_seed(const ExperimentConfig& c, const std::string& world, const std::string& strategy, int run, int trial);
std::uint64_t mapping_seed(const ExperimentConfig& c, const std::string& world);

}  // namespace msnav
