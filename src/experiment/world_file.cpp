#include "experiment/world_file.h"

#include <cmath>
#include <cstdio>

#include "common/angles.h"
#include "experiment/experiment_config.h"

namespace msnav {

namespace {

sim::Pose2 parse_pose(const YamlNode& node) {
  node.allow_only({"position", "heading_deg"});
  const auto p = node.at("position").as_doubles(2);
  return {p[0], p[1], wrap_angle(deg_to_rad(node.at("heading_deg").as_double()))};
}

void check_free(const sim::WorldSpec& w, const YamlNode& node, double x, double y, double clearance) {
  if (std::abs(x) > 0.5 * w.size_x - clearance || std::abs(y) > 0.5 * w.size_y - clearance)
    node.fail("position (" + std::to_string(x) + ", " + std::to_string(y) + ") is outside the arena");
  for (std::size_t i = 0; i < w.walls.size(); ++i) {
    if (sim::point_in_wall(w.walls[i], x, y, clearance))
      node.fail("position (" + std::to_string(x) + ", " + std::to_string(y) + ") is inside walls[" +
                std::to_string(i) + "]");
  }
}

}  // namespace

sim::WorldSpec parse_world(const YamlNode& root) {
  root.allow_only({"name", "arena", "walls", "start", "goal", "goal_discovery_start"});
  sim::WorldSpec w;
  w.name = root.at("name").as_string();
  if (const std::string why = name_rule_violation(w.name); !why.empty())
    root.at("name").fail("'" + w.name + "' " + why + " (docs/experiments.md, Names)");

  const YamlNode arena = root.at("arena");
  arena.allow_only({"size", "wall_height"});
  const YamlNode size = arena.at("size");
  const auto s = size.as_doubles(2);
  if (!(s[0] > 0 && s[1] > 0)) size.fail("sizes must be positive");
  w.size_x = s[0];
  w.size_y = s[1];
  w.wall_height = arena.at("wall_height").positive_double();

  if (auto walls = root.find("walls")) {
    if (!walls->raw().IsNull()) {
      for (std::size_t i = 0; i < walls->size(); ++i) {
        const YamlNode wn = (*walls)[i];
        wn.allow_only({"center", "length", "thickness", "yaw_deg", "height"});
        sim::Wall wall;
        const auto c = wn.at("center").as_doubles(2);
        wall.cx = c[0];
        wall.cy = c[1];
        wall.length = wn.at("length").positive_double();
        wall.thickness = wn.at("thickness").positive_double();
        wall.yaw = deg_to_rad(wn.at("yaw_deg").as_double());
        if (auto h = wn.find("height")) wall.height = h->positive_double();
        double xs[4], ys[4];
        sim::wall_corners(wall, xs, ys);
        for (int k = 0; k < 4; ++k) {
          if (std::abs(xs[k]) > 0.5 * w.size_x + 1e-9 || std::abs(ys[k]) > 0.5 * w.size_y + 1e-9)
            wn.fail("the wall reaches outside the arena");
        }
        w.walls.push_back(wall);
      }
    }
  }

  const YamlNode start = root.at("start");
  w.start = parse_pose(start);
  check_free(w, start.at("position"), w.start.x, w.start.y, kStartClearance);

  const YamlNode goal = root.at("goal");
  goal.allow_only({"position", "radius"});
  const auto g = goal.at("position").as_doubles(2);
  w.goal = {g[0], g[1], goal.at("radius").positive_double()};
  check_free(w, goal.at("position"), w.goal.x, w.goal.y, 0.0);

  if (auto gd = root.find("goal_discovery_start")) {
    w.goal_discovery_start = parse_pose(*gd);
    check_free(w, gd->at("position"), w.goal_discovery_start.x, w.goal_discovery_start.y, kStartClearance);
  } else {
    w.goal_discovery_start = w.start;
  }
  return w;
}

sim::WorldSpec load_world(const std::string& path) { return parse_world(YamlNode::load_file(path)); }

std::string world_summary(const sim::WorldSpec& w) {
  char buf[256];
  std::snprintf(buf, sizeof buf, "%s: arena %.1f x %.1f m, %zu obstacle wall%s, start (%.2f, %.2f) %.0f deg, goal (%.2f, %.2f) r %.2f m",
                w.name.c_str(), w.size_x, w.size_y, w.walls.size(), w.walls.size() == 1 ? "" : "s", w.start.x, w.start.y,
                rad_to_deg(w.start.heading), w.goal.x, w.goal.y, w.goal.radius);
  return buf;
}

}  // namespace msnav
