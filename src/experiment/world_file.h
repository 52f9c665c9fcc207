#pragma once
// Worlds as YAML files (schema: docs/worlds.md).
#include <string>

#include "experiment/yaml_reader.h"
#include "sim/world_spec.h"

namespace msnav {

// The robot's body radius: a start pose must leave the body clear of every wall.
constexpr double kStartClearance = 0.1675;

sim::WorldSpec load_world(const std::string& path);
sim::WorldSpec parse_world(const YamlNode& root);
// One line describing a world, for `msnav world check`.
std::string world_summary(const sim::WorldSpec& world);

}  // namespace msnav
