#pragma once
// The results of an experiment: its rows (one per trial or episode, with the
// trajectory), its maps, and the HDF5 file that holds them (docs/results-format.md).
#include <cstdint>
#include <map>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "experiment/experiment_config.h"
#include "experiment/maps.h"

namespace msnav {

constexpr int kFormatVersion = 2;

struct TrialRow {
  std::string experiment, variant, world, strategy;
  std::uint64_t root_seed = 0;
  std::int32_t run = 0;
  std::int32_t index = 0;
  std::int32_t attempt = 0;   // 0, or the number of the replacement of a timed-out trial
  bool replaced = false;      // a timed-out attempt that a later attempt superseded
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
struct VariantRecord {
  std::string name, overrides, config_yaml, config_hash;
};

struct ResultHeader {
  std::string kind, experiment, config_yaml, config_hash;
  std::vector<std::string> scale_names, strategy_names, world_names, variant_names;
  std::vector<std::uint64_t> root_seeds;
  std::vector<VariantRecord> variants;
  std::int64_t task_count = 0;
  int shard_index = 0;
  int shard_count = 1;
  // The build that computed the rows (numerics_fingerprint()); empty in files written
  // before it was recorded. The command line and thread count of the run.
  std::string numerics, command_line;
  std::int64_t threads = 0;
};

// The compiler, its version, the build type, the instruction-set level and Eigen's
// vector instructions. The place layer is chaotic: builds whose fingerprints differ
// give different trajectories for the same config and seed.
std::string numerics_fingerprint();

ResultHeader make_header(const Experiment& experiment, int shard_index, int shard_count, std::int64_t task_count);

// The group of a row: /<experiment>/<variant>/seed_<root>/<world>/<strategy>/run_<r>/
// trial_<i> (episode_<i>), with _attempt_<a> for a replacement attempt.
std::string trial_group(const ResultHeader& h, const TrialRow& row);

// The identity of a row, and rows in file order: by variant, root seed (header
// order), world, strategy (header order), run, index, attempt.
using RowKey = std::tuple<std::string, std::uint64_t, std::string, std::string, int, int, int>;
RowKey key_of(const TrialRow& r);
void sort_rows(const ResultHeader& h, std::vector<TrialRow>& rows);

// Writes a complete file at `path` (the caller writes to a temporary and renames).
// `links`: soft links under /maps (path, target), for variants sharing a mapping.
void write_result_file(const std::string& path, const ResultHeader& header, const Experiment* experiment,
                       const std::vector<TrialRow>& rows, const std::vector<MapSet>& maps,
                       const std::vector<std::pair<std::string, std::string>>& links = {});

// Reading: the header (validating that the file is msnav's) and the /trials table.
ResultHeader read_header(const std::string& path);
std::vector<TrialRow> read_rows(const std::string& path, bool with_trajectories);

// Merges shard files into one equal to the unsharded run.
// Refuses shards computed by builds of different numerics unless `any_build`.
void merge_results(const std::string& out, const std::vector<std::string>& shards, bool any_build = false);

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
