#include "experiment/experiment_config.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "common/rng.h"
#include "experiment/world_file.h"
#include "experiment/yaml_reader.h"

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

const model::ScaleSpec& ExperimentConfig::scale(const std::string& n) const { return scales.at(scale_index(n)); }

int ExperimentConfig::scale_index(const std::string& n) const {
  for (std::size_t i = 0; i < scales.size(); ++i)
    if (scales[i].name == n) return static_cast<int>(i);
  throw std::out_of_range("no scale " + n);
}

namespace {

// Applies "a.b.c=value" to the document, creating maps on the way.
void apply_override(YAML::Node root, const std::string& file, const std::string& assignment) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0)
    throw ConfigError("--set " + assignment, "", "expected key=value (dotted keys, e.g. params.d_safe=0.8)");
  const std::string key = assignment.substr(0, eq);
  YAML::Node value;
  try {
    value = YAML::Load(assignment.substr(eq + 1));
  } catch (const YAML::Exception& e) {
    throw ConfigError("--set " + key, "", "the value is not valid YAML: " + e.msg);
  }
  std::vector<std::string> parts;
  std::stringstream in(key);
  for (std::string part; std::getline(in, part, '.');) {
    if (part.empty()) throw ConfigError("--set " + key, "", "empty key component");
    parts.push_back(part);
  }
  // yaml-cpp nodes are handles: walk down by reassigning a handle to each child.
  std::vector<YAML::Node> chain{root};
  for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
    YAML::Node parent = chain.back();
    if (parent[parts[i]] && !parent[parts[i]].IsMap())
      throw ConfigError(file, key, "--set cannot descend into '" + parts[i] + "', which is not a mapping");
    if (!parent[parts[i]]) parent[parts[i]] = YAML::Node(YAML::NodeType::Map);
    chain.push_back(parent[parts[i]]);
  }
  chain.back()[parts.back()] = value;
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

int positive_int(const YamlNode& n, long long max = 1000000) {
  const long long v = n.as_int();
  if (v < 1 || v > max) n.fail("must be an integer in 1.." + std::to_string(max));
  return static_cast<int>(v);
}

std::string emit_resolved(const ExperimentConfig& c) {
  YAML::Emitter out;
  out.SetDoublePrecision(17);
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
  out << YAML::Key << "mapping" << YAML::Value << YAML::Flow << YAML::BeginMap << YAML::Key << "oja_hours"
      << YAML::Value << c.oja_hours << YAML::Key << "adjacency_hours" << YAML::Value << c.adjacency_hours << YAML::EndMap;
  out << YAML::Key << "time_limit_minutes" << YAML::Value << c.time_limit_minutes;
  out << YAML::Key << "discovery_limit_minutes" << YAML::Value << c.discovery_limit_minutes;
  out << YAML::Key << "seed" << YAML::Value << c.seed;
  out << YAML::Key << "maps" << YAML::Value << YAML::Flow << YAML::BeginMap << YAML::Key << "enabled" << YAML::Value
      << c.maps << YAML::Key << "resolution" << YAML::Value << c.map_resolution << YAML::Key << "episodes" << YAML::Value
      << YAML::Flow << c.map_episodes << YAML::EndMap;
  out << YAML::Key << "robot" << YAML::Value << YAML::Flow << YAML::BeginMap << YAML::Key << "range_noise" << YAML::Value
      << c.robot.range_noise << YAML::Key << "heading_noise_deg" << YAML::Value << c.robot.heading_noise_deg << YAML::EndMap;
  out << YAML::Key << "scales" << YAML::Value << YAML::BeginSeq;
  for (const auto& s : c.scales) {
    out << YAML::BeginMap << YAML::Key << "name" << YAML::Value << s.name;
    out << YAML::Key << "params" << YAML::Value << YAML::BeginMap;
    for (const auto& n : model::param_names()) {
      const std::string v = model::get_param(s.params, n);
      if (model::is_scale_param(n) || v != model::get_param(c.params, n)) out << YAML::Key << n << YAML::Value << v;
    }
    out << YAML::EndMap << YAML::EndMap;
  }
  out << YAML::EndSeq;
  out << YAML::Key << "params" << YAML::Value << YAML::BeginMap;
  for (const auto& n : model::param_names()) {
    if (!model::is_scale_param(n)) out << YAML::Key << n << YAML::Value << model::get_param(c.params, n);
  }
  out << YAML::EndMap;
  out << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

}  // namespace

