#pragma once
// Experiment 2's protocol (docs/model.md, Protocols): one run of episodes from fresh networks,
// exploring until the goal in episode 0 and exploiting with learning after it.
#include "experiment/protocol.h"
#include "experiment/tasks.h"

namespace msnav {

// Runs every episode of the task's run; delivers a row per episode (and attempt)
// and the map sets of the configured episodes.
// Returns a one-line summary for progress reports.
std::string run_policy_task(const Experiment& e, const Task& t, const TaskOutput& out);

}  // namespace msnav
