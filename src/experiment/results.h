#pragma once
// The results of an experiment: its rows (one per trial or episode, with the
// trajectory), its maps, and the HDF5 file that holds them (docs/results-format.md).
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "experiment/experiment_config.h"
#include "experiment/maps.h"

namespace msnav {

constexpr int kFormatVersion = 1;

struct TrialRow {
  std::string experiment, world, strategy;
  std::int32_t run = 0;
  std::int32_t index = 0;
  std::uint64_t seed = 0;
  std::int64_t steps = 0;
  bool reached_goal = false;
  bool timed_out = false;
  double sim_time_s = 0.0;
  double wall_time_s = 0.0;
  bool failed = false;
  std::string error;
  std::vector<float> trajectory;       // N x 3
  std::vector<std::int8_t> dominant;   // N
};

// Identifies the file's experiment and which slice of it the file holds.
struct ResultHeader {
  std::string kind, experiment, config_yaml, config_hash;
  std::vector<std::string> scale_names, strategy_names, world_names;
  std::int64_t task_count = 0;
  int shard_index = 0;
  int shard_count = 1;
};

ResultHeader make_header(const ExperimentConfig& config, int shard_index, int shard_count, std::int64_t task_count);

// The group of a row: /<experiment>/<world>/<strategy>/run_<r>/trial_<i> (episode_<i>).
std::string trial_group(const ResultHeader& h, const TrialRow& row);

// Rows in file order: by world, strategy (header order), run, index.
void sort_rows(const ResultHeader& h, std::vector<TrialRow>& rows);

// Writes a complete file at `path` (the caller writes to a temporary and renames).
void write_result_file(const std::string& path, const ResultHeader& header, const ExperimentConfig* config,
                       const std::vector<TrialRow>& rows, const std::vector<MapSet>& maps);

// Reading: the header (validating that the file is msnav's) and the /trials table.
ResultHeader read_header(const std::string& path);
std::vector<TrialRow> read_rows(const std::string& path, bool with_trajectories);

// Merges shard files into one equal to the unsharded run.
void merge_results(const std::string& out, const std::vector<std::string>& shards);

// Writes `path` through a temporary in the same directory, renamed when complete.
template <typename Fn>
void write_atomically(const std::string& path, Fn&& write);
void rename_into_place(const std::string& tmp, const std::string& path);
std::string temporary_path(const std::string& path);

template <typename Fn>
void write_atomically(const std::string& path, Fn&& write) {
  const std::string tmp = temporary_path(path);
  try {
    write(tmp);
  } catch (...) {
    std::remove(tmp.c_str());
    throw;
  }
  rename_into_place(tmp, path);
}

}  // namespace msnav
