#include "experiment/experiment_config.h"

#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <optional>
#include <set>
#include <sstream>

#include "common/numbers.h"
#include "common/rng.h"
#include "experiment/limits.h"
#include "experiment/profiles.h"
#include "experiment/world_file.h"
#include "experiment/yaml_reader.h"
#include "model/agent.h"
#include "model/head_direction.h"

namespace msnav {

namespace fs = std::filesystem;

const char* kind_name(ExperimentKind kind) {
  return kind == ExperimentKind::path_efficiency ? "path_efficiency" : "policy_learning";
}

std::string hex64(std::uint64_t v) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(v));
  return buf;
}

std::string name_rule_violation(const std::string& name) {
  if (name.empty() || name.size() > 63) return "must be 1 to 63 characters (got " + std::to_string(name.size()) + ")";
  if (!std::isalnum(static_cast<unsigned char>(name[0]))) return "must start with a letter or digit";
  for (char ch : name)
    if (!std::isalnum(static_cast<unsigned char>(ch)) && ch != '_' && ch != '-')
      return "may hold only letters, digits, '_' and '-'";
  return "";
}

const model::ScaleSpec& ExperimentConfig::scale(const std::string& n) const { return scales.at(scale_index(n)); }

int ExperimentConfig::scale_index(const std::string& n) const {
  for (std::size_t i = 0; i < scales.size(); ++i)
    if (scales[i].name == n) return static_cast<int>(i);
  throw std::out_of_range("no scale " + n);
}

int Experiment::variant_index(const std::string& n) const {
  for (std::size_t i = 0; i < variants.size(); ++i)
    if (variants[i].name == n) return static_cast<int>(i);
  throw std::out_of_range("no variant " + n);
}

namespace {

void check_name(const YamlNode& node, const std::string& name, std::initializer_list<const char*> reserved = {}) {
  const std::string why = name_rule_violation(name);
  if (!why.empty()) node.fail("'" + name + "' " + why + " (docs/experiments.md, Names)");
  for (const char* r : reserved)
    if (name == r) node.fail("'" + name + "' is reserved here (docs/experiments.md, Names)");
}

std::vector<std::string> split_key(const std::string& where, const std::string& key) {
  std::vector<std::string> parts;
  std::stringstream in(key);
  for (std::string part; std::getline(in, part, '.');) {
    if (part.empty()) throw ConfigError(where, "", "empty key component in '" + key + "'");
    parts.push_back(part);
  }
  if (parts.empty()) throw ConfigError(where, "", "empty key");
  return parts;
}

// Sets the dotted `key` of the document to `value`, creating maps on the way. A list
// of named entries (scales) is entered by name: scales.medium.place_cells.
void set_dotted(YAML::Node root, const std::string& where, const std::string& key, const YAML::Node& value) {
  const std::vector<std::string> parts = split_key(where, key);
  // yaml-cpp nodes are handles: walk down by reassigning a handle to each child.
  std::vector<YAML::Node> chain{root};
  for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
    YAML::Node parent = chain.back();
    if (parent.IsSequence()) {
      // A default-constructed node is a defined null, so it cannot stand for "none found";
      // and assigning to a node handle sets the node it refers to, so a match is emplaced.
      std::optional<YAML::Node> found;
      for (std::size_t j = 0; j < parent.size() && !found; ++j)
        if (parent[j].IsMap() && parent[j]["name"] && parent[j]["name"].Scalar() == parts[i]) found.emplace(parent[j]);
      if (!found) throw ConfigError(where, key, "no entry named '" + parts[i] + "' in that list");
      chain.push_back(*found);
      continue;
    }
    if (parent[parts[i]] && !parent[parts[i]].IsMap() && !parent[parts[i]].IsSequence())
      throw ConfigError(where, key, "cannot descend into '" + parts[i] + "', which is a single value");
    if (!parent[parts[i]]) parent[parts[i]] = YAML::Node(YAML::NodeType::Map);
    chain.push_back(parent[parts[i]]);
  }
  if (chain.back().IsSequence()) throw ConfigError(where, key, "a list entry is set by its keys, not replaced");
  chain.back()[parts.back()] = value;
}

std::string assignment_key(const std::string& where, const std::string& assignment) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0)
    throw ConfigError(where + " " + assignment, "", "expected key=value (dotted keys, e.g. params.d_safe=0.8)");
  return assignment.substr(0, eq);
}

