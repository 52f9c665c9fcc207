#pragma once
// What an experiment may ask for (docs/experiments.md, Limits and Memory): the
// maximum of every count, duration and size, and the memory one task needs.
#include <string>

#include "experiment/experiment_config.h"

namespace msnav {

// Beyond one of these a file is refused when it is loaded, with exit 2 and the key.
constexpr int kMaxTrials = 100000;                     // trials per world and strategy
constexpr int kMaxRuns = 10000;                        // runs per world and strategy
constexpr int kMaxEpisodes = 10000;                    // episodes per run
constexpr int kMaxScales = 16;
constexpr int kMaxPlaceCells = 20000;                  // per scale (as model::validate)
constexpr double kMaxMappingHours = 1000.0;            // oja_hours, adjacency_hours (simulated)
constexpr double kMaxTimeLimitMinutes = 1440.0;        // a trial or episode: one simulated day
constexpr double kMaxDiscoveryLimitMinutes = 10080.0;  // goal discovery, episode 0: one simulated week
constexpr double kMinMapResolution = 0.01;             // m: the finest map grid
constexpr double kMaxMapResolution = 10.0;             // m

// What one task holds in memory at once, in bytes.
struct MemoryEstimate {
  double weights = 0.0;     // every scale's weights (twice with timeout_learning discarded)
  double maps = 0.0;        // one map set: every scale's place-cell rates over the grid
  double trajectory = 0.0;  // the longest recorded episode (x, y, heading, dominant scale a step)
  double total() const { return weights + maps + trajectory; }
};
MemoryEstimate estimate_memory(const ExperimentConfig& config);
// The variant that needs most.
MemoryEstimate estimate_memory(const Experiment& experiment);
// "56.2 MiB per task (model weights 37.1 MiB, one map set 16.8 MiB, one trajectory 2.3 MiB)"
std::string describe(const MemoryEstimate& estimate);

}  // namespace msnav
