#include "experiment/profiles.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>

namespace msnav {

std::vector<std::string> Profile::overrides() const {
  std::vector<std::string> out;
  for (const auto& c : choices) out.insert(out.end(), c.overrides.begin(), c.overrides.end());
  return out;
}

namespace {

// `base` with some of its choices replaced (a change of the same name, which keeps the
// base's place) and others added (a change of a new name, after the base's choices).
Profile derived(const Profile& base, std::string name, std::string description,
                const std::vector<ProfileChoice>& changes) {
  Profile out{std::move(name), std::move(description), base.choices};
  for (const auto& change : changes) {
    auto same = std::find_if(out.choices.begin(), out.choices.end(),
                             [&](const ProfileChoice& c) { return c.name == change.name; });
    if (same != out.choices.end())
      same->overrides = change.overrides;
    else
      out.choices.push_back(change);
  }
  return out;
}

std::vector<Profile> make_profiles() {
  // The authors' code at commit 22e82bc (webots/controllers/multiscale_controller/
  // driver.py and core/layers): docs/experiments.md cites file and line for each.
  // Where msnav's default already is the code's choice (TD on every scale, Oja and
  // adjacency learning while exploiting, graph replay, the HD rate), there is no entry.
  const Profile authors = {
      "authors_code",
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
      }};
  // Earlier commits of the same branch (docs/experiments.md, "The code's history"). The
  // one that sets up Experiment 2's saved runs has 72b9ef4's driver: the last commit's
  // without the scale cooldown of 528c940 (the preferred scale's hysteresis, in both, is
  // not modelled). The one that sets up Experiment 1's 20 saved trials differs in more.
  const Profile before_cooldown =
      derived(authors, "authors_at_42ce5e9",
              "the authors' code at commit 42ce5e9, which sets up Experiment 2's saved runs: "
              "the last commit's without the scale cooldown",
              {{"scale_cooldown", {"params.scale_cooldown=off"}}});
  const Profile first_trials =
      derived(authors, "authors_at_e97aea1",
              "the authors' code at commit e97aea1, which sets up Experiment 1's 20 saved trials",
              {{"scale_cooldown", {"params.scale_cooldown=off"}},
               {"exploit_speed", {"params.exploit_speed=8"}},
               {"goal", {"params.goal_shape=square", "params.goal_radius=0.5"}},
               {"trial_protocol", {"params.trial_protocol=count_timeouts"}},
               {"medium_cells", {"scales.medium.place_cells=500"}},
               {"validity_threshold", {"params.validity_threshold=0.01"}},
               {"reward_init_sigma", {"params.reward_init_sigma=0.01"}},
               {"trial_learning", {"params.trial_learning=oja_and_adjacency"}}});
  // The authors' code with one choice of msnav's own: TD's prediction normalised, a(v) in place of the raw
  // w . v (the paper's intent, docs/model-notes.md; Experiment 1 does not run TD). The fidelity study's
  // comparison of the two over root seeds 1-9 in both experiments puts it first by the study's ranking
  // (docs/fidelity.md, "The four at a ninth seed"), so scripts/reproduce runs it.
  const Profile td_normalized =
      derived(authors, "authors_td_normalized",
              "the authors' code with TD's prediction normalised, a(v) in place of w . v (the paper's intent)",
              {{"td_prediction", {"params.td_prediction=normalized"}}});
  return {authors, before_cooldown, first_trials, td_normalized};
}

}  // namespace

const std::vector<Profile>& profiles() {
  static const std::vector<Profile> list = make_profiles();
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