// "a.b.c=value", the value read as YAML. Returns the value with its name for errors
// ("--set a.b.c=value"): its marks are lines of the assignment, not of the file.
ValueOrigin apply_assignment(YAML::Node root, const std::string& where, const std::string& assignment) {
  const std::string key = assignment_key(where, assignment);
  const std::string origin = where + " " + assignment;
  YAML::Node value;
  try {
    value = YAML::Load(assignment.substr(key.size() + 1));
  } catch (const YAML::Exception& e) {
    throw ConfigError(where + " " + key, "", "the value is not valid YAML: " + e.msg);
  }
  check_document(value, origin);
  set_dotted(root, where, key, value);
  return {value, origin};
}

void apply_params(const YamlNode& node, model::ModelParams& p, bool per_scale) {
  node.expect_map();
  for (const std::string& key : node.keys()) {
    const YamlNode v = node.at(key);
    if (!v.raw().IsScalar()) v.fail("expected a single value");
    try {
      if (!per_scale && model::is_scale_param(key)) v.fail("is set per scale: put it under scales");
      model::set_param(p, key, v.as_string());
    } catch (const std::invalid_argument& e) {
      const std::string msg = e.what();
      v.fail(msg.substr(msg.find(": ") == std::string::npos ? 0 : msg.find(": ") + 2));
    }
  }
}

void check_params(const YamlNode& where, const model::ModelParams& p) {
  try {
    model::validate(p);
  } catch (const std::invalid_argument& e) {
    const std::string msg = e.what();
    const std::string name = msg.substr(0, msg.find(':'));
    if (auto node = where.find(name)) node->fail(msg.substr(msg.find(": ") + 2));
    where.fail(msg);
  }
}

// A limit's value, refused above its documented maximum (docs/experiments.md, Limits).
double at_most(const YamlNode& n, double v, double max, const char* unit) {
  if (v > max) n.fail("must be at most " + shortest(max) + " " + unit + " (got " + n.raw().Scalar() + ")");
  return v;
}

int positive_int(const YamlNode& n, long long max) { return static_cast<int>(n.as_int(1, max)); }

void emit_params(YAML::Emitter& out, const model::ModelParams& p, const model::ModelParams* base) {
  out << YAML::BeginMap;
  for (const auto& n : model::param_names()) {
    const std::string v = model::get_param(p, n);
    if (!base && !model::is_emitted(n, p)) continue;  // a scale block names what differs from the base
    if (base ? (model::is_scale_param(n) || v != model::get_param(*base, n)) : !model::is_scale_param(n))
      out << YAML::Key << n << YAML::Value << v;
  }
  out << YAML::EndMap;
}

