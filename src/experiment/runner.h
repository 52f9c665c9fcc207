#pragma once
// Runs an experiment: the task list (or one shard of it) fanned out over TBB
// workers, every finished trial journaled at once, the result file written
// through a temporary and renamed when complete. Re-running resumes.
#include <string>
#include <vector>

#include "experiment/experiment_config.h"

namespace msnav {

struct RunOptions {
  std::string out;   // empty: the experiment's output (with a shard suffix when sharded)
  int threads = 0;   // 0: the machine's cores
  int shard_index = 0;
  int shard_count = 1;
  bool quiet = false;
  double progress_seconds = 30.0;  // between progress lines when standard error is not a terminal
  std::string command_line;        // recorded in the result file
  std::vector<std::string> networks;  // network files (msnav map) to use instead of mapping
};

// Returns the exit code: 0 all finished, 1 some task failed, 130 interrupted.
int run_experiment(const Experiment& experiment, const RunOptions& options);

struct MapOptions {
  std::string out;  // the network file
  int threads = 0;  // 0: the machine's cores
  int shard_index = 0;
  int shard_count = 1;
  bool quiet = false;
  double progress_seconds = 30.0;  // between progress lines when standard error is not a terminal
  std::string command_line;        // recorded in the network file
};

// Maps every distinct mapping of a path-efficiency experiment (or a contiguous slice of
// them when sharded) in parallel and saves the networks to one file, written through a
// temporary. Returns 0 written (or already there), 1 a mapping failed (nothing is
// written), 130 interrupted. Throws ConfigError for a policy-learning experiment.
int map_experiment(const Experiment& experiment, const MapOptions& options);

// The output path a run writes to (--out, else the experiment's output with a shard
// suffix when sharded); throws ConfigError when neither names a file.
std::string output_path(const Experiment& experiment, const RunOptions& options);

}  // namespace msnav
