#pragma once
// The results of an experiment: its rows (one per trial or episode, with the
// trajectory), its maps, and the HDF5 file that holds them (docs/results-format.md).
#include <cstdint>
#include <map>
#include <stdexcept>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "experiment/config_error.h"
#include "experiment/experiment_config.h"
#include "experiment/hdf5.h"
#include "experiment/maps.h"
#include "experiment/output_file.h"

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
  // Counted steps taken exploring (no scale leading); -1 in rows of files and journals
  // written before it was recorded.
  std::int64_t exploring_steps = 0;
  std::vector<float> trajectory;       // N x 3
  std::vector<std::int8_t> dominant;   // N
  std::vector<float> decisions;        // D x decision_width, when the experiment keeps them
  std::int32_t decision_width = 0;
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
  // Whether the file holds each trial's trajectory group (the experiment's trajectories).
  bool trajectories = true;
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

// Merges shard files into one equal to the unsharded run (one writer of `out` at a
// time; an `out` in the way is refused as run refuses it).
// Refuses shards computed by builds of different numerics unless `any_build`.
// Returns false when `out` already held the merged result (nothing written).
bool merge_results(const std::string& out, const std::vector<std::string>& shards, bool any_build = false);

// Whether `out` already holds this result: false when nothing is there; true for a
// complete file of this experiment config, build (`numerics`) and shard; anything else
// is refused (ConfigError naming it): a file that is not msnav's, or one of another
// config, build or shard is never overwritten or appended to. Shared by run and merge.
bool output_already_written(const std::string& out, const std::string& config_hash, const std::string& numerics,
                            int shard_index, int shard_count);

// Writes `path` through a private temporary beside it (output_file.h), synced and
// renamed when complete. A failure removes the temporary; one for want of space (or
// another system error) becomes one message naming `path` and what failed, followed
// by `on_failure` (what the user keeps and what to do).
template <typename Fn>
void write_atomically(const std::string& path, Fn&& write, const std::string& on_failure);

template <typename Fn>
void write_atomically(const std::string& path, Fn&& write, const std::string& on_failure) {
  try {
    TemporaryOutput tmp(path);
    write(tmp.file());
    tmp.commit();
  } catch (const h5::Hdf5Error& e) {
    if (e.system_error() == 0) throw std::runtime_error(std::string(e.what()) + "; " + on_failure);
    throw std::runtime_error(write_failure(path, e.system_error()) + " (" + e.what() + "); " + on_failure);
  } catch (const ConfigError&) {
    throw;
  } catch (const std::exception& e) {
    throw std::runtime_error(std::string(e.what()) + "; " + on_failure);
  }
}

}  // namespace msnav
