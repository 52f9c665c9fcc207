#include "experiment/results.h"

#include <oneapi/tbb/version.h>
#include <unistd.h>

#include <Eigen/Core>
#include <algorithm>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <numeric>
#include <filesystem>
#include <set>
#include <stdexcept>
#include <tuple>

#include "common/angles.h"
#include "experiment/config_error.h"
#include "experiment/hdf5.h"
#include "experiment/results_units.h"
#include "model/agent.h"
#include "msnav_version.h"

namespace msnav {

namespace {

constexpr const char* kFileType = "msnav-results";

// A decisions table's width: the fixed columns (this build's, or the 4 of files written
// before the cooled column) and 16 per scale (model::decision_width).
bool decision_table_width(hsize_t width) {
  const auto per_scale = static_cast<hsize_t>(2 * model::kHeadings);
  for (const int fixed : {model::kDecisionFixedColumns, model::kDecisionFixedColumnsV1})
    if (width > static_cast<hsize_t>(fixed) && (width - fixed) % per_scale == 0) return true;
  return false;
}

struct PackedRow {
  char experiment[64];
  char variant[64];
  std::uint64_t root_seed;
  char world[64];
  char strategy[64];
  std::int32_t run;
  std::int32_t index;
  std::int32_t attempt;
  std::uint8_t replaced;
  std::uint64_t seed;
  std::int64_t steps;
  std::uint8_t reached_goal;
  std::uint8_t timed_out;
  double sim_time_s;
  double wall_time_s;
  std::uint8_t failed;
  char error[256];
  std::int64_t exploring_steps;
};

h5::Handle fixed_string(std::size_t n) {
  h5::Handle t(H5Tcopy(H5T_C_S1), H5Tclose);
  if (t.id() < 0 || H5Tset_size(t, n) < 0 || H5Tset_strpad(t, H5T_STR_NULLPAD) < 0)
    throw h5::Hdf5Error("HDF5 error: string type");
  return t;
}

// The /trials row type; without `exploring`, that of files written before the
// exploring_steps column (still read: their rows get -1).
h5::Handle row_type(bool exploring = true) {
  h5::Handle t(H5Tcreate(H5T_COMPOUND, sizeof(PackedRow)), H5Tclose);
  h5::Handle s64 = fixed_string(64), s256 = fixed_string(256);
  bool ok = t.id() >= 0;
  ok = ok && H5Tinsert(t, "experiment", HOFFSET(PackedRow, experiment), s64) >= 0;
  ok = ok && H5Tinsert(t, "variant", HOFFSET(PackedRow, variant), s64) >= 0;
  ok = ok && H5Tinsert(t, "root_seed", HOFFSET(PackedRow, root_seed), H5T_NATIVE_UINT64) >= 0;
  ok = ok && H5Tinsert(t, "world", HOFFSET(PackedRow, world), s64) >= 0;
  ok = ok && H5Tinsert(t, "strategy", HOFFSET(PackedRow, strategy), s64) >= 0;
  ok = ok && H5Tinsert(t, "run", HOFFSET(PackedRow, run), H5T_NATIVE_INT32) >= 0;
  ok = ok && H5Tinsert(t, "index", HOFFSET(PackedRow, index), H5T_NATIVE_INT32) >= 0;
  ok = ok && H5Tinsert(t, "attempt", HOFFSET(PackedRow, attempt), H5T_NATIVE_INT32) >= 0;
  ok = ok && H5Tinsert(t, "replaced", HOFFSET(PackedRow, replaced), H5T_NATIVE_UINT8) >= 0;
  ok = ok && H5Tinsert(t, "seed", HOFFSET(PackedRow, seed), H5T_NATIVE_UINT64) >= 0;
  ok = ok && H5Tinsert(t, "steps", HOFFSET(PackedRow, steps), H5T_NATIVE_INT64) >= 0;
  ok = ok && H5Tinsert(t, "reached_goal", HOFFSET(PackedRow, reached_goal), H5T_NATIVE_UINT8) >= 0;
  ok = ok && H5Tinsert(t, "timed_out", HOFFSET(PackedRow, timed_out), H5T_NATIVE_UINT8) >= 0;
  ok = ok && H5Tinsert(t, "sim_time_s", HOFFSET(PackedRow, sim_time_s), H5T_NATIVE_DOUBLE) >= 0;
  ok = ok && H5Tinsert(t, "wall_time_s", HOFFSET(PackedRow, wall_time_s), H5T_NATIVE_DOUBLE) >= 0;
  ok = ok && H5Tinsert(t, "failed", HOFFSET(PackedRow, failed), H5T_NATIVE_UINT8) >= 0;
  ok = ok && H5Tinsert(t, "error", HOFFSET(PackedRow, error), s256) >= 0;
  if (exploring) ok = ok && H5Tinsert(t, "exploring_steps", HOFFSET(PackedRow, exploring_steps), H5T_NATIVE_INT64) >= 0;
  if (!ok) throw h5::Hdf5Error("HDF5 error: building the /trials row type");
  return t;
}

void copy_text(char* dst, std::size_t n, const std::string& src) {
  std::memset(dst, 0, n);
  std::memcpy(dst, src.data(), std::min(n - 1, src.size()));
}

std::string text_of(const char* src, std::size_t n) { return std::string(src, strnlen(src, n)); }

std::string utc_now() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

std::string host_name() {
  char buf[256] = {0};
  if (gethostname(buf, sizeof buf - 1) != 0) return "unknown";
  return buf;
}

int order_of(const std::vector<std::string>& names, const std::string& n) {
  const auto it = std::find(names.begin(), names.end(), n);
  return it == names.end() ? static_cast<int>(names.size()) : static_cast<int>(it - names.begin());
}

void write_header(const h5::File& f, const ResultHeader& h) {
  const hid_t root = f.id();
  h5::write_attr(f, root, "file_type", std::string(kFileType));
  h5::write_attr(f, root, "format_version", static_cast<std::int64_t>(kFormatVersion));
  h5::write_attr(f, root, "kind", h.kind);
  h5::write_attr(f, root, "experiment", h.experiment);
  h5::write_attr(f, root, "config_yaml", h.config_yaml);
  h5::write_attr(f, root, "config_hash", h.config_hash);
  h5::write_attr(f, root, "scale_names", h.scale_names);
  h5::write_attr(f, root, "strategy_names", h.strategy_names);
  h5::write_attr(f, root, "world_names", h.world_names);
  h5::write_attr(f, root, "variant_names", h.variant_names);
  h5::write_attr(f, root, "root_seeds", h.root_seeds);
  h5::write_attr(f, root, "task_count", h.task_count);
  h5::write_attr(f, root, "shard_index", static_cast<std::int64_t>(h.shard_index));
  h5::write_attr(f, root, "shard_count", static_cast<std::int64_t>(h.shard_count));
  h5::write_attr(f, root, "msnav_version", std::string(MSNAV_VERSION));
  h5::write_attr(f, root, "git_commit", std::string(MSNAV_GIT_COMMIT));
  h5::write_attr(f, root, "hdf5_version", h5::library_version());
  h5::write_attr(f, root, "ode_version", std::string(MSNAV_ODE_VERSION));
  h5::write_attr(f, root, "eigen_version", std::to_string(EIGEN_WORLD_VERSION) + "." + std::to_string(EIGEN_MAJOR_VERSION) +
                                               "." + std::to_string(EIGEN_MINOR_VERSION));
  h5::write_attr(f, root, "tbb_version", std::string(TBB_VERSION_STRING));
  h5::write_attr(f, root, "yaml_cpp_version", std::string(MSNAV_YAML_CPP_VERSION));
  h5::write_attr(f, root, "numerics", h.numerics);
  h5::write_attr(f, root, "command_line", h.command_line);
  h5::write_attr(f, root, "threads", h.threads);
  h5::write_attr(f, root, "trajectories", static_cast<std::int64_t>(h.trajectories));
  h5::write_attr(f, root, "created_utc", utc_now());
  h5::write_attr(f, root, "host", host_name());
  for (const VariantRecord& v : h.variants) {
    h5::Handle group = h5::create_group(f, "/variants/" + v.name);
    h5::write_attr(f, group, "overrides", v.overrides);
    h5::write_attr(f, group, "config_yaml", v.config_yaml);
    h5::write_attr(f, group, "config_hash", v.config_hash);
  }
}

void write_rows_table(const h5::File& f, const std::vector<TrialRow>& rows) {
  std::vector<PackedRow> packed(rows.size());
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const TrialRow& r = rows[i];
    PackedRow& p = packed[i];
    copy_text(p.experiment, sizeof p.experiment, r.experiment);
    copy_text(p.variant, sizeof p.variant, r.variant);
    p.root_seed = r.root_seed;
    copy_text(p.world, sizeof p.world, r.world);
    copy_text(p.strategy, sizeof p.strategy, r.strategy);
    p.run = r.run;
    p.index = r.index;
    p.attempt = r.attempt;
    p.replaced = r.replaced;
    p.seed = r.seed;
    p.steps = r.steps;
    p.reached_goal = r.reached_goal;
    p.timed_out = r.timed_out;
    p.sim_time_s = r.sim_time_s;
    p.wall_time_s = r.wall_time_s;
    p.failed = r.failed;
    copy_text(p.error, sizeof p.error, r.error);
    p.exploring_steps = r.exploring_steps;
  }
  h5::Handle type = row_type();
  const hsize_t n = packed.size();
  h5::Handle space(H5Screate_simple(1, &n, nullptr), H5Sclose);
  h5::Handle ds(H5Dcreate2(f.id(), "/trials", type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Dclose);
  if (space.id() < 0 || ds.id() < 0) throw h5::Hdf5Error(f.path() + ": HDF5 error: creating /trials");
  if (n > 0 && H5Dwrite(ds, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, packed.data()) < 0)
    throw h5::Hdf5Error(f.path() + ": HDF5 error: writing /trials");
}

void write_trial(const h5::File& f, const ResultHeader& h, const TrialRow& r) {
  if (!h.trajectories) return;
  const std::string g = trial_group(h, r);
  {
    h5::Handle group = h5::create_group(f, g);
    h5::write_attr(f, group, "steps", r.steps);
    h5::write_attr(f, group, "seed", r.seed);
    h5::write_attr(f, group, "reached_goal", static_cast<std::int64_t>(r.reached_goal));
    h5::write_attr(f, group, "timed_out", static_cast<std::int64_t>(r.timed_out));
    h5::write_attr(f, group, "replaced", static_cast<std::int64_t>(r.replaced));
  }
  const hsize_t n = r.dominant.size();
  h5::write_floats(f, g + "/trajectory", {n, 3}, r.trajectory.data(), true);
  h5::write_int8(f, g + "/dominant_scale", {n}, r.dominant.data());
  if (r.decision_width > 0) {
    const hsize_t d = r.decisions.size() / static_cast<std::size_t>(r.decision_width);
    h5::write_floats(f, g + "/decisions", {d, static_cast<hsize_t>(r.decision_width)}, r.decisions.data(), true);
  }
}

void write_world(const h5::File& f, const WorldEntry& w) {
  const std::string g = "/worlds/" + w.spec.name;
  {
    h5::Handle group = h5::create_group(f, g);
    h5::write_attr(f, group, "yaml", w.text);
  }
  const double size[2] = {w.spec.size_x, w.spec.size_y};
  h5::write_doubles(f, g + "/arena_size", {2}, size);
  std::vector<double> walls;
  for (const auto& wall : w.spec.walls) walls.insert(walls.end(), {wall.cx, wall.cy, wall.length, wall.thickness, wall.yaw});
  h5::write_doubles(f, g + "/walls", {w.spec.walls.size(), 5}, walls.data());
  const double start[3] = {w.spec.start.x, w.spec.start.y, w.spec.start.heading};
  h5::write_doubles(f, g + "/start", {3}, start);
  const double goal[3] = {w.spec.goal.x, w.spec.goal.y, w.spec.goal.radius};
  h5::write_doubles(f, g + "/goal", {3}, goal);
}

void write_map(const h5::File& f, const MapSet& m) {
  const std::string g = "/maps/" + m.path;
  const hsize_t nx = m.x.size(), ny = m.y.size();
  h5::write_doubles(f, g + "/x", {nx}, m.x.data());
  h5::write_doubles(f, g + "/y", {ny}, m.y.data());
  for (const ScaleMap& s : m.scales) {
    const std::string sg = g + "/" + s.scale;
    {
      h5::Handle group = h5::create_group(f, sg);
      h5::write_attr(f, group, "sigma_r", s.sigma_r);
      h5::write_attr(f, group, "n_cells", static_cast<std::int64_t>(s.n_cells));
    }
    h5::write_floats(f, sg + "/place_rates", {static_cast<hsize_t>(s.n_cells), ny, nx}, s.place_rates.data(), true);
    h5::write_floats(f, sg + "/reward", {ny, nx}, s.reward.data(), true);
  }
}

std::vector<std::string> read_string_list(const h5::File& f, const std::string& name) {
  h5::Handle attr(H5Aopen(f.id(), name.c_str(), H5P_DEFAULT), H5Aclose);
  if (attr.id() < 0) throw ConfigError(f.path(), name, "missing root attribute: not a complete msnav results file");
  h5::Handle space(H5Aget_space(attr), H5Sclose);
  const hssize_t n = H5Sget_simple_extent_npoints(space);
  h5::Handle type(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(type, H5T_VARIABLE);
  H5Tset_cset(type, H5T_CSET_UTF8);
  std::vector<char*> ptrs(static_cast<std::size_t>(std::max<hssize_t>(n, 0)), nullptr);
  if (n > 0 && H5Aread(attr, type, ptrs.data()) < 0) throw ConfigError(f.path(), name, "unreadable attribute");
  std::vector<std::string> out;
  for (char* p : ptrs) {
    out.emplace_back(p ? p : "");
    H5free_memory(p);
  }
  return out;
}

// Copies an object of a shard after reading all of its data: H5Ocopy moves chunks as
// they are, so a damaged chunk (a failed checksum) would pass into the merged file unseen.
void copy_checked(const h5::File& from, const std::string& src, const h5::File& to, const std::string& dst) {
  try {
    h5::read_every_dataset(from, src);
  } catch (const h5::Hdf5Error& e) {
    throw ConfigError(from.path(), src, std::string("cannot be read: a damaged file (") + e.what() + ")");
  }
  h5::copy_object(from, src, to, dst);
}

// Copies every map set (a group holding "x") below `group` that `to` lacks.
void copy_map_sets(const h5::File& from, const std::string& group, const h5::File& to) {
  const auto names = h5::members(from, group);
  if (std::find(names.begin(), names.end(), "x") != names.end()) {
    if (!h5::exists(to, group)) copy_checked(from, group, to, group);
    return;
  }
  for (const auto& n : names) {
    H5O_info_t info;
    const std::string child = group + "/" + n;
    if (!h5::soft_link_target(from, child).empty()) continue;  // copy_map_links recreates it
    if (H5Oget_info_by_name2(from.id(), child.c_str(), &info, H5O_INFO_BASIC, H5P_DEFAULT) >= 0 && info.type == H5O_TYPE_GROUP)
      copy_map_sets(from, child, to);
  }
}

int order_of(const std::vector<std::uint64_t>& seeds, std::uint64_t s) {
  const auto it = std::find(seeds.begin(), seeds.end(), s);
  return static_cast<int>(it - seeds.begin());
}

auto file_order(const ResultHeader& h, const TrialRow& r) {
  return std::make_tuple(order_of(h.variant_names, r.variant), r.variant, order_of(h.root_seeds, r.root_seed), r.root_seed,
                         order_of(h.world_names, r.world), r.world, order_of(h.strategy_names, r.strategy), r.strategy,
                         r.run, r.index, r.attempt);
}

// Copies the soft links below `group` (variants sharing a mapping) that `to` lacks.
void copy_map_links(const h5::File& from, const std::string& group, const h5::File& to) {
  for (const auto& n : h5::members(from, group)) {
    const std::string child = group + "/" + n;
    const std::string target = h5::soft_link_target(from, child);
    if (!target.empty()) {
      if (!h5::exists(to, child)) h5::create_soft_link(to, child, target);
      continue;
    }
    H5O_info_t info;
    if (H5Oget_info_by_name2(from.id(), child.c_str(), &info, H5O_INFO_BASIC, H5P_DEFAULT) >= 0 &&
        info.type == H5O_TYPE_GROUP && !h5::exists(from, child + "/x"))
      copy_map_links(from, child, to);
  }
}

}  // namespace

std::string numerics_fingerprint() {
#ifdef __clang__
  const std::string compiler = "clang " __clang_version__;
#elif defined(__GNUC__)
  const std::string compiler = "g++ " __VERSION__;
#else
  const std::string compiler = "unknown compiler";
#endif
#ifdef NDEBUG
  const std::string type = "optimised (NDEBUG)";
#else
  const std::string type = "assertions on";
#endif
#ifdef MSNAV_ARCH
  const std::string arch = MSNAV_ARCH;
#else
  const std::string arch = "unknown";
#endif
#ifdef __FAST_MATH__
  const std::string fast = "; -ffast-math";
#else
  const std::string fast;
#endif
  return compiler + "; " + type + "; arch " + arch + "; Eigen " + Eigen::SimdInstructionSetsInUse() + fast;
}

ResultHeader make_header(const Experiment& e, int shard_index, int shard_count, std::int64_t task_count) {
  const ExperimentConfig& c = e.base();
  ResultHeader h;
  h.kind = kind_name(e.kind);
  h.experiment = e.name;
  h.config_yaml = e.resolved_yaml;
  h.config_hash = e.hash;
  h.root_seeds = e.root_seeds;
  for (const auto& v : e.variants) {
    h.variant_names.push_back(v.name);
    h.variants.push_back({v.name, v.overrides, v.config.resolved_yaml, v.config.hash});
  }
  for (const auto& s : c.scales) h.scale_names.push_back(s.name);
  for (const auto& s : c.strategies) h.strategy_names.push_back(s.name);
  for (const auto& w : c.worlds) h.world_names.push_back(w.spec.name);
  h.task_count = task_count;
  h.shard_index = shard_index;
  h.shard_count = shard_count;
  h.numerics = numerics_fingerprint();
  h.trajectories = c.trajectories;
  return h;
}

std::string trial_group(const ResultHeader& h, const TrialRow& r) {
  const char* leaf = h.kind == "policy_learning" ? "episode_" : "trial_";
  return "/" + h.experiment + "/" + r.variant + "/seed_" + std::to_string(r.root_seed) + "/" + r.world + "/" + r.strategy +
         "/run_" + std::to_string(r.run) + "/" + leaf + std::to_string(r.index) +
         (r.attempt > 0 ? "_attempt_" + std::to_string(r.attempt) : "");
}

RowKey key_of(const TrialRow& r) { return {r.variant, r.root_seed, r.world, r.strategy, r.run, r.index, r.attempt}; }

void sort_rows(const ResultHeader& h, std::vector<TrialRow>& rows) {
  std::stable_sort(rows.begin(), rows.end(),
                   [&](const TrialRow& a, const TrialRow& b) { return file_order(h, a) < file_order(h, b); });
}

void write_result_file(const std::string& path, const ResultHeader& header, const Experiment* experiment,
                       const std::vector<TrialRow>& rows, const std::vector<MapSet>& maps,
                       const std::vector<std::pair<std::string, std::string>>& links) {
  h5::File f = h5::File::create(path);
  write_header(f, header);
  write_rows_table(f, rows);
  for (const auto& r : rows) write_trial(f, header, r);
  if (experiment)
    for (const auto& w : experiment->base().worlds) write_world(f, w);
  for (const auto& m : maps) write_map(f, m);
  for (const auto& [link, target] : links) h5::create_soft_link(f, "/maps/" + link, "/maps/" + target);
  describe_results(f);
  f.close();
}

ResultHeader read_header(const std::string& path) {
  h5::File f = [&] {
    try {
      return h5::File::open_read(path);
    } catch (const h5::Hdf5Error& e) {
      throw ConfigError(path, "", "not an HDF5 file, or unreadable");
    }
  }();
  if (!h5::has_attr(f, "/", "file_type") || h5::read_string_attr(f, "/", "file_type") != kFileType)
    throw ConfigError(path, "file_type", "not an msnav results file");
  const std::int64_t version = h5::read_int_attr(f, "/", "format_version");
  if (version != kFormatVersion)
    throw ConfigError(path, "format_version", "format " + std::to_string(version) + " is not supported (expected " +
                                                   std::to_string(kFormatVersion) + ")");
  ResultHeader h;
  try {
    h.kind = h5::read_string_attr(f, "/", "kind");
    h.experiment = h5::read_string_attr(f, "/", "experiment");
    h.config_yaml = h5::read_string_attr(f, "/", "config_yaml");
    h.config_hash = h5::read_string_attr(f, "/", "config_hash");
    h.task_count = h5::read_int_attr(f, "/", "task_count");
    h.shard_index = static_cast<int>(h5::read_int_attr(f, "/", "shard_index"));
    h.shard_count = static_cast<int>(h5::read_int_attr(f, "/", "shard_count"));
    if (h5::has_attr(f, "/", "numerics")) h.numerics = h5::read_string_attr(f, "/", "numerics");
    if (h5::has_attr(f, "/", "command_line")) h.command_line = h5::read_string_attr(f, "/", "command_line");
    if (h5::has_attr(f, "/", "threads")) h.threads = h5::read_int_attr(f, "/", "threads");
    if (h5::has_attr(f, "/", "trajectories")) h.trajectories = h5::read_int_attr(f, "/", "trajectories") != 0;
  } catch (const h5::Hdf5Error& e) {
    throw ConfigError(path, "", std::string("incomplete msnav results file: ") + e.what());
  }
  h.scale_names = read_string_list(f, "scale_names");
  h.strategy_names = read_string_list(f, "strategy_names");
  h.world_names = read_string_list(f, "world_names");
  h.variant_names = read_string_list(f, "variant_names");
  try {
    h.root_seeds = h5::read_uint64_list_attr(f, "/", "root_seeds");
    for (const auto& name : h.variant_names) {
      const std::string g = "/variants/" + name;
      h.variants.push_back({name, h5::read_string_attr(f, g, "overrides"), h5::read_string_attr(f, g, "config_yaml"),
                            h5::read_string_attr(f, g, "config_hash")});
    }
  } catch (const h5::Hdf5Error& e) {
    throw ConfigError(path, "", std::string("incomplete msnav results file: ") + e.what());
  }
  return h;
}

std::vector<TrialRow> read_rows(const std::string& path, bool with_trajectories) {
  const ResultHeader h = read_header(path);
  h5::File f = h5::File::open_read(path);
  if (!h5::exists(f, "/trials")) throw ConfigError(path, "/trials", "missing: not a complete msnav results file");
  const auto d = h5::dims(f, "/trials");
  const std::size_t n = d.empty() ? 0 : d[0];
  std::vector<PackedRow> packed(n);
  h5::Handle ds(H5Dopen2(f.id(), "/trials", H5P_DEFAULT), H5Dclose);
  if (ds.id() < 0) throw ConfigError(path, "/trials", "unreadable table (missing fields or a damaged file)");
  const bool exploring = [&] {
    h5::Handle file_type(H5Dget_type(ds), H5Tclose);
    return file_type.id() >= 0 && H5Tget_class(file_type) == H5T_COMPOUND &&
           H5Tget_member_index(file_type, "exploring_steps") >= 0;
  }();
  h5::Handle type = row_type(exploring);
  if (n > 0 && H5Dread(ds, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, packed.data()) < 0)
    throw ConfigError(path, "/trials", "unreadable table (missing fields or a damaged file)");
  std::vector<TrialRow> rows(n);
  for (std::size_t i = 0; i < n; ++i) {
    const PackedRow& p = packed[i];
    TrialRow& r = rows[i];
    r.experiment = text_of(p.experiment, sizeof p.experiment);
    r.variant = text_of(p.variant, sizeof p.variant);
    r.root_seed = p.root_seed;
    r.world = text_of(p.world, sizeof p.world);
    r.strategy = text_of(p.strategy, sizeof p.strategy);
    r.run = p.run;
    r.index = p.index;
    r.attempt = p.attempt;
    r.replaced = p.replaced;
    r.seed = p.seed;
    r.steps = p.steps;
    r.reached_goal = p.reached_goal;
    r.timed_out = p.timed_out;
    r.sim_time_s = p.sim_time_s;
    r.wall_time_s = p.wall_time_s;
    r.failed = p.failed;
    r.error = text_of(p.error, sizeof p.error);
    r.exploring_steps = exploring ? p.exploring_steps : -1;
    if (with_trajectories && h.trajectories && !r.failed) {
      const std::string g = trial_group(h, r);
      r.trajectory = h5::read_floats(f, g + "/trajectory");
      r.dominant = h5::read_int8(f, g + "/dominant_scale");
      if (h5::exists(f, g + "/decisions")) {
        const auto dd = h5::dims(f, g + "/decisions");
        if (dd.size() != 2 || !decision_table_width(dd[1]))
          throw ConfigError(path, g + "/decisions", "not a D x (5 + 16 S) table (a damaged or foreign file)");
        r.decision_width = static_cast<std::int32_t>(dd[1]);
        r.decisions = h5::read_floats(f, g + "/decisions");
      }
    }
  }
  return rows;
}

bool output_already_written(const std::string& out, const std::string& config_hash, const std::string& numerics,
                            int shard_index, int shard_count) {
  if (!std::filesystem::exists(out)) return false;
  ResultHeader h;
  try {
    h = read_header(out);
  } catch (const ConfigError& err) {
    throw ConfigError(out, "", std::string("exists and is not a readable msnav result (") + err.what() +
                                   "); refusing to overwrite it: move it away or choose another --out");
  }
  if (h.config_hash != config_hash)
    throw ConfigError(out, "config_hash", "holds results of a different experiment config (" + h.config_hash + " vs " +
                                              config_hash + "); it is never appended to: choose another --out");
  if (!h.numerics.empty() && h.numerics != numerics)
    throw ConfigError(out, "numerics", "was computed by another build (" + h.numerics + "; this one: " + numerics +
                                           "): choose another --out");
  if (h.shard_index != shard_index || h.shard_count != shard_count)
    throw ConfigError(out, "shard_index", "holds shard " + std::to_string(h.shard_index) + "/" + std::to_string(h.shard_count) +
                                              " of this experiment, not " + std::to_string(shard_index) + "/" +
                                              std::to_string(shard_count) + ": choose another --out");
  return true;
}

bool merge_results(const std::string& out, const std::vector<std::string>& shards, bool any_build) {
  if (shards.empty()) throw ConfigError("merge", "", "no shard files given");
  OutputLock lock(out);
  for (const std::string& stale : remove_stale_temporaries(out))
    std::fprintf(stderr, "msnav: removed %s, left by a writer that is gone\n", stale.c_str());
  std::vector<ResultHeader> headers;
  for (const auto& s : shards) headers.push_back(read_header(s));
  const ResultHeader& first = headers[0];
  const int n = first.shard_count;
  std::vector<std::string> by_index(static_cast<std::size_t>(std::max(n, 1)));
  for (std::size_t i = 0; i < shards.size(); ++i) {
    const ResultHeader& h = headers[i];
    if (h.config_hash != first.config_hash)
      throw ConfigError(shards[i], "config_hash", "comes from a different experiment config than " + shards[0] + " (" +
                                                     h.config_hash + " vs " + first.config_hash + ")");
    if (!any_build && h.numerics != first.numerics)
      throw ConfigError(shards[i], "numerics", "was computed by another build than " + shards[0] + " (" + h.numerics +
                                                   " vs " + first.numerics +
                                                   "); such builds give other trajectories: rerun the shard with the "
                                                   "same build, or merge with --any-build");
    if (h.shard_count != n)
      throw ConfigError(shards[i], "shard_count", "is shard " + std::to_string(h.shard_index) + " of " +
                                                     std::to_string(h.shard_count) + ", but " + shards[0] + " is of " +
                                                     std::to_string(n));
    if (h.shard_count < 2) throw ConfigError(shards[i], "shard_count", "is not a shard (an unsharded run)");
    if (h.shard_index < 0 || h.shard_index >= n) throw ConfigError(shards[i], "shard_index", "out of range");
    std::string& slot = by_index[h.shard_index];
    if (!slot.empty())
      throw ConfigError(shards[i], "shard_index", "shard " + std::to_string(h.shard_index) + " is given twice (also " + slot + ")");
    slot = shards[i];
  }
  std::string missing;
  for (int k = 0; k < n; ++k)
    if (by_index[k].empty()) missing += (missing.empty() ? "" : ", ") + std::to_string(k);
  if (!missing.empty())
    throw ConfigError("merge", "", "shard" + std::string(missing.find(',') == std::string::npos ? " " : "s ") + missing +
                                       " of " + std::to_string(n) + " missing");

  std::vector<TrialRow> rows;
  std::vector<std::size_t> origin;
  std::set<RowKey> seen;
  for (int k = 0; k < n; ++k) {
    for (auto& r : read_rows(by_index[k], false)) {
      if (!seen.insert(key_of(r)).second)
        throw ConfigError(by_index[k], "/trials", "holds a row another shard also holds (" + r.world + " " + r.strategy + ")");
      rows.push_back(std::move(r));
      origin.push_back(static_cast<std::size_t>(k));
    }
  }
  // Rows in file order, each with the shard it comes from.
  std::vector<std::size_t> order(rows.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return file_order(first, rows[a]) < file_order(first, rows[b]); });
  std::vector<TrialRow> sorted;
  std::vector<std::size_t> sorted_origin;
  for (std::size_t i : order) {
    sorted.push_back(rows[i]);
    sorted_origin.push_back(origin[i]);
  }