ExperimentConfig load_experiment(const std::string& file, const std::vector<std::string>& overrides) {
  YamlNode doc = YamlNode::load_file(file);
  YAML::Node root = YAML::Clone(doc.raw());
  for (const auto& o : overrides) apply_override(root, file, o);
  const YamlNode r(root, file, "");

  r.allow_only({"name", "kind", "worlds", "strategies", "trials", "runs", "episodes", "mapping", "time_limit_minutes",
                "discovery_limit_minutes", "seed", "output", "scales", "params", "maps", "robot"});
  ExperimentConfig c;
  c.file = file;
  const fs::path base = fs::path(file).parent_path();

  c.name = r.at("name").as_string();
  if (c.name.empty() || c.name.size() > 63 ||
      !std::all_of(c.name.begin(), c.name.end(), [](char ch) { return std::isalnum(static_cast<unsigned char>(ch)) || ch == '_' || ch == '-'; }))
    r.at("name").fail("must be 1 to 63 letters, digits, '_' or '-'");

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
    if (scales->size() == 0) scales->fail("needs at least one scale");
    for (std::size_t i = 0; i < scales->size(); ++i) {
      const YamlNode s = (*scales)[i];
      s.allow_only({"name", "sigma_r", "place_cells", "params"});
      model::ScaleSpec spec{s.at("name").as_string(), c.params};
      spec.params.sigma_r = s.at("sigma_r").positive_double();
      spec.params.place_cells = positive_int(s.at("place_cells"), 20000);
      if (auto p = s.find("params")) apply_params(*p, spec.params, true);
      check_params(s.find("params").value_or(s), spec.params);
      for (const auto& other : c.scales)
        if (other.name == spec.name) s.at("name").fail("duplicate scale name '" + spec.name + "'");
      if (spec.name.empty() || spec.name == "multiscale") s.at("name").fail("a scale may not be called '" + spec.name + "'");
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
    std::ifstream in(w.file, std::ios::binary);
    if (!in) worlds[i].fail("world file '" + w.file + "' not found");
    std::stringstream text;
    text << in.rdbuf();
    w.text = text.str();
    w.spec = parse_world(YamlNode::load_string(w.text, w.file));
    for (const auto& other : c.worlds)
      if (other.spec.name == w.spec.name) worlds[i].fail("two worlds are named '" + w.spec.name + "'");
    c.worlds.push_back(std::move(w));
  }

  if (c.kind == ExperimentKind::path_efficiency) {
    c.trials = positive_int(r.at("trials"));
    for (const char* k : {"runs", "episodes"})
      if (r.has(k)) r.at(k).fail("is for policy_learning experiments (path_efficiency uses trials)");
  } else {
    c.runs = positive_int(r.at("runs"));
    c.episodes = positive_int(r.at("episodes"));
    if (r.has("trials")) r.at("trials").fail("is for path_efficiency experiments (policy_learning uses runs and episodes)");
  }

  if (auto m = (c.kind == ExperimentKind::path_efficiency ? std::optional<YamlNode>(r.at("mapping")) : r.find("mapping"))) {
    m->allow_only({"oja_hours", "adjacency_hours"});
    c.oja_hours = m->at("oja_hours").nonnegative_double();
    c.adjacency_hours = m->at("adjacency_hours").nonnegative_double();
    if (c.oja_hours > 1000 || c.adjacency_hours > 1000) m->fail("mapping hours must be at most 1000");
  }
  c.time_limit_minutes = r.at("time_limit_minutes").positive_double();
  if (auto d = r.find("discovery_limit_minutes")) c.discovery_limit_minutes = d->positive_double();
  const long long seed = r.at("seed").as_int();
  if (seed < 0) r.at("seed").fail("must not be negative");
  c.seed = static_cast<std::uint64_t>(seed);

  const std::string output = r.at("output").as_string();
  if (output.empty()) r.at("output").fail("must name a file");
  c.output = (fs::path(output).is_absolute() ? fs::path(output) : base / output).lexically_normal().string();

  if (auto m = r.find("maps")) {
    m->allow_only({"enabled", "resolution", "episodes"});
    if (auto e = m->find("enabled")) c.maps = e->as_bool();
    if (auto res = m->find("resolution")) {
      c.map_resolution = res->positive_double();
      if (c.map_resolution > 10) res->fail("must be at most 10 m");
    }
    if (auto eps = m->find("episodes")) {
      c.map_episodes.clear();
      for (std::size_t i = 0; i < eps->size(); ++i) {
        const long long e = (*eps)[i].as_int();
        if (e < 0) (*eps)[i].fail("must not be negative");
        c.map_episodes.push_back(static_cast<int>(e));
      }
    }
  }
  if (c.kind == ExperimentKind::policy_learning) {
    // Episodes beyond the experiment's end are dropped (e.g. 50 in a 6-episode run).
    std::erase_if(c.map_episodes, [&](int e) { return e >= c.episodes; });
  }
  if (auto rb = r.find("robot")) {
    rb->allow_only({"range_noise", "heading_noise_deg"});
    if (auto n = rb->find("range_noise")) c.robot.range_noise = n->nonnegative_double();
    if (auto n = rb->find("heading_noise_deg")) c.robot.heading_noise_deg = n->nonnegative_double();
  }

  c.resolved_yaml = emit_resolved(c);
  std::uint64_t h = hash_string(c.resolved_yaml);
  for (const auto& w : c.worlds) h = hash_combine(h, hash_string(w.text));
  c.hash = hex64(h);
  return c;
}

}  // namespace msnav
