#pragma once
// Experiment 1's protocol (docs/model.md, Protocols): a world mapped once per root seed and
// mapping configuration, then frozen trials, each replaced by a fresh attempt while
// it times out when the trial protocol is replace_timeouts.
#include <memory>

#include "experiment/networks.h"
#include "experiment/protocol.h"
#include "experiment/tasks.h"
#include "experiment/trial.h"

namespace msnav {

// Runs the mapping phases and goal discovery of one mapping.
std::shared_ptr<const MappedWorld> map_network(const Experiment& e, const Mapping& m, const std::atomic<bool>* cancel,
                                               ProgressSlot* progress);

// The network of the task's world for its variant and root seed (every variant with
// the same mapping key gets the same network): mapped afresh, or loaded from
// `networks` when given. Delivers the map set of the mapping.
std::shared_ptr<const MappedWorld> map_for_trials(const Experiment& e, const Task& t, const TaskOutput& out,
                                                  const NetworkLibrary* networks = nullptr);

// Runs one trial (all its attempts) over the mapped network; delivers a row per attempt.
// Returns a one-line summary for progress reports.
std::string run_path_trial(const Experiment& e, const Task& t, const MappedWorld& mapped, const TaskOutput& out);

}  // namespace msnav