  ResultHeader merged = first;
  merged.shard_index = 0;
  merged.shard_count = 1;
  for (const ResultHeader& h : headers)
    if (h.numerics != first.numerics) merged.numerics = "mixed builds: " + first.numerics + " | " + h.numerics;
  for (const std::string& shard : shards)
    if (std::filesystem::exists(shard) && std::filesystem::equivalent(shard, out))
      throw ConfigError(out, "", "is also one of the shards to merge: choose another output file");
  if (output_already_written(out, merged.config_hash, merged.numerics, 0, 1)) {
    std::fprintf(stderr, "msnav: %s is already complete for this experiment\n", out.c_str());
    return false;
  }
  write_atomically(out, [&](const std::string& tmp) {
    std::vector<h5::File> inputs;
    for (int k = 0; k < n; ++k) inputs.push_back(h5::File::open_read(by_index[k]));
    h5::File f = h5::File::create(tmp);
    write_header(f, merged);
    write_rows_table(f, sorted);
    for (std::size_t i = 0; i < sorted.size(); ++i) {
      const std::string g = trial_group(merged, sorted[i]);
      if (h5::exists(inputs[sorted_origin[i]], g)) copy_checked(inputs[sorted_origin[i]], g, f, g);
    }
    if (h5::exists(inputs[0], "/worlds")) copy_checked(inputs[0], "/worlds", f, "/worlds");
    for (int k = 0; k < n; ++k)
      if (h5::exists(inputs[k], "/maps")) copy_map_sets(inputs[k], "/maps", f);
    for (int k = 0; k < n; ++k)
      if (h5::exists(inputs[k], "/maps")) copy_map_links(inputs[k], "/maps", f);
    describe_results(f);
    f.close();
  }, "nothing was written to " + out + ": free space and merge again");
  return true;
}

}  // namespace msnav
