#include "experiment/profiles.h"

#include <yaml-cpp/yaml.h>

namespace msnav {

std::vector<std::string> Profile::overrides() const {
  std::vector<std::string> out;
  for (const auto& c : choices) out.insert(out.end(), c.overrides.begin(), c.overrides.end());
  return out;
}

const std::vector<Profile>& profiles() {
  // The authors' code at commit 22e82bc (webots/controllers/multiscale_controller/
  // driver.py and core/layers): docs/experiments.md cites file and line for each.
  // Where msnav's default already is the code's choice (TD on every scale, Oja and
  // adjacency learning while exploiting, graph replay, the HD rate), there is no entry.
  static const std::vector<Profile> list = {
      {"authors_code",
       "every choice as the authors' code makes it (commit 22e82bc, driver.py)",
       {
           {"stdp_gate", {"params.stdp_gate=instant"}},
           {"trace_floor", {"params.trace_floor=0"}},
           {"trace_update", {"params.trace_update=when_active"}},
           {"bvc_angle_grid", {"params.bvc_angle_grid=as_coded"}},
           {"compass", {"params.compass=whole_degrees"}},
           {"replay_norm", {"params.replay_norm=l2"}},
           {"reward_persistence", {"params.reward_persistence=until_replay"}},
           {"td_schedule", {"params.td_schedule=decision"}},
           {"td_prediction", {"params.td_prediction=raw"}},
           {"obstacle_sector", {"params.obstacle_sector=from_heading"}},
           {"variation_pairs", {"params.variation_pairs=as_coded"}},
           {"bumper_ends_drive", {"params.bumper_ends_drive=false"}},
           {"scale_cooldown", {"params.scale_cooldown=as_coded"}},
           {"loop_escape_segments", {"params.loop_escape_segments=6"}},
           {"loop_detector", {"params.loop_detector=as_coded"}},
           {"exploit_speed", {"params.exploit_speed=16"}},
           {"goal", {"params.goal_shape=square", "params.goal_radius=0.3"}},
           {"sensing_steps", {"params.sensing_steps=10"}},
           {"episode_activity", {"params.episode_activity=carried"}},
           {"timeout_learning", {"params.timeout_learning=discarded"}},
           {"trial_protocol", {"params.trial_protocol=replace_timeouts"}},
           {"medium_cells", {"scales.medium.place_cells=1000"}},
           {"time_limit", {"time_limit_minutes=60"}},
       }},
  };
  return list;
}

const Profile* find_profile(const std::string& name) {
  for (const auto& p : profiles())
    if (p.name == name) return &p;
  return nullptr;
}

std::string profiles_yaml(const std::string& only) {
  YAML::Emitter out;
  out << YAML::BeginMap;
  for (const auto& p : profiles()) {
    if (!only.empty() && p.name != only) continue;
    out << YAML::Key << p.name << YAML::Value << YAML::BeginMap;
    out << YAML::Key << "description" << YAML::Value << p.description;
    out << YAML::Key << "choices" << YAML::Value << YAML::BeginMap;
    for (const auto& c : p.choices) {
      out << YAML::Key << c.name << YAML::Value << YAML::Flow << YAML::BeginMap;
      for (const auto& o : c.overrides) {
        const auto eq = o.find('=');
        out << YAML::Key << o.substr(0, eq) << YAML::Value << o.substr(eq + 1);
      }
      out << YAML::EndMap;
    }
    out << YAML::EndMap << YAML::EndMap;
  }
  out << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

}  // namespace msnav
