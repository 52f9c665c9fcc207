#pragma once
// Every model parameter, with its one default (docs/model.md gives each one's equation), and the
// scales and strategies that are data rather than code.
#include <string>
#include <vector>

namespace msnav::model {

enum class HdRate { heading, velocity };
enum class StdpGate { trace, instant };
enum class ReplayMode { graph, trajectory };
enum class ReplayNorm { linf, l2 };
// as_coded: the authors' cooldown, index bug and lock-out of a lone scale included;
// every_decision: msnav's own, the dominant scale itself sits out, counted at every decision.
enum class ScaleCooldown { off, as_coded, every_decision };
enum class TdPrediction { raw, normalized };
// The switches below name msnav's default first, then the authors' code's choice
// (docs/experiments.md, "Variants", gives each one's source).
enum class TdSchedule { step, decision };
enum class TdScales { all, valid };
enum class RewardPersistence { lasting, until_replay };
enum class TimeoutLearning { kept, discarded };
enum class TrialProtocol { count_timeouts, replace_timeouts };
enum class GoalShape { disc, square };
enum class ObstacleSector { centred, from_heading };
enum class EpisodeActivity { reset, carried };
enum class TraceUpdate { every_step, when_active };
enum class BvcAngleGrid { exact, as_coded };
enum class CompassReading { exact, whole_degrees };
enum class VariationPairs { ccw, as_coded };
// decisions: the heading change between consecutive valid decisions, one loop per full
// turn; as_coded: the robot's heading change on every drive step and at every decision
// attempt, the fallbacks to exploration included (docs/experiments.md).
enum class LoopDetector { decisions, as_coded };
// Experiment 1's trials: frozen (MODEL.md section 8), or Oja and adjacency learning on
// within each trial, over a copy of the mapped weights that the next trial starts over
// (docs/experiments.md, "The code's history").
enum class TrialLearning { frozen, oja_and_adjacency };

struct ModelParams {
  // Head direction (docs/model.md, in its order).
  HdRate hd_rate = HdRate::heading;
  // Boundary vector cells.
  int bvc_distances = 50;
  double bvc_max_distance = 25.0;
  double sigma_theta_deg = 1.0;
  double sigma_r = 0.5;  // set per scale
  // Place cells.
  int place_cells = 2000;  // set per scale
  double r_p = 0.5;
  double g_pb = 0.3;
  double g_pp = 0.5;
  double psi = 1.0;
  double pb_density = 0.25;
  double r_w = 0.096;
  double alpha_pb = 0.70710678118654752;
  double r_m = 0.032;
  double r_pp = 1.0;
  StdpGate stdp_gate = StdpGate::trace;
  double trace_floor = 1e-6;
  // every_step: traces follow the rates on every step; when_active: a scale's place
  // and HD traces move only on steps where one of its cells fires and no bumper is hit.
  TraceUpdate trace_update = TraceUpdate::every_step;
  // A diagnostic of msnav's own (no source; docs/experiments.md): the adjacency rule (its
  // place-cell traces and its update) sees a place cell's rate only on steps where it is at
  // least this share of the scale's largest rate, and 0 elsewhere; 0 sees every rate.
  double stdp_rate_share = 0.0;
  BvcAngleGrid bvc_angle_grid = BvcAngleGrid::exact;
  // Reward cells.
  double reward_init_sigma = 1e-4;
  double reward_epsilon = 1e-4;
  double reward_clamp = 1e6;
  double goal_visit_rate = 0.1;
  int replay_steps = 20;
  double replay_tau = 6.0;
  ReplayMode replay = ReplayMode::graph;
  ReplayNorm replay_norm = ReplayNorm::linf;
  double td_rate = 0.1;
  // normalized: a(v), the activation R_next is measured in (the paper's intent, see
  // docs/model-notes.md); raw: w . v as the paper writes it, which diverges where |v|_1 < 1.
  TdPrediction td_prediction = TdPrediction::normalized;
  // step: after every counted step; decision: once per exploitation decision, after
  // its drive, from the rates at the decision to those after the drive.
  TdSchedule td_schedule = TdSchedule::step;
  TdScales td_scales = TdScales::all;  // valid: only the scales valid at the last decision
  // lasting: TD and goal visits change the weights for good; until_replay: they change
  // a working copy that every replay resets to the lasting weights plus the replay.
  RewardPersistence reward_persistence = RewardPersistence::lasting;
  // Behaviour: exploration, exploitation, loop prevention.
  int segment_steps = 10;
  double explore_turn_sigma_deg = 30.0;
  int decision_steps = 10;
  double d_safe = 1.0;
  double obstacle_sector_deg = 45.0;
  // from_heading: the sector runs from the heading clockwise (the authors' code, whose
  // angles increase clockwise: docs/experiments.md).
  ObstacleSector obstacle_sector = ObstacleSector::centred;
  // The 7 neighbouring pairs of the variation V: ccw (0-45, ..., 270-315 deg) or as_coded
  // (0-315, 315-270, ..., 90-45 deg: the code's clockwise order leaves out 45-0, not 315-0).
  VariationPairs variation_pairs = VariationPairs::ccw;
  bool bumper_ends_drive = true;
  double validity_threshold = 0.1;
  int loop_limit = 5;
  int loop_window = 10;
  int loop_escape_segments = 5;
  LoopDetector loop_detector = LoopDetector::decisions;
  ScaleCooldown scale_cooldown = ScaleCooldown::off;
  int scale_cooldown_decisions = 20;
  double explore_speed = 16.0;  // wheel rad/s
  double exploit_speed = 8.0;
  double turn_speed_fraction = 0.5;
  // Episodes and trials (docs/model.md, Protocols).
  GoalShape goal_shape = GoalShape::disc;
  double goal_radius = 0.0;             // the goal's radius (disc) or half-width (square); 0: the world's
  int sensing_steps = 0;                // counted steps at an episode's start that only sense
  EpisodeActivity episode_activity = EpisodeActivity::reset;
  bool exploit_oja = true;              // Oja learning in Experiment 2's exploitation
  bool exploit_adjacency = true;        // adjacency learning in Experiment 2's exploitation
  TrialLearning trial_learning = TrialLearning::frozen;  // Experiment 1's trials
  TimeoutLearning timeout_learning = TimeoutLearning::kept;
  TrialProtocol trial_protocol = TrialProtocol::count_timeouts;
  int replacement_cap = 20;             // replace_timeouts: at most this many replacements per trial
  // Sensors.
  CompassReading compass = CompassReading::exact;
  // Maps: place-cell Euler steps with the robot held at each grid point.
  int map_settle_steps = 30;
};

// Sets a parameter by its name from text; throws std::invalid_argument with a
// message naming the parameter when the name is unknown or the value impossible.
void set_param(ModelParams& p, const std::string& name, const std::string& value);
std::string get_param(const ModelParams& p, const std::string& name);
const std::vector<std::string>& param_names();
// Names that only make sense per scale (sigma_r, place_cells) vs everywhere.
bool is_scale_param(const std::string& name);
// Names that act only after mapping (exploitation, TD, the trial protocol): variants
// that differ only in these share one mapping.
bool is_exploit_only_param(const std::string& name);
// Names added after result files existed: a resolved config names them only when they
// are not at their defaults, so the configs (and hashes) written before them still hold.
bool is_emitted(const std::string& name, const ModelParams& p);
// Throws std::invalid_argument naming the first parameter whose value is impossible.
void validate(const ModelParams& p);

struct ScaleSpec {
  std::string name;
  ModelParams params;  // the model parameters with this scale's sigma_r, place_cells and overrides
};

struct StrategySpec {
  std::string name;
  std::vector<std::string> scales;
};

// The paper's three scales (small, medium, large) and four strategies.
std::vector<ScaleSpec> default_scales(const ModelParams& base);
std::vector<StrategySpec> default_strategies();

}  // namespace msnav::model