std::string emit_resolved(const ExperimentConfig& c) {
  YAML::Emitter out;
  out << YAML::BeginMap;
  out << YAML::Key << "name" << YAML::Value << c.name;
  out << YAML::Key << "kind" << YAML::Value << kind_name(c.kind);
  out << YAML::Key << "worlds" << YAML::Value << YAML::BeginSeq;
  for (const auto& w : c.worlds) out << YAML::Flow << YAML::BeginMap << YAML::Key << "name" << YAML::Value << w.spec.name
                                     << YAML::Key << "path" << YAML::Value << w.path << YAML::EndMap;
  out << YAML::EndSeq;
  out << YAML::Key << "strategies" << YAML::Value << YAML::BeginSeq;
  for (const auto& s : c.strategies) {
    out << YAML::Flow << YAML::BeginMap << YAML::Key << "name" << YAML::Value << s.name << YAML::Key << "scales"
        << YAML::Value << YAML::Flow << s.scales << YAML::EndMap;
  }
  out << YAML::EndSeq;
  if (c.kind == ExperimentKind::path_efficiency) {
    out << YAML::Key << "trials" << YAML::Value << c.trials;
  } else {
    out << YAML::Key << "runs" << YAML::Value << c.runs;
    out << YAML::Key << "episodes" << YAML::Value << c.episodes;
  }
  // Numbers in their shortest exact form (0.3, not 0.29999999999999999).
  auto number = [&](const char* key, double v) { out << YAML::Key << key << YAML::Value << shortest(v); };
  out << YAML::Key << "mapping" << YAML::Value << YAML::Flow << YAML::BeginMap;
  number("oja_hours", c.oja_hours);
  number("adjacency_hours", c.adjacency_hours);
  out << YAML::EndMap;
  number("time_limit_minutes", c.time_limit_minutes);
  number("discovery_limit_minutes", c.discovery_limit_minutes);
  out << YAML::Key << "maps" << YAML::Value << YAML::Flow << YAML::BeginMap << YAML::Key << "enabled" << YAML::Value
      << c.maps;
  number("resolution", c.map_resolution);
  out << YAML::Key << "episodes" << YAML::Value << YAML::Flow << c.map_episodes << YAML::EndMap;
  // Emitted only when off, so that the configs (and hashes) of runs that keep their
  // paths are those of the files written before the key existed.
  if (!c.trajectories) out << YAML::Key << "trajectories" << YAML::Value << false;
  // Emitted only when on, for the same reason.
  if (c.decisions) out << YAML::Key << "decisions" << YAML::Value << true;
  out << YAML::Key << "robot" << YAML::Value << YAML::Flow << YAML::BeginMap;
  number("range_noise", c.robot.range_noise);
  number("heading_noise_deg", c.robot.heading_noise_deg);
  out << YAML::EndMap;
  out << YAML::Key << "scales" << YAML::Value << YAML::BeginSeq;
  for (const auto& s : c.scales) {
    out << YAML::BeginMap << YAML::Key << "name" << YAML::Value << s.name;
    out << YAML::Key << "params" << YAML::Value;
    emit_params(out, s.params, &c.params);
    out << YAML::EndMap;
  }
  out << YAML::EndSeq;
  out << YAML::Key << "params" << YAML::Value;
  emit_params(out, c.params, nullptr);
  out << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

std::uint64_t hash_with_worlds(const std::string& text, const std::vector<WorldEntry>& worlds) {
  std::uint64_t h = hash_string(text);
  for (const auto& w : worlds) h = hash_combine(h, hash_string(w.text));
  return h;
}

// The configuration with every parameter that acts only after mapping (behaviour
// when exploiting, TD, the trial protocol, the time limit, the trials and strategies) at its default.
ExperimentConfig mapping_part(const ExperimentConfig& c) {
  ExperimentConfig m = c;
  const model::ModelParams defaults;
  auto reset = [&](model::ModelParams& p) {
    for (const auto& n : model::param_names())
      if (model::is_exploit_only_param(n)) model::set_param(p, n, model::get_param(defaults, n));
  };
  reset(m.params);
  for (auto& s : m.scales) reset(s.params);
  m.time_limit_minutes = 0.0;
  // Nor do the trials and strategies shape a mapping: saved networks (msnav map) serve a
  // run of more trials, or of other strategies over the same scales.
  m.trials = 0;
  m.strategies.clear();
  m.trajectories = ExperimentConfig{}.trajectories;
  m.decisions = ExperimentConfig{}.decisions;
  return m;
}

// Variants with equal mapping keys map every world identically and draw the same maps
// of it (so the map settings stay in).
std::string mapping_key(const ExperimentConfig& c) {
  const ExperimentConfig m = mapping_part(c);
  return hex64(hash_with_worlds(emit_resolved(m), m.worlds));
}

// What a saved network of world `w` depends on: the mapping part without the map
// settings (maps are drawn from the network) and the other worlds, with the world's
// contents in place of its path.
std::string network_key(const ExperimentConfig& c, std::size_t w) {
  ExperimentConfig m = mapping_part(c);
  const ExperimentConfig defaults;
  m.maps = defaults.maps;
  m.map_resolution = defaults.map_resolution;
  m.map_episodes = defaults.map_episodes;
  m.worlds = {c.worlds[w]};
  m.worlds[0].path.clear();
  return hex64(hash_with_worlds(emit_resolved(m), m.worlds));
}

// The keys a variant may change: its model, mapping, limits and sensors, never the
// task list (worlds, strategies, counts) that every variant shares.
constexpr const char* kVariantKeys[] = {"params", "scales", "mapping", "time_limit_minutes", "discovery_limit_minutes",
                                        "robot", "maps"};

// Whether a dotted key's first part is one a variant may change.
bool variant_key(const std::string& dotted_key) {
  const std::string first = dotted_key.substr(0, dotted_key.find('.'));
  return std::find(std::begin(kVariantKeys), std::end(kVariantKeys), first) != std::end(kVariantKeys);
}

// One variant: the base document with its overrides applied, parsed into a config.
ExperimentConfig parse_config(const YamlNode& r) {
  r.allow_only({"name", "kind", "worlds", "strategies", "trials", "runs", "episodes", "mapping", "time_limit_minutes",
                "discovery_limit_minutes", "scales", "params", "maps", "robot", "trajectories", "decisions"});
  const std::string& file = r.file();
  ExperimentConfig c;
  c.file = file;
  const fs::path base = fs::path(file).parent_path();

  c.name = r.at("name").as_string();
  check_name(r.at("name"), c.name, {"trials", "maps", "worlds", "variants"});

  const std::string kind = r.at("kind").as_string();
  if (kind == "path_efficiency") {
    c.kind = ExperimentKind::path_efficiency;
  } else if (kind == "policy_learning") {
    c.kind = ExperimentKind::policy_learning;
  } else {
    r.at("kind").fail("expected path_efficiency or policy_learning, got '" + kind + "'");
  }

  // Model parameters first: scales build on them.
  if (auto p = r.find("params")) apply_params(*p, c.params, false);
  check_params(r.find("params").value_or(r), c.params);

  if (auto scales = r.find("scales")) {
    if (scales->size() == 0 || scales->size() > static_cast<std::size_t>(kMaxScales))
      scales->fail("needs 1 to " + std::to_string(kMaxScales) + " scales");
    for (std::size_t i = 0; i < scales->size(); ++i) {
      const YamlNode s = (*scales)[i];
      s.allow_only({"name", "sigma_r", "place_cells", "params"});
      model::ScaleSpec spec{s.at("name").as_string(), c.params};
      check_name(s.at("name"), spec.name, {"multiscale", "x", "y"});
      spec.params.sigma_r = s.at("sigma_r").positive_double();
      spec.params.place_cells = positive_int(s.at("place_cells"), kMaxPlaceCells);
      if (auto p = s.find("params")) apply_params(*p, spec.params, true);
      check_params(s.find("params").value_or(s), spec.params);
      for (const auto& other : c.scales)
        if (other.name == spec.name) s.at("name").fail("duplicate scale name '" + spec.name + "'");
      c.scales.push_back(spec);
    }
  } else {
    c.scales = model::default_scales(c.params);
  }

  const YamlNode strategies = r.at("strategies");
  if (strategies.size() == 0) strategies.fail("needs at least one strategy");
  for (std::size_t i = 0; i < strategies.size(); ++i) {
    const YamlNode s = strategies[i];
    model::StrategySpec spec;
    if (s.raw().IsScalar()) {
      spec.name = s.as_string();
      if (spec.name == "multiscale") {
        for (const auto& sc : c.scales) spec.scales.push_back(sc.name);
      } else {
        bool found = false;
        for (const auto& sc : c.scales) found = found || sc.name == spec.name;
        if (!found) s.fail("unknown strategy '" + spec.name + "' (a scale name, 'multiscale', or {name, scales})");
        spec.scales = {spec.name};
      }
    } else {
      s.allow_only({"name", "scales"});
      spec.name = s.at("name").as_string();
      check_name(s.at("name"), spec.name);
      const YamlNode list = s.at("scales");
      if (list.size() == 0) list.fail("needs at least one scale");
      for (std::size_t j = 0; j < list.size(); ++j) {
        const std::string n = list[j].as_string();
        bool found = false;
        for (const auto& sc : c.scales) found = found || sc.name == n;
        if (!found) list[j].fail("unknown scale '" + n + "'");
        spec.scales.push_back(n);
      }
    }
    for (const auto& other : c.strategies)
      if (other.name == spec.name) s.fail("duplicate strategy '" + spec.name + "'");
    c.strategies.push_back(spec);
  }

  const YamlNode worlds = r.at("worlds");
  if (worlds.size() == 0) worlds.fail("needs at least one world");
  for (std::size_t i = 0; i < worlds.size(); ++i) {
    WorldEntry w;
    w.path = worlds[i].as_string();
    w.file = (fs::path(w.path).is_absolute() ? fs::path(w.path) : base / w.path).lexically_normal().string();
    std::string why;
    if (!read_input_file(w.file, w.text, why)) worlds[i].fail("world file '" + w.file + "' " + why);
    w.spec = parse_world(YamlNode::load_string(w.text, w.file));
    for (const auto& other : c.worlds)
      if (other.spec.name == w.spec.name) worlds[i].fail("two worlds are named '" + w.spec.name + "'");
    c.worlds.push_back(std::move(w));
  }

  if (c.kind == ExperimentKind::path_efficiency) {
    c.trials = positive_int(r.at("trials"), kMaxTrials);
    for (const char* k : {"runs", "episodes"})
      if (r.has(k)) r.at(k).fail("is for policy_learning experiments (path_efficiency uses trials)");
  } else {
    c.runs = positive_int(r.at("runs"), kMaxRuns);
    c.episodes = positive_int(r.at("episodes"), kMaxEpisodes);
    if (r.has("trials")) r.at("trials").fail("is for path_efficiency experiments (policy_learning uses runs and episodes)");
  }

  if (auto m = (c.kind == ExperimentKind::path_efficiency ? std::optional<YamlNode>(r.at("mapping")) : r.find("mapping"))) {
    m->allow_only({"oja_hours", "adjacency_hours"});
    c.oja_hours = at_most(m->at("oja_hours"), m->at("oja_hours").nonnegative_double(), kMaxMappingHours, "hours");
    c.adjacency_hours =
        at_most(m->at("adjacency_hours"), m->at("adjacency_hours").nonnegative_double(), kMaxMappingHours, "hours");
  }
  c.time_limit_minutes =
      at_most(r.at("time_limit_minutes"), r.at("time_limit_minutes").positive_double(), kMaxTimeLimitMinutes, "minutes");
  if (auto d = r.find("discovery_limit_minutes"))
    c.discovery_limit_minutes = at_most(*d, d->positive_double(), kMaxDiscoveryLimitMinutes, "minutes");

  if (auto m = r.find("maps")) {
    m->allow_only({"enabled", "resolution", "episodes"});
    if (auto e = m->find("enabled")) c.maps = e->as_bool();
    if (auto res = m->find("resolution")) {
      c.map_resolution = res->positive_double();
      if (c.map_resolution < kMinMapResolution || c.map_resolution > kMaxMapResolution)
        res->fail("must be in " + shortest(kMinMapResolution) + ".." + shortest(kMaxMapResolution) + " m (got " +
                  res->raw().Scalar() + ")");
    }
    if (auto eps = m->find("episodes")) {
      c.map_episodes.clear();
      for (std::size_t i = 0; i < eps->size(); ++i) {
        c.map_episodes.push_back(static_cast<int>((*eps)[i].as_int(0, kMaxEpisodes - 1)));
      }
    }
  }
  if (c.kind == ExperimentKind::policy_learning) {
    // Episodes beyond the experiment's end are dropped (e.g. 50 in a 6-episode run).
    std::erase_if(c.map_episodes, [&](int e) { return e >= c.episodes; });
  }
  if (auto t = r.find("trajectories")) c.trajectories = t->as_bool();
  if (auto d = r.find("decisions")) {
    c.decisions = d->as_bool();
    if (c.decisions && !c.trajectories)
      throw ConfigError(file, "decisions", "needs trajectories: true (a trial's decisions are kept with its path)");
  }
  if (auto rb = r.find("robot")) {
    rb->allow_only({"range_noise", "heading_noise_deg"});
    if (auto n = rb->find("range_noise")) c.robot.range_noise = n->nonnegative_double();
    if (auto n = rb->find("heading_noise_deg")) c.robot.heading_noise_deg = n->nonnegative_double();
  }

  c.resolved_yaml = emit_resolved(c);
  c.hash = hex64(hash_with_worlds(c.resolved_yaml, c.worlds));
  c.mapping_key = mapping_key(c);
  for (std::size_t w = 0; w < c.worlds.size(); ++w) c.network_keys.push_back(network_key(c, w));
  return c;
}

// The default scales written into the document, so that overrides can address
// them by name (scales.medium.place_cells) as if the file had listed them.
void materialise_scales(YAML::Node root) {
  if (root["scales"]) return;
  YAML::Node list(YAML::NodeType::Sequence);
  for (const auto& s : model::default_scales(model::ModelParams{})) {
    YAML::Node entry;
    entry["name"] = s.name;
    entry["sigma_r"] = s.params.sigma_r;
    entry["place_cells"] = s.params.place_cells;
    list.push_back(entry);
  }
  root["scales"] = list;
}

struct VariantSpec {
  std::string name;
  std::vector<std::string> profiles;
  std::vector<std::pair<std::string, YAML::Node>> sets;  // dotted key, value
  std::string where;  // for error messages
};

std::string flow_text(const YAML::Node& n) {
  YAML::Emitter out;
  out << YAML::Flow << n;
  return out.c_str();
}

const Profile& profile_or_fail(const YamlNode& node) {
  const std::string name = node.as_string();
  if (const Profile* p = find_profile(name)) return *p;
  std::string list;
  for (const auto& p : profiles()) list += (list.empty() ? "" : ", ") + p.name;
  node.fail("unknown profile '" + name + "' (known: " + list + ")");
}

std::vector<VariantSpec> read_variants(const YamlNode& r) {
  std::vector<VariantSpec> out;
  std::vector<std::string> common_profiles;
  if (auto p = r.find("profile")) common_profiles.push_back(profile_or_fail(*p).name);
  const auto list = r.find("variants");
  if (!list) {
    out.push_back({"default", common_profiles, {}, "default"});
    return out;
  }
  if (list->size() == 0) list->fail("needs at least one variant");
  if (list->size() > 1000) list->fail("at most 1000 variants");
  for (std::size_t i = 0; i < list->size(); ++i) {
    const YamlNode v = (*list)[i];
    v.allow_only({"name", "profile", "set"});
    VariantSpec spec;
    spec.name = v.at("name").as_string();
    check_name(v.at("name"), spec.name);
    spec.where = "variants." + spec.name;
    for (const auto& other : out)
      if (other.name == spec.name) v.at("name").fail("duplicate variant '" + spec.name + "'");
    spec.profiles = common_profiles;
    if (auto p = v.find("profile")) spec.profiles.push_back(profile_or_fail(*p).name);
    if (auto set = v.find("set")) {
      set->expect_map();
      for (const std::string& key : set->keys()) {
        if (!variant_key(key)) {
          const std::string first = key.substr(0, key.find('.'));
          std::string allowed;
          for (const char* k : kVariantKeys) allowed += (allowed.empty() ? "" : ", ") + std::string(k);
          set->at(key).fail("a variant may not change '" + first + "': every variant runs the same tasks (allowed: " +
                            allowed + ")");
        }
        spec.sets.emplace_back(key, set->raw()[key]);
      }
    }
    out.push_back(std::move(spec));
  }
  return out;
}

std::vector<std::uint64_t> read_root_seeds(const YamlNode& r) {
  std::vector<std::uint64_t> seeds;
  auto one = [&](const YamlNode& n) {
    const long long v = n.as_int(0, std::numeric_limits<long long>::max());
    if (std::find(seeds.begin(), seeds.end(), static_cast<std::uint64_t>(v)) != seeds.end())
      n.fail("root seed " + std::to_string(v) + " is listed twice");
    seeds.push_back(static_cast<std::uint64_t>(v));
  };
  if (r.has("seed") && r.has("root_seeds")) r.at("root_seeds").fail("give either seed or root_seeds, not both");
  if (auto list = r.find("root_seeds")) {
    if (list->size() == 0 || list->size() > 1000) list->fail("needs 1 to 1000 root seeds");
    for (std::size_t i = 0; i < list->size(); ++i) one((*list)[i]);
  } else {
    one(r.at("seed"));
  }
  return seeds;
}

// The task list must be the same in every variant.
void check_same_tasks(const Experiment& e, const Variant& v) {
  const ExperimentConfig& a = e.base();
  const ExperimentConfig& b = v.config;
  auto fail = [&](const std::string& what) {
    throw ConfigError(e.file, "variants." + v.name, what + " differs from variant " + e.variants.front().name +
                                                        "'s: every variant runs the same tasks");
  };
  if (a.trials != b.trials || a.runs != b.runs || a.episodes != b.episodes) fail("the task count");
  if (a.worlds.size() != b.worlds.size()) fail("the world list");
  for (std::size_t i = 0; i < a.worlds.size(); ++i)
    if (a.worlds[i].spec.name != b.worlds[i].spec.name) fail("the world list");
  if (a.strategies.size() != b.strategies.size()) fail("the strategy list");
  for (std::size_t i = 0; i < a.strategies.size(); ++i)
    if (a.strategies[i].name != b.strategies[i].name) fail("the strategy list");
  if (a.scales.size() != b.scales.size()) fail("the scale list");
  for (std::size_t i = 0; i < a.scales.size(); ++i)
    if (a.scales[i].name != b.scales[i].name) fail("the scale list");
}

// The file's document parsed afresh from its text (YAML::Clone would lose the marks
// that give errors their lines), with the --set overrides applied; each override's
// value goes into `origins`, so that an error in it names the --set, not a line.
YAML::Node document_with_sets(const std::string& text, const std::string& file, const std::vector<std::string>& overrides,
                              std::vector<ValueOrigin>& origins) {
  YAML::Node root = YamlNode::load_string(text, file).raw();
  // A scale is set by name (--set scales.medium.place_cells=500) in a file that lists
  // none as in one that does, as a variant's set or a profile does it.
  for (const auto& o : overrides)
    if (o.rfind("scales.", 0) == 0) materialise_scales(root);
  for (const auto& o : overrides) {
    // --set seed=N or --set root_seeds=[...] replaces the file's choice of the two.
    if (o.rfind("seed=", 0) == 0) root.remove("root_seeds");
    if (o.rfind("root_seeds=", 0) == 0) root.remove("seed");
    origins.push_back(apply_assignment(root, "--set", o));
  }
  return root;
}

std::string emit_experiment(const Experiment& e) {
  YAML::Emitter out;
  out << YAML::BeginMap;
  out << YAML::Key << "name" << YAML::Value << e.name;
  out << YAML::Key << "kind" << YAML::Value << kind_name(e.kind);
  out << YAML::Key << "root_seeds" << YAML::Value << YAML::Flow << YAML::BeginSeq;
  for (auto s : e.root_seeds) out << s;
  out << YAML::EndSeq;
  out << YAML::Key << "variants" << YAML::Value << YAML::BeginSeq;
  for (const auto& v : e.variants) {
    out << YAML::BeginMap << YAML::Key << "name" << YAML::Value << v.name;
    out << YAML::Key << "overrides" << YAML::Value << YAML::Flow << YAML::Load(v.overrides);
    out << YAML::Key << "config_hash" << YAML::Value << v.config.hash;
    out << YAML::Key << "config" << YAML::Value << YAML::Load(v.config.resolved_yaml);
    out << YAML::EndMap;
  }
  out << YAML::EndSeq << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

// "56.2 MiB" below a GiB, "301.05 GiB" from there.
std::string gib(double bytes) {
  char buf[32];
  const double mib = bytes / (1024.0 * 1024.0);
  if (mib < 1024.0) std::snprintf(buf, sizeof buf, "%.1f MiB", mib);
  else std::snprintf(buf, sizeof buf, "%.2f GiB", mib / 1024.0);
  return buf;
}

double physical_memory_bytes() {
  const long pages = sysconf(_SC_PHYS_PAGES), page = sysconf(_SC_PAGE_SIZE);
  return pages > 0 && page > 0 ? static_cast<double>(pages) * static_cast<double>(page) : 0.0;
}

}  // namespace

std::string describe(const MemoryEstimate& m) {
  return gib(m.total()) + " per task (model weights " + gib(m.weights) + ", one map set " + gib(m.maps) +
         ", one trajectory " + gib(m.trajectory) + ")";
}

MemoryEstimate estimate_memory(const Experiment& e) {
  MemoryEstimate most;
  for (const auto& v : e.variants) {
    const MemoryEstimate m = estimate_memory(v.config);
    if (m.total() > most.total()) most = m;
  }
  return most;
}

MemoryEstimate estimate_memory(const ExperimentConfig& c) {
  MemoryEstimate m;
  double map_cells = 0.0;  // grid points of the largest world's map
  for (const auto& w : c.worlds)
    map_cells = std::max(map_cells, std::max(1.0, std::floor(w.spec.size_x / c.map_resolution + 1e-9)) *
                                        std::max(1.0, std::floor(w.spec.size_y / c.map_resolution + 1e-9)));
  for (const auto& s : c.scales) {
    // w_pb (n x 8 distances), the adjacency (held as two n x n matrices), the reward weights.
    const double n = s.params.place_cells;
    const double n_bvc = static_cast<double>(model::kHeadings) * s.params.bvc_distances;
    m.weights += 4.0 * (n * n_bvc + 2.0 * n * n + 2.0 * n);
    if (c.maps) m.maps += 4.0 * (n + 1.0) * map_cells;
  }
  if (c.kind == ExperimentKind::policy_learning && c.params.timeout_learning == model::TimeoutLearning::discarded)
    m.weights *= 2.0;  // the snapshot an episode is undone to
  if (c.kind == ExperimentKind::path_efficiency && c.params.trial_learning == model::TrialLearning::oja_and_adjacency)
    m.weights *= 2.0;  // the trial's own copy of the mapped weights (a strategy holds at most every scale)
  const double step_s = c.robot.physics_dt * c.robot.ticks_per_control * c.robot.controls_per_step;
  const double longest_s = 60.0 * std::max(c.time_limit_minutes, c.discovery_limit_minutes);
  if (c.trajectories) m.trajectory = (3.0 * sizeof(float) + 1.0) * std::ceil(longest_s / step_s);
  // A decision every decision_steps steps at most (a strategy has at most every scale).
  if (c.decisions)
    m.trajectory += sizeof(float) * model::decision_width(c.scales.size()) *
                    std::ceil(longest_s / step_s / std::max(1, c.params.decision_steps));
  return m;
}

namespace {

// The top-level keys a variant's document drops: they belong to the experiment as a
// whole (its seeds, its output, the variants themselves), not to one configuration.
constexpr const char* kExperimentOnlyKeys[] = {"seed", "root_seeds", "output", "profile", "variants"};

}  // namespace

Experiment load_experiment(const std::string& file, const std::vector<std::string>& given) {
  std::string text, why;
  if (!read_input_file(file, text, why))
    throw ConfigError(file, "", why == "not found" ? "cannot open the file (does it exist?)" : "the file " + why);
  // A key set twice on the command line takes its last value, as a script that adds
  // its own --set after the user's expects.
  std::vector<std::string> overrides;
  for (std::size_t i = 0; i < given.size(); ++i) {
    bool later = false;
    for (std::size_t j = i + 1; j < given.size() && !later; ++j)
      later = assignment_key("--set", given[i]) == assignment_key("--set", given[j]);
    if (!later) overrides.push_back(given[i]);
  }
  auto origins = std::make_shared<std::vector<ValueOrigin>>();
  YAML::Node root = document_with_sets(text, file, overrides, *origins);
  const YamlNode r(root, file, "", origins);
  r.allow_only({"name", "kind", "worlds", "strategies", "trials", "runs", "episodes", "mapping", "time_limit_minutes",
                "discovery_limit_minutes", "seed", "root_seeds", "output", "scales", "params", "maps", "robot",
                "trajectories", "decisions", "profile", "variants"});

  Experiment e;
  e.file = file;
  e.root_seeds = read_root_seeds(r);
  const std::vector<VariantSpec> specs = read_variants(r);

  for (const VariantSpec& spec : specs) {
    auto vorigins = std::make_shared<std::vector<ValueOrigin>>();
    YAML::Node vroot = document_with_sets(text, file, overrides, *vorigins);
    for (const char* k : kExperimentOnlyKeys) vroot.remove(k);
    YAML::Node record(YAML::NodeType::Map);  // the overrides, as recorded with the results
    if (!spec.profiles.empty() || !spec.sets.empty()) materialise_scales(vroot);
    for (const std::string& name : spec.profiles) {
      if (spec.profiles.size() == 1) record["profile"] = name;
      else record["profiles"].push_back(name);
      for (const auto& o : find_profile(name)->overrides())
        vorigins->push_back(apply_assignment(vroot, "profile " + name + ":", o));
    }
    for (const auto& [key, value] : spec.sets) {
      set_dotted(vroot, file + ": " + spec.where + ".set", key, value);
      record[key] = value;
    }
    // The command line has the last word: its --set values of the keys a variant may
    // change win over a profile's and a variant's, so they are applied again after them,
    // and the record lists them, last, as overrides of this variant too. Its other keys
    // (the experiment's own, and the tasks: trials, worlds, the name...) are every
    // variant's alike: the document already holds them, and the resolved experiment
    // records them.
    for (const std::string& o : overrides) {
      const std::string key = assignment_key("--set", o);
      if (!variant_key(key)) continue;
      if (!spec.profiles.empty() || !spec.sets.empty()) vorigins->push_back(apply_assignment(vroot, "--set", o));
      record[key] = YAML::Load(o.substr(key.size() + 1));  // valid: the document took it
    }
    Variant v;
    v.name = spec.name;
    v.overrides = flow_text(record);
    try {
      v.config = parse_config(YamlNode(vroot, file, "", vorigins));
    } catch (const ConfigError& err) {
      if (spec.profiles.empty() && spec.sets.empty()) throw;
      std::string what = err.what();
      if (what.rfind(file + ": ", 0) == 0) what = what.substr(file.size() + 2);
      throw ConfigError(file, spec.where, "with this variant's overrides: " + what);
    }
    e.variants.push_back(std::move(v));
    if (e.variants.size() > 1) check_same_tasks(e, e.variants.back());
  }
  e.name = e.base().name;
  e.kind = e.base().kind;

  if (auto out = r.find("output")) {
    const std::string output = out->as_string();
    if (output.empty()) out->fail("must name a file");
    const fs::path base = fs::path(file).parent_path();
    e.output = (fs::path(output).is_absolute() ? fs::path(output) : base / output).lexically_normal().string();
  }

  // Refused when one task alone would not fit in this machine's memory.
  const MemoryEstimate most = estimate_memory(e);
  const double physical = physical_memory_bytes();
  if (physical > 0 && most.total() > physical) {
    const char* key = most.maps >= most.weights && most.maps >= most.trajectory ? "maps.resolution"
                      : most.weights >= most.trajectory                        ? "scales"
                                                                               : "time_limit_minutes";
    throw ConfigError(file, key, "needs about " + describe(most) + ", more than this machine's " + gib(physical) +
                                     " of memory (docs/experiments.md, Memory)");
  }

  e.resolved_yaml = emit_experiment(e);
  e.hash = hex64(hash_with_worlds(e.resolved_yaml, e.base().worlds));
  return e;
}

}  // namespace msnav
