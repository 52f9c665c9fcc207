#pragma once
// Experiment 1's protocol (docs/model.md, Protocols): a world mapped once per root seed and
// mapping configuration, then frozen trials, each replaced by a fresh attempt while
// it times out when the trial protocol is replace_timeouts.
#include <memory>

#include "experiment/protocol.h"
#include "experiment/tasks.h"
#include "experiment/trial.h"

namespace msnav {

// Maps the task's world for its variant and root seed (every variant with the same
// mapping key gets the same network) and delivers the map set of the mapping.
std::shared_ptr<const MappedWorld> map_for_trials(const Experiment& e, const Task& t, const TaskOutput& out);

// Runs one trial (all its attempts) over the mapped network; delivers a row per attempt.
// Returns a one-line summary for progress reports.
std::string run_path_trial(const Experiment& e, const Task& t, const MappedWorld& mapped, const TaskOutput& out);

}  // namespace msnav
