#include "experiment/tasks.h"

#include "common/rng.h"

namespace msnav {

namespace {

int sharing_variant(const Experiment& e, int variant) {
  for (int v = 0; v < variant; ++v)
    if (e.variants[v].config.mapping_key == e.variants[variant].config.mapping_key) return v;
  return variant;
}

std::string seed_part(const Experiment& e, int seed_index) { return "seed_" + std::to_string(e.root_seeds[seed_index]); }

}  // namespace

std::vector<Task> all_tasks(const Experiment& e) {
  const ExperimentConfig& c = e.base();
  std::vector<Task> tasks;
  auto add = [&](int s, int w, int v, int st, int run, int trial) {
    const std::uint64_t seed = task_seed(e.root_seeds[s], e.name, c.worlds[w].spec.name, c.strategies[st].name, run, trial);
    tasks.push_back({static_cast<int>(tasks.size()), v, s, w, st, run, trial, seed});
  };
  for (int s = 0; s < static_cast<int>(e.root_seeds.size()); ++s)
    for (int w = 0; w < static_cast<int>(c.worlds.size()); ++w)
      for (int v = 0; v < static_cast<int>(e.variants.size()); ++v)
        for (int st = 0; st < static_cast<int>(c.strategies.size()); ++st) {
          if (c.kind == ExperimentKind::path_efficiency) {
            for (int t = 0; t < c.trials; ++t) add(s, w, v, st, 0, t);
          } else {
            for (int r = 0; r < c.runs; ++r) add(s, w, v, st, r, -1);
          }
        }
  return tasks;
}

std::uint64_t task_seed(std::uint64_t root_seed, const std::string& experiment, const std::string& world,
                        const std::string& strategy, int run, int trial) {
  std::uint64_t h = hash_combine(root_seed, hash_string(experiment));
  h = hash_combine(h, hash_string(world));
  h = hash_combine(h, hash_string(strategy));
  h = hash_combine(h, static_cast<std::uint64_t>(run));
  return hash_combine(h, static_cast<std::uint64_t>(static_cast<std::int64_t>(trial)));
}

std::uint64_t mapping_seed(std::uint64_t root_seed, const std::string& experiment, const std::string& world) {
  std::uint64_t h = hash_combine(root_seed, hash_string(experiment));
  return hash_combine(hash_combine(h, hash_string(world)), hash_string("mapping"));
}

std::uint64_t attempt_seed(std::uint64_t seed, int attempt) {
  return attempt == 0 ? seed : hash_combine(hash_combine(seed, hash_string("attempt")), static_cast<std::uint64_t>(attempt));
}

TrialRow make_row(const Experiment& e, const Task& t, int index, int attempt) {
  const ExperimentConfig& c = e.base();
  TrialRow r;
  r.experiment = e.name;
  r.variant = e.variants[t.variant].name;
  r.root_seed = e.root_seeds[t.seed_index];
  r.world = c.worlds[t.world].spec.name;
  r.strategy = c.strategies[t.strategy].name;
  r.run = t.run;
  r.index = index;
  r.attempt = attempt;
  r.seed = t.trial >= 0 ? attempt_seed(t.seed, attempt) : t.seed;
  return r;
}

std::vector<Mapping> all_mappings(const Experiment& e) {
  std::vector<Mapping> out;
  if (e.kind != ExperimentKind::path_efficiency) return out;
  for (int s = 0; s < static_cast<int>(e.root_seeds.size()); ++s)
    for (int w = 0; w < static_cast<int>(e.base().worlds.size()); ++w)
      for (int v = 0; v < static_cast<int>(e.variants.size()); ++v)
        if (sharing_variant(e, v) == v) out.push_back({v, s, w});
  return out;
}

Mapping mapping_of(const Experiment& e, const Task& t) { return {sharing_variant(e, t.variant), t.seed_index, t.world}; }

std::vector<Mapping> mappings_of(const Experiment& e, const std::vector<Task>& tasks) {
  std::vector<Mapping> out;
  for (const Task& t : tasks) {
    const Mapping m = mapping_of(e, t);
    bool seen = false;
    for (const Mapping& o : out) seen = seen || (o.variant == m.variant && o.seed_index == m.seed_index && o.world == m.world);
    if (!seen) out.push_back(m);
  }
  return out;
}

std::string mapping_map_path(const Experiment& e, int variant, int seed_index, int world) {
  return e.variants[sharing_variant(e, variant)].name + "/" + seed_part(e, seed_index) + "/" +
         e.base().worlds[world].spec.name + "/mapping";
}

std::vector<std::pair<std::string, std::string>> mapping_map_links(const Experiment& e) {
  std::vector<std::pair<std::string, std::string>> links;
  if (e.kind != ExperimentKind::path_efficiency) return links;
  for (int v = 0; v < static_cast<int>(e.variants.size()); ++v) {
    if (!e.variants[v].config.maps || sharing_variant(e, v) == v) continue;
    for (int s = 0; s < static_cast<int>(e.root_seeds.size()); ++s)
      for (int w = 0; w < static_cast<int>(e.base().worlds.size()); ++w)
        links.emplace_back(e.variants[v].name + "/" + seed_part(e, s) + "/" + e.base().worlds[w].spec.name + "/mapping",
                           mapping_map_path(e, v, s, w));
  }
  return links;
}

}  // namespace msnav
