#include "experiment/networks.h"

#include <Eigen/Core>

#include <stdexcept>

#include "experiment/config_error.h"
#include "experiment/hdf5.h"
#include "experiment/results.h"
#include "msnav_version.h"

namespace msnav {

namespace {

using RowMajor = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

void write_vector(const h5::File& f, const std::string& path, const Eigen::VectorXf& v) {
  h5::write_floats(f, path, {static_cast<hsize_t>(v.size())}, v.data(), false);
}

void write_matrix(const h5::File& f, const std::string& path, const RowMajor& m) {
  h5::write_floats(f, path, {static_cast<hsize_t>(m.rows()), static_cast<hsize_t>(m.cols())}, m.data(), true);
}

void write_indices(const h5::File& f, const std::string& path, const std::vector<int>& v) {
  const std::vector<std::int32_t> data(v.begin(), v.end());
  h5::write_int32(f, path, {static_cast<hsize_t>(data.size())}, data.data());
}

// A: rows 2i of the interleaved tensor, B: rows 2i + 1 (model/adjacency.h).
RowMajor adjacency_part(const model::Adjacency& adj, int part) {
  const int n = adj.size();
  RowMajor m(n, n);
  for (int i = 0; i < n; ++i) m.row(i) = adj.ab.row(2 * i + part);
  return m;
}

void write_scale(const h5::File& f, const std::string& g, const model::ScaleWeights& w, const model::ScaleActivity& a) {
  write_matrix(f, g + "/w_pb", w.w_pb);
  write_matrix(f, g + "/adjacency_a", adjacency_part(w.adjacency, 0));
  write_matrix(f, g + "/adjacency_b", adjacency_part(w.adjacency, 1));
  write_vector(f, g + "/reward", w.reward);
  write_vector(f, g + "/reward_lasting", w.reward_lasting);

  const std::string act = g + "/activity";
  h5::Handle group = h5::create_group(f, act);
  write_vector(f, act + "/bvc", a.bvc);
  write_vector(f, act + "/input", a.input);
  write_vector(f, act + "/s", a.s);
  write_vector(f, act + "/v", a.v);
  write_vector(f, act + "/u", a.u);
  write_vector(f, act + "/v_prev", a.v_prev);
  write_vector(f, act + "/v_decision", a.v_decision);
  write_indices(f, act + "/active", a.active);
  write_indices(f, act + "/traced", a.traced);
  h5::write_doubles(f, act + "/hd_trace", {a.hd_trace.size()}, a.hd_trace.data());
  RowMajor history(static_cast<Eigen::Index>(a.history.size()), a.v.size());
  for (std::size_t k = 0; k < a.history.size(); ++k) history.row(static_cast<Eigen::Index>(k)) = a.history[k].transpose();
  write_matrix(f, act + "/history", history);
  h5::write_attr(f, group, "has_prev", static_cast<std::int64_t>(a.has_prev));
  h5::write_attr(f, group, "valid_at_decision", static_cast<std::int64_t>(a.valid_at_decision));
  h5::write_attr(f, group, "reward_rate", a.reward_rate);
}

void write_network(const h5::File& f, const Experiment& e, const Mapping& m, const MappedWorld& mapped) {
  const ExperimentConfig& c = e.variants[m.variant].config;
  const std::uint64_t root = e.root_seeds[m.seed_index];
  const std::string& world = c.worlds[m.world].spec.name;
  const std::string g = network_group(e, m);
  h5::Handle group = h5::create_group(f, g);
  std::vector<std::string> sharing;
  for (const auto& v : e.variants)
    if (v.config.mapping_key == c.mapping_key) sharing.push_back(v.name);
  h5::write_attr(f, group, "network_key", c.network_keys[m.world]);
  h5::write_attr(f, group, "mapping_key", c.mapping_key);
  h5::write_attr(f, group, "root_seed", root);
  h5::write_attr(f, group, "world", world);
  h5::write_attr(f, group, "mapping_seed", mapping_seed(root, e.name, world));
  h5::write_attr(f, group, "variant", e.variants[m.variant].name);
  h5::write_attr(f, group, "variants", sharing);
  h5::write_attr(f, group, "config_hash", c.hash);
  h5::write_attr(f, group, "oja_hours", c.oja_hours);
  h5::write_attr(f, group, "adjacency_hours", c.adjacency_hours);
  std::vector<std::string> scales;
  for (const auto& s : c.scales) scales.push_back(s.name);
  h5::write_attr(f, group, "scale_names", scales);
  for (std::size_t i = 0; i < c.scales.size(); ++i)
    write_scale(f, g + "/scales/" + c.scales[i].name, *mapped.weights[i], mapped.activity[i]);

  const EpisodeResult& d = mapped.discovery;
  const std::string dg = g + "/discovery";
  h5::Handle disc = h5::create_group(f, dg);
  h5::write_attr(f, disc, "steps", d.steps);
  h5::write_attr(f, disc, "reached_goal", static_cast<std::int64_t>(d.reached_goal));
  h5::write_attr(f, disc, "timed_out", static_cast<std::int64_t>(d.timed_out));
  h5::write_attr(f, disc, "sim_time_s", d.sim_time_s);
  h5::write_floats(f, dg + "/trajectory", {d.trajectory.size() / 3, 3}, d.trajectory.data(), true);
  h5::write_int8(f, dg + "/dominant_scale", {d.dominant.size()}, d.dominant.data());
}

Eigen::VectorXf read_vector(const h5::File& f, const std::string& path, Eigen::Index n) {
  const std::vector<float> v = h5::read_floats(f, path);
  if (static_cast<Eigen::Index>(v.size()) != n)
    throw h5::Hdf5Error(path + " holds " + std::to_string(v.size()) + " values, not " + std::to_string(n));
  return Eigen::Map<const Eigen::VectorXf>(v.data(), n);
}

RowMajor read_matrix(const h5::File& f, const std::string& path, Eigen::Index rows, Eigen::Index cols) {
  const std::vector<hsize_t> d = h5::dims(f, path);
  if (d.size() != 2 || (rows >= 0 && static_cast<Eigen::Index>(d[0]) != rows) || static_cast<Eigen::Index>(d[1]) != cols)
    throw h5::Hdf5Error(path + " has the wrong shape");
  const std::vector<float> v = h5::read_floats(f, path);
  return Eigen::Map<const RowMajor>(v.data(), static_cast<Eigen::Index>(d[0]), cols);
}

std::vector<int> read_indices(const h5::File& f, const std::string& path, int n) {
  std::vector<int> out;
  for (std::int32_t i : h5::read_int32(f, path)) {
    if (i < 0 || i >= n) throw h5::Hdf5Error(path + " holds a cell index out of range");
    out.push_back(i);
  }
  return out;
}

void read_scale(const h5::File& f, const std::string& g, int n_place, model::ScaleWeights& w, model::ScaleActivity& a) {
  const std::vector<hsize_t> d = h5::dims(f, g + "/w_pb");
  if (d.size() != 2 || static_cast<int>(d[0]) != n_place)
    throw h5::Hdf5Error(g + "/w_pb is not " + std::to_string(n_place) + " place cells by the BVCs");
  const Eigen::Index n_bvc = static_cast<Eigen::Index>(d[1]);
  w.w_pb = read_matrix(f, g + "/w_pb", n_place, n_bvc);
  const RowMajor adj_a = read_matrix(f, g + "/adjacency_a", n_place, n_place);
  const RowMajor adj_b = read_matrix(f, g + "/adjacency_b", n_place, n_place);
  w.adjacency = model::Adjacency(n_place);
  for (int i = 0; i < n_place; ++i) {
    w.adjacency.ab.row(2 * i) = adj_a.row(i);
    w.adjacency.ab.row(2 * i + 1) = adj_b.row(i);
  }
  w.reward = read_vector(f, g + "/reward", n_place);
  w.reward_lasting = read_vector(f, g + "/reward_lasting", n_place);

  const std::string act = g + "/activity";
  a.bvc = read_vector(f, act + "/bvc", n_bvc);
  a.input = read_vector(f, act + "/input", n_place);
  a.s = read_vector(f, act + "/s", n_place);
  a.v = read_vector(f, act + "/v", n_place);
  a.u = read_vector(f, act + "/u", n_place);
  a.v_prev = read_vector(f, act + "/v_prev", n_place);
  a.v_decision = read_vector(f, act + "/v_decision", n_place);
  a.active = read_indices(f, act + "/active", n_place);
  a.traced = read_indices(f, act + "/traced", n_place);
  const std::vector<double> hd = h5::read_doubles(f, act + "/hd_trace");
  if (hd.size() != a.hd_trace.size()) throw h5::Hdf5Error(act + "/hd_trace is not one value per basis heading");
  std::copy(hd.begin(), hd.end(), a.hd_trace.begin());
  const RowMajor history = read_matrix(f, act + "/history", -1, n_place);
  a.history.clear();
  for (Eigen::Index k = 0; k < history.rows(); ++k) a.history.push_back(history.row(k).transpose());
  a.has_prev = h5::read_int_attr(f, act, "has_prev") != 0;
  a.valid_at_decision = h5::read_int_attr(f, act, "valid_at_decision") != 0;
  a.reward_rate = h5::read_double_attr(f, act, "reward_rate");
}

std::string describe(const std::string& world, std::uint64_t seed) {
  return "world " + world + ", root seed " + std::to_string(seed);
}

std::string joined(const std::vector<std::string>& files) {
  std::string s;
  for (const auto& f : files) s += (s.empty() ? "" : ", ") + f;
  return s;
}

}  // namespace

std::string network_group(const Experiment& e, const Mapping& m) {
  return "/networks/" + e.variants[m.variant].name + "/seed_" + std::to_string(e.root_seeds[m.seed_index]) + "/" +
         e.base().worlds[m.world].spec.name;
}

void write_networks_file(const std::string& path, const Experiment& e, const std::vector<Mapping>& mappings,
                         const std::vector<std::shared_ptr<const MappedWorld>>& networks, int shard_index,
                         int shard_count, const std::string& command_line) {
  h5::File f = h5::File::create(path);
  const hid_t root = f.id();
  h5::write_attr(f, root, "file_type", std::string(kNetworksFileType));
  h5::write_attr(f, root, "format_version", static_cast<std::int64_t>(kNetworksFormatVersion));
  h5::write_attr(f, root, "experiment", e.name);
  h5::write_attr(f, root, "config_yaml", e.resolved_yaml);
  h5::write_attr(f, root, "config_hash", e.hash);
  h5::write_attr(f, root, "numerics", numerics_fingerprint());
  h5::write_attr(f, root, "msnav_version", std::string(MSNAV_VERSION));
  h5::write_attr(f, root, "git_commit", std::string(MSNAV_GIT_COMMIT));
  h5::write_attr(f, root, "command_line", command_line);
  h5::write_attr(f, root, "shard_index", static_cast<std::int64_t>(shard_index));
  h5::write_attr(f, root, "shard_count", static_cast<std::int64_t>(shard_count));
  h5::write_attr(f, root, "mapping_count", static_cast<std::int64_t>(all_mappings(e).size()));
  h5::write_attr(f, root, "network_count", static_cast<std::int64_t>(mappings.size()));
  h5::Handle top = h5::create_group(f, "/networks");
  for (std::size_t i = 0; i < mappings.size(); ++i) write_network(f, e, mappings[i], *networks[i]);
  f.close();
}

NetworksHeader read_networks_header(const std::string& path) {
  try {
    h5::File f = h5::File::open_read(path);
    if (!h5::has_attr(f, "/", "file_type") || h5::read_string_attr(f, "/", "file_type") != kNetworksFileType)
      throw ConfigError(path, "file_type", "not an msnav network file (msnav map writes them)");
    const std::int64_t version = h5::read_int_attr(f, "/", "format_version");
    if (version != kNetworksFormatVersion)
      throw ConfigError(path, "format_version", "network format " + std::to_string(version) +
                                                    " is not supported (expected " +
                                                    std::to_string(kNetworksFormatVersion) + ")");
    NetworksHeader h;
    h.experiment = h5::read_string_attr(f, "/", "experiment");
    h.config_hash = h5::read_string_attr(f, "/", "config_hash");
    h.numerics = h5::read_string_attr(f, "/", "numerics");
    h.shard_index = static_cast<int>(h5::read_int_attr(f, "/", "shard_index"));
    h.shard_count = static_cast<int>(h5::read_int_attr(f, "/", "shard_count"));
    return h;
  } catch (const h5::Hdf5Error& err) {
    throw ConfigError(path, "", std::string("not a readable msnav network file (") + err.what() + ")");
  }
}

NetworkLibrary::NetworkLibrary(const std::vector<std::string>& files) : files_(files) {
  for (const std::string& file : files) {
    const NetworksHeader h = read_networks_header(file);
    if (h.numerics != numerics_fingerprint())
      throw ConfigError(file, "numerics", "was computed by another build (" + h.numerics + "; this one: " +
                                              numerics_fingerprint() +
                                              "), whose trials would differ from this build's: map again with this build");
    try {
      h5::File f = h5::File::open_read(file);
      for (const auto& variant : h5::members(f, "/networks"))
        for (const auto& seed : h5::members(f, "/networks/" + variant))
          for (const auto& world : h5::members(f, "/networks/" + variant + "/" + seed)) {
            const std::string g = "/networks/" + variant + "/" + seed + "/" + world;
            const Key key{h5::read_string_attr(f, g, "network_key"), h5::read_uint64_list_attr(f, g, "root_seed").at(0),
                          h5::read_string_attr(f, g, "world")};
            const auto [it, added] = entries_.emplace(key, Entry{file, g});
            // Within one file, mappings of equal network keys (variants that differ
            // only in their map settings) are the same network: keep the first.
            if (!added && it->second.file != file)
              throw ConfigError(file, "", "holds the network of " + describe(world, std::get<1>(key)) +
                                              " that " + it->second.file + " holds too: give each network once");
          }
    } catch (const h5::Hdf5Error& err) {
      throw ConfigError(file, "", std::string("is damaged: ") + err.what());
    } catch (const std::out_of_range&) {
      throw ConfigError(file, "root_seed", "is damaged: a network without its root seed");
    }
  }
}

void NetworkLibrary::require(const Experiment& e, const std::vector<Mapping>& needed) const {
  for (const Mapping& m : needed) {
    const ExperimentConfig& c = e.variants[m.variant].config;
    const std::uint64_t seed = e.root_seeds[m.seed_index];
    const std::string& world = c.worlds[m.world].spec.name;
    const std::string& needs = c.network_keys[m.world];
    if (entries_.count({needs, seed, world})) continue;
    const std::string which = describe(world, seed) + (e.variants.size() > 1 ? ", variant " + e.variants[m.variant].name : "");
    for (const auto& [key, entry] : entries_)
      if (std::get<1>(key) == seed && std::get<2>(key) == world)
        throw ConfigError(entry.file, "network_key",
                          "its network of " + describe(world, seed) +
                              " was mapped with another configuration, experiment name or world file (network key " +
                              std::get<0>(key) + "; this run needs " + needs +
                              "): map again with this experiment (msnav map)");
    std::string held;
    for (const auto& [key, entry] : entries_)
      held += (held.empty() ? "" : "; ") + describe(std::get<2>(key), std::get<1>(key));
    throw ConfigError(joined(files_), "", "no network of " + which + " (network key " + needs +
                                              "), which this run needs; the files hold " +
                                              (held.empty() ? "none" : held));
  }
}

std::shared_ptr<const MappedWorld> NetworkLibrary::load(const Experiment& e, const Mapping& m) const {
  const ExperimentConfig& c = e.variants[m.variant].config;
  const auto it = entries_.find({c.network_keys[m.world], e.root_seeds[m.seed_index], c.worlds[m.world].spec.name});
  if (it == entries_.end()) {
    require(e, {m});  // throws, saying what is missing
    throw std::logic_error("no network for a mapping require() accepted");
  }
  const Entry& entry = it->second;
  auto mapped = std::make_shared<MappedWorld>();
  try {
    h5::File f = h5::File::open_read(entry.file);
    for (const auto& scale : c.scales) {
      auto w = std::make_shared<model::ScaleWeights>();
      model::ScaleActivity a;
      read_scale(f, entry.group + "/scales/" + scale.name, scale.params.place_cells, *w, a);
      mapped->weights.push_back(std::move(w));
      mapped->activity.push_back(std::move(a));
    }
    const std::string dg = entry.group + "/discovery";
    EpisodeResult& d = mapped->discovery;
    d.steps = h5::read_int_attr(f, dg, "steps");
    d.reached_goal = h5::read_int_attr(f, dg, "reached_goal") != 0;
    d.timed_out = h5::read_int_attr(f, dg, "timed_out") != 0;
    d.sim_time_s = h5::read_double_attr(f, dg, "sim_time_s");
    d.trajectory = h5::read_floats(f, dg + "/trajectory");
    d.dominant = h5::read_int8(f, dg + "/dominant_scale");
  } catch (const h5::Hdf5Error& err) {
    throw ConfigError(entry.file, entry.group, std::string("is damaged: ") + err.what());
  }
  return mapped;
}

}  // namespace msnav
