#include "model/params.h"

#include <cmath>
#include <functional>
#include <map>
#include <stdexcept>

#include "common/numbers.h"

namespace msnav::model {

namespace {

struct Entry {
  std::function<void(ModelParams&, const std::string&)> set;
  std::function<std::string(const ModelParams&)> get;
  bool per_scale = false;
  bool exploit_only = false;
  bool only_when_set = false;  // is_emitted
};

double parse_double(const std::string& name, const std::string& text) {
  if (const auto v = parse_decimal_number(text)) return *v;
  throw std::invalid_argument(name + ": expected a finite decimal number, got '" + text + "'");
}

int parse_int(const std::string& name, const std::string& text, int lo, int hi) {
  if (const auto v = parse_decimal_integer(text, lo, hi)) return static_cast<int>(*v);
  throw std::invalid_argument(name + ": " + integer_expectation(lo, hi) + ", got '" + text + "'");
}

std::string format(double v) { return shortest(v); }

template <typename E>
Entry enum_entry(E ModelParams::*member, std::vector<std::pair<std::string, E>> options, const std::string& name) {
  return {[=](ModelParams& p, const std::string& v) {
            std::string list;
            for (const auto& [text, e] : options) {
              if (text == v) {
                p.*member = e;
                return;
              }
              list += (list.empty() ? "" : " | ") + text;
            }
            throw std::invalid_argument(name + ": expected one of " + list + ", got '" + v + "'");
          },
          [=](const ModelParams& p) {
            for (const auto& [text, e] : options)
              if (p.*member == e) return text;
            return std::string("?");
          }};
}

bool parse_bool(const std::string& name, const std::string& text) {
  if (text == "true" || text == "on") return true;
  if (text == "false" || text == "off") return false;
  throw std::invalid_argument(name + ": expected one of true | false, got '" + text + "'");
}

const std::map<std::string, Entry>& table() {
  static const std::map<std::string, Entry> t = [] {
    std::map<std::string, Entry> m;
    auto b = [&](const char* name, bool ModelParams::*member) {
      m[name] = {[=](ModelParams& p, const std::string& v) { p.*member = parse_bool(name, v); },
                 [=](const ModelParams& p) { return std::string(p.*member ? "true" : "false"); }};
    };
    auto d = [&](const char* name, double ModelParams::*member, bool per_scale = false) {
      m[name] = {[=](ModelParams& p, const std::string& v) { p.*member = parse_double(name, v); },
                 [=](const ModelParams& p) { return format(p.*member); }, per_scale};
    };
    // Every integer parameter with the range it is read in (validate() checks the same floors).
    auto i = [&](const char* name, int ModelParams::*member, int lo, int hi, bool per_scale = false) {
      m[name] = {[=](ModelParams& p, const std::string& v) { p.*member = parse_int(name, v, lo, hi); },
                 [=](const ModelParams& p) { return std::to_string(p.*member); }, per_scale};
    };
    m["hd_rate"] = enum_entry(&ModelParams::hd_rate, {{"heading", HdRate::heading}, {"velocity", HdRate::velocity}}, "hd_rate");
    i("bvc_distances", &ModelParams::bvc_distances, 2, 500);
    d("bvc_max_distance", &ModelParams::bvc_max_distance);
    d("sigma_theta_deg", &ModelParams::sigma_theta_deg);
    d("sigma_r", &ModelParams::sigma_r, true);
    i("place_cells", &ModelParams::place_cells, 1, 20000, true);
    d("r_p", &ModelParams::r_p);
    d("g_pb", &ModelParams::g_pb);
    d("g_pp", &ModelParams::g_pp);
    d("psi", &ModelParams::psi);
    d("pb_density", &ModelParams::pb_density);
    d("r_w", &ModelParams::r_w);
    d("alpha_pb", &ModelParams::alpha_pb);
    d("r_m", &ModelParams::r_m);
    d("r_pp", &ModelParams::r_pp);
    m["stdp_gate"] = enum_entry(&ModelParams::stdp_gate, {{"trace", StdpGate::trace}, {"instant", StdpGate::instant}}, "stdp_gate");
    d("trace_floor", &ModelParams::trace_floor);
    d("stdp_rate_share", &ModelParams::stdp_rate_share);
    m.at("stdp_rate_share").only_when_set = true;
    d("reward_init_sigma", &ModelParams::reward_init_sigma);
    d("reward_epsilon", &ModelParams::reward_epsilon);
    d("reward_clamp", &ModelParams::reward_clamp);
    d("goal_visit_rate", &ModelParams::goal_visit_rate);
    i("replay_steps", &ModelParams::replay_steps, 1, 10000);
    d("replay_tau", &ModelParams::replay_tau);
    m["replay"] = enum_entry(&ModelParams::replay, {{"graph", ReplayMode::graph}, {"trajectory", ReplayMode::trajectory}}, "replay");
    m["replay_norm"] = enum_entry(&ModelParams::replay_norm, {{"linf", ReplayNorm::linf}, {"l2", ReplayNorm::l2}}, "replay_norm");
    d("td_rate", &ModelParams::td_rate);
    m["td_prediction"] = enum_entry(&ModelParams::td_prediction, {{"raw", TdPrediction::raw}, {"normalized", TdPrediction::normalized}}, "td_prediction");
    i("segment_steps", &ModelParams::segment_steps, 1, 100000);
    d("explore_turn_sigma_deg", &ModelParams::explore_turn_sigma_deg);
    i("decision_steps", &ModelParams::decision_steps, 1, 100000);
    d("d_safe", &ModelParams::d_safe);
    d("obstacle_sector_deg", &ModelParams::obstacle_sector_deg);
    d("validity_threshold", &ModelParams::validity_threshold);
    i("loop_limit", &ModelParams::loop_limit, 1, 100000);
    i("loop_window", &ModelParams::loop_window, 1, 100000);
    i("loop_escape_segments", &ModelParams::loop_escape_segments, 0, 100000);
    m["loop_detector"] = enum_entry(&ModelParams::loop_detector, {{"decisions", LoopDetector::decisions}, {"as_coded", LoopDetector::as_coded}}, "loop_detector");
    m.at("loop_detector").only_when_set = true;
    m["scale_cooldown"] = enum_entry(&ModelParams::scale_cooldown, {{"off", ScaleCooldown::off}, {"as_coded", ScaleCooldown::as_coded}, {"every_decision", ScaleCooldown::every_decision}}, "scale_cooldown");
    i("scale_cooldown_decisions", &ModelParams::scale_cooldown_decisions, 0, 100000);
    d("explore_speed", &ModelParams::explore_speed);
    d("exploit_speed", &ModelParams::exploit_speed);
    d("turn_speed_fraction", &ModelParams::turn_speed_fraction);
    i("map_settle_steps", &ModelParams::map_settle_steps, 1, 10000);
    m["trace_update"] = enum_entry(&ModelParams::trace_update, {{"every_step", TraceUpdate::every_step}, {"when_active", TraceUpdate::when_active}}, "trace_update");
    m["bvc_angle_grid"] = enum_entry(&ModelParams::bvc_angle_grid, {{"exact", BvcAngleGrid::exact}, {"as_coded", BvcAngleGrid::as_coded}}, "bvc_angle_grid");
    m["td_schedule"] = enum_entry(&ModelParams::td_schedule, {{"step", TdSchedule::step}, {"decision", TdSchedule::decision}}, "td_schedule");
    m["td_scales"] = enum_entry(&ModelParams::td_scales, {{"all", TdScales::all}, {"valid", TdScales::valid}}, "td_scales");
    m["reward_persistence"] = enum_entry(&ModelParams::reward_persistence, {{"lasting", RewardPersistence::lasting}, {"until_replay", RewardPersistence::until_replay}}, "reward_persistence");
    m["obstacle_sector"] = enum_entry(&ModelParams::obstacle_sector, {{"centred", ObstacleSector::centred}, {"from_heading", ObstacleSector::from_heading}}, "obstacle_sector");
    b("bumper_ends_drive", &ModelParams::bumper_ends_drive);
    m["goal_shape"] = enum_entry(&ModelParams::goal_shape, {{"disc", GoalShape::disc}, {"square", GoalShape::square}}, "goal_shape");
    d("goal_radius", &ModelParams::goal_radius);
    m["variation_pairs"] = enum_entry(&ModelParams::variation_pairs, {{"ccw", VariationPairs::ccw}, {"as_coded", VariationPairs::as_coded}}, "variation_pairs");
    i("sensing_steps", &ModelParams::sensing_steps, 0, 10000);
    m["episode_activity"] = enum_entry(&ModelParams::episode_activity, {{"reset", EpisodeActivity::reset}, {"carried", EpisodeActivity::carried}}, "episode_activity");
    b("exploit_oja", &ModelParams::exploit_oja);
    b("exploit_adjacency", &ModelParams::exploit_adjacency);
    m["trial_learning"] = enum_entry(&ModelParams::trial_learning, {{"frozen", TrialLearning::frozen}, {"oja_and_adjacency", TrialLearning::oja_and_adjacency}}, "trial_learning");
    m.at("trial_learning").only_when_set = true;
    m["timeout_learning"] = enum_entry(&ModelParams::timeout_learning, {{"kept", TimeoutLearning::kept}, {"discarded", TimeoutLearning::discarded}}, "timeout_learning");
    m["trial_protocol"] = enum_entry(&ModelParams::trial_protocol, {{"count_timeouts", TrialProtocol::count_timeouts}, {"replace_timeouts", TrialProtocol::replace_timeouts}}, "trial_protocol");
    i("replacement_cap", &ModelParams::replacement_cap, 0, 1000);
    m["compass"] = enum_entry(&ModelParams::compass, {{"exact", CompassReading::exact}, {"whole_degrees", CompassReading::whole_degrees}}, "compass");
    // What acts only after mapping: the exploitation decision, TD, and the protocol of
    // trials and episodes. (Goal shape, sensing steps and the compass act in mapping too.)
    for (const char* name : {"td_rate", "td_prediction", "td_schedule", "td_scales", "decision_steps", "d_safe",
                             "obstacle_sector_deg", "obstacle_sector", "variation_pairs", "validity_threshold", "loop_limit", "loop_window", "loop_detector",
                             "loop_escape_segments", "scale_cooldown", "scale_cooldown_decisions", "exploit_speed",
                             "bumper_ends_drive", "episode_activity", "exploit_oja", "exploit_adjacency", "trial_learning",
                             "timeout_learning", "trial_protocol", "replacement_cap"})
      m.at(name).exploit_only = true;
    return m;
  }();
  return t;
}

const Entry& entry(const std::string& name) {
  const auto& t = table();
  const auto it = t.find(name);
  if (it == t.end()) throw std::invalid_argument(name + ": unknown model parameter");
  return it->second;
}

}  // namespace

void set_param(ModelParams& p, const std::string& name, const std::string& value) { entry(name).set(p, value); }
std::string get_param(const ModelParams& p, const std::string& name) { return entry(name).get(p); }
bool is_scale_param(const std::string& name) { return entry(name).per_scale; }
bool is_exploit_only_param(const std::string& name) { return entry(name).exploit_only; }
bool is_emitted(const std::string& name, const ModelParams& p) {
  return !entry(name).only_when_set || get_param(p, name) != get_param(ModelParams{}, name);
}

const std::vector<std::string>& param_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    for (const auto& [k, v] : table()) n.push_back(k);
    return n;
  }();
  return names;
}

