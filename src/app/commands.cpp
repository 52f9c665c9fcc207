#include "app/commands.h"

#include <cstdio>
#include <functional>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "common/angles.h"
#include "experiment/config_error.h"
#include "experiment/world_file.h"
#include "sim/simulation.h"

namespace msnav::app {

namespace {

struct Options {
  std::string world;
  std::string pose;
};
Options opts;
std::map<const CLI::App*, std::function<int()>> actions;

sim::Pose2 parse_pose(const std::string& text) {
  std::stringstream in(text);
  std::vector<double> v;
  std::string item;
  while (std::getline(in, item, ',')) {
    try {
      std::size_t used = 0;
      v.push_back(std::stod(item, &used));
      if (used != item.size()) throw std::invalid_argument(item);
    } catch (const std::exception&) {
      throw ConfigError("--pose", "", "expected X,Y,HEADING_DEG, got '" + text + "'");
    }
  }
  if (v.size() != 3) throw ConfigError("--pose", "", "expected X,Y,HEADING_DEG, got '" + text + "'");
  return {v[0], v[1], deg_to_rad(v[2])};
}

int cmd_scan() {
  const sim::WorldSpec world = load_world(opts.world);
  const sim::Pose2 pose = parse_pose(opts.pose);
  if (sim::point_blocked(world, pose.x, pose.y))
    throw ConfigError("--pose", "", "the pose is outside the arena or inside a wall of " + opts.world);
  sim::Simulation simulation(world, sim::RobotParams{});
  simulation.place(pose);
  std::vector<double> ranges(simulation.rangefinder().beams());
  simulation.scan(ranges);
  for (int j = 0; j < static_cast<int>(ranges.size()); ++j)
    std::printf("%.9f %.9f\n", simulation.rangefinder().beam_angle(j), ranges[j]);
  return 0;
}

int cmd_world_check() {
  const sim::WorldSpec world = load_world(opts.world);
  std::printf("ok %s\n", world_summary(world).c_str());
  return 0;
}

}  // namespace

void register_commands(CLI::App& app) {
  CLI::App* scan = app.add_subcommand("scan", "Print the 720 ranges of a scan at a pose: 'angle_rad range_m' per beam");
  scan->add_option("world", opts.world, "World YAML file")->required();
  scan->add_option("--pose", opts.pose, "X,Y,HEADING_DEG")->required();
  actions[scan] = cmd_scan;

  CLI::App* world = app.add_subcommand("world", "World files");
  world->require_subcommand(1);
  CLI::App* check = world->add_subcommand("check", "Validate a world file and print a one-line summary");
  check->add_option("world", opts.world, "World YAML file")->required();
  actions[check] = cmd_world_check;
}

int run_selected(CLI::App& app) {
  for (auto& [sub, action] : actions) {
    if (sub->parsed()) return action();
  }
  std::fprintf(stderr, "%s", app.help().c_str());
  return 2;
}

}  // namespace msnav::app
