#pragma once
// What every protocol's tasks share: where they deliver rows and maps, and how
// they learn of a cancelled run. A protocol file (path_efficiency, policy_learning)
// turns one task into rows; scheduling, the journal and the output are the runner's.
#include <atomic>
#include <functional>

#include "experiment/maps.h"
#include "experiment/progress.h"
#include "experiment/results.h"

namespace msnav {

struct TaskOutput {
  std::function<void(TrialRow&&)> row;                // a finished trial, episode or attempt
  std::function<bool(const std::string&)> want_map;  // false: that map set is already recorded
  std::function<void(MapSet&&)> map;                  // a map set
  const std::atomic<bool>* cancel = nullptr;
  ProgressSlot* progress = nullptr;  // this task's slot on the run's progress board, if any
};

// Copies an episode's outcome into its row.
struct EpisodeResult;
void fill_row(TrialRow& row, EpisodeResult&& result, double wall_seconds);

// The rate maps of `weights` (one per scale index in `scales`) over a world.
MapSet draw_maps(const ExperimentConfig& c, const WorldEntry& world,
                 const std::vector<std::shared_ptr<const model::ScaleWeights>>& weights, const std::vector<int>& scales,
                 const std::string& path);

}  // namespace msnav