void validate(const ModelParams& p) {
  auto require = [](bool ok, const char* name, const char* what) {
    if (!ok) throw std::invalid_argument(std::string(name) + ": " + what);
  };
  require(p.bvc_distances >= 2, "bvc_distances", "must be at least 2");
  require(p.bvc_max_distance > 0, "bvc_max_distance", "must be positive");
  // Narrower than a fifth of the rangefinder's 0.5 deg beam spacing, a BVC whose direction
  // falls between two beams sees almost nothing of either: silent, not an error of the model.
  require(p.sigma_theta_deg >= 0.1 && p.sigma_theta_deg < 45, "sigma_theta_deg",
          "must be in [0.1, 45) degrees (below 0.1, a fifth of the 0.5 deg beam spacing, a BVC between two "
          "beams sees almost nothing)");
  require(p.sigma_r > 0, "sigma_r", "must be positive");
  require(p.place_cells >= 1 && p.place_cells <= 20000, "place_cells", "must be in 1..20000");
  require(p.r_p > 0 && p.r_p <= 1, "r_p", "must be in (0, 1]");
  require(p.g_pb >= 0, "g_pb", "must not be negative");
  require(p.g_pp >= 0, "g_pp", "must not be negative");
  require(p.psi > 0, "psi", "must be positive");
  require(p.pb_density >= 0 && p.pb_density <= 1, "pb_density", "must be in [0, 1]");
  require(p.r_w >= 0, "r_w", "must not be negative");
  require(p.alpha_pb > 0, "alpha_pb", "must be positive");
  require(p.r_m > 0 && p.r_m <= 1, "r_m", "must be in (0, 1]");
  require(p.r_pp >= 0, "r_pp", "must not be negative");
  require(p.trace_floor >= 0 && p.trace_floor < 1, "trace_floor", "must be in [0, 1)");
  require(p.stdp_rate_share >= 0 && p.stdp_rate_share <= 1, "stdp_rate_share", "must be in [0, 1]");
  require(p.reward_init_sigma >= 0, "reward_init_sigma", "must not be negative");
  require(p.reward_epsilon > 0, "reward_epsilon", "must be positive");
  require(p.reward_clamp > 0, "reward_clamp", "must be positive");
  require(p.goal_visit_rate >= 0, "goal_visit_rate", "must not be negative");
  require(p.replay_steps >= 1, "replay_steps", "must be at least 1");
  require(p.replay_tau > 0, "replay_tau", "must be positive");
  require(p.td_rate >= 0, "td_rate", "must not be negative");
  require(p.segment_steps >= 1, "segment_steps", "must be at least 1");
  require(p.explore_turn_sigma_deg >= 0, "explore_turn_sigma_deg", "must not be negative");
  require(p.decision_steps >= 1, "decision_steps", "must be at least 1");
  require(p.d_safe >= 0, "d_safe", "must not be negative");
  require(p.obstacle_sector_deg > 0 && p.obstacle_sector_deg <= 360, "obstacle_sector_deg", "must be in (0, 360]");
  require(p.validity_threshold >= 0, "validity_threshold", "must not be negative");
  require(p.loop_limit >= 1, "loop_limit", "must be at least 1");
  require(p.loop_window >= 1, "loop_window", "must be at least 1");
  require(p.loop_escape_segments >= 0, "loop_escape_segments", "must not be negative");
  require(p.scale_cooldown_decisions >= 0, "scale_cooldown_decisions", "must not be negative");
  require(p.explore_speed > 0 && p.explore_speed <= 16.129, "explore_speed", "must be in (0, 16.129] rad/s");
  require(p.exploit_speed > 0 && p.exploit_speed <= 16.129, "exploit_speed", "must be in (0, 16.129] rad/s");
  require(p.turn_speed_fraction > 0 && p.turn_speed_fraction <= 1, "turn_speed_fraction", "must be in (0, 1]");
  require(p.map_settle_steps >= 1, "map_settle_steps", "must be at least 1");
  require(p.goal_radius >= 0 && p.goal_radius <= 10, "goal_radius", "must be in [0, 10] m (0: the world's)");
  require(p.sensing_steps >= 0 && p.sensing_steps <= 10000, "sensing_steps", "must be in 0..10000");
  require(p.replacement_cap >= 0 && p.replacement_cap <= 1000, "replacement_cap", "must be in 0..1000");
}

std::vector<ScaleSpec> default_scales(const ModelParams& base) {
  auto make = [&](const char* name, double sigma_r, int cells) {
    ScaleSpec s{name, base};
    s.params.sigma_r = sigma_r;
    s.params.place_cells = cells;
    return s;
  };
  return {make("small", 0.5, 2000), make("medium", 2.0, 500), make("large", 4.0, 250)};
}

std::vector<StrategySpec> default_strategies() {
  return {{"small", {"small"}}, {"medium", {"medium"}}, {"large", {"large"}}, {"multiscale", {"small", "medium", "large"}}};
}

}  // namespace msnav::model
