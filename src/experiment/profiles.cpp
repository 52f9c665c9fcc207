#include "experiment/profiles.h"

namespace msnav {

const std::vector<Profile>& profiles() {
  // Sources: the authors' code at commit 22e82bc (docs/experiments.md, "Variants",
  // cites file and line for each override).
  static const std::vector<Profile> list = {
      {"authors_code",
       "every choice as the authors' code makes it (commit 22e82bc, driver.py)",
       {
           "params.stdp_gate=instant",
           "params.trace_floor=0",
           "params.trace_update=when_active",
           "params.bvc_angle_grid=as_coded",
           "params.compass=whole_degrees",
           "params.replay_norm=l2",
           "params.reward_persistence=until_replay",
           "params.td_schedule=decision",
           "params.td_prediction=raw",
           "params.td_scales=all",
           "params.obstacle_sector=from_heading",
           "params.variation_pairs=as_coded",
           "params.bumper_ends_drive=false",
           "params.scale_cooldown=as_coded",
           "params.loop_escape_segments=6",
           "params.exploit_speed=16",
           "params.goal_shape=square",
           "params.goal_radius=0.3",
           "params.sensing_steps=10",
           "params.episode_activity=carried",
           "params.exploit_oja=true",
           "params.exploit_adjacency=true",
           "params.timeout_learning=discarded",
           "params.trial_protocol=replace_timeouts",
           "scales.medium.place_cells=1000",
           "time_limit_minutes=60",
       }},
  };
  return list;
}

const Profile* find_profile(const std::string& name) {
  for (const auto& p : profiles())
    if (p.name == name) return &p;
  return nullptr;
}

}  // namespace msnav
