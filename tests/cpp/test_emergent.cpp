// Emergent behaviour on the real simulated robot (docs/model.md, Experiment 1): after 3 h + 3 h of
// exploration of Env 1, place fields cover the arena and grow with the scale; after
// goal discovery and replay, every reward map peaks at the goal and falls with the
// distance from it; the frozen multiscale agent reaches the goal from the start.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <set>

#include "experiment/experiment_config.h"
#include "experiment/maps.h"
#include "experiment/runner.h"
#include "experiment/tasks.h"
#include "experiment/trial.h"
#include "test_util.h"

namespace msnav {
namespace {

std::vector<double> ranks(const std::vector<double>& v) {
  std::vector<std::size_t> idx(v.size());
  std::iota(idx.begin(), idx.end(), 0);
  std::sort(idx.begin(), idx.end(), [&](std::size_t a, std::size_t b) { return v[a] < v[b]; });
  std::vector<double> r(v.size());
  for (std::size_t i = 0; i < idx.size();) {
    std::size_t j = i;
    while (j + 1 < idx.size() && v[idx[j + 1]] == v[idx[i]]) ++j;
    for (std::size_t k = i; k <= j; ++k) r[idx[k]] = 0.5 * (i + j);  // ties share their mean rank
    i = j + 1;
  }
  return r;
}

double spearman(const std::vector<double>& a, const std::vector<double>& b) {
  const auto ra = ranks(a), rb = ranks(b);
  const double ma = std::accumulate(ra.begin(), ra.end(), 0.0) / ra.size();
  const double mb = std::accumulate(rb.begin(), rb.end(), 0.0) / rb.size();
  double sab = 0, saa = 0, sbb = 0;
  for (std::size_t i = 0; i < ra.size(); ++i) {
    sab += (ra[i] - ma) * (rb[i] - mb);
    saa += (ra[i] - ma) * (ra[i] - ma);
    sbb += (rb[i] - mb) * (rb[i] - mb);
  }
  return sab / std::sqrt(saa * sbb);
}

TEST(Spearman, HandComputedCases) {
  EXPECT_NEAR(spearman({1, 2, 3, 4}, {10, 20, 30, 40}), 1.0, 1e-12);
  EXPECT_NEAR(spearman({1, 2, 3, 4}, {4, 3, 2, 1}), -1.0, 1e-12);
  // ranks (0,1,2) vs (1,0,2): 1 - 6*2/(3*8) = 0.5
  EXPECT_NEAR(spearman({1, 2, 3}, {2, 1, 3}), 0.5, 1e-12);
}

struct Mapped {
  ExperimentConfig config;
  MappedWorld world;
  MapSet maps;
};

const Mapped& env1() {
  static const Mapped m = [] {
    const Experiment e = load_experiment(test::source_path("experiments/exp1_path_efficiency.yaml"),
                                         {"worlds=[../worlds/env1_open.yaml]"});
    Mapped out{e.base(), {}, {}};
    out.world = map_world(out.config, out.config.worlds[0], mapping_seed(e.root_seeds[0], e.name, "env1_open"));
    std::vector<MapScale> scales;
    for (std::size_t i = 0; i < out.config.scales.size(); ++i) scales.push_back({&out.config.scales[i], out.world.weights[i]});
    out.maps = compute_maps(out.config.worlds[0].spec, out.config.robot.rangefinder, scales, 0.25, "env1_open/mapping");
    return out;
  }();
  return m;
}

TEST(Emergent, PlaceFieldsCoverTheArenaAndGrowWithTheScale) {
  const Mapped& m = env1();
  const std::size_t nx = m.maps.x.size(), ny = m.maps.y.size(), plane = nx * ny;
  std::vector<double> mean_area;
  for (const ScaleMap& s : m.maps.scales) {
    std::set<std::pair<int, int>> covered;  // 1 m cells holding some cell's peak
    double area = 0;
    int fired = 0;
    for (int c = 0; c < s.n_cells; ++c) {
      float best = 0;
      std::size_t at = 0;
      int active = 0;
      for (std::size_t p = 0; p < plane; ++p) {
        const float v = s.place_rates[c * plane + p];
        if (v > best) {
          best = v;
          at = p;
        }
        active += v > 0;
      }
      if (best <= 0) continue;
      ++fired;
      area += active * 0.25 * 0.25;
      covered.insert({static_cast<int>(std::floor(m.maps.x[at % nx] + 10)), static_cast<int>(std::floor(m.maps.y[at / nx] + 10))});
    }
    mean_area.push_back(area / std::max(fired, 1));
    if (s.scale == "small") {
      EXPECT_GE(covered.size(), 360u) << "small-scale fields cover " << covered.size() << " of 400 1-m cells";
    }
    std::printf("scale %s: %d of %d cells fired, fields' peaks in %zu of 400 1-m cells, mean field %.2f m2\n",
                s.scale.c_str(), fired, s.n_cells, covered.size(), mean_area.back());
  }
  ASSERT_EQ(mean_area.size(), 3u);
  EXPECT_LT(mean_area[0], mean_area[1]);
  EXPECT_LT(mean_area[1], mean_area[2]);
}

TEST(Emergent, RewardMapsPeakAtTheGoalAndFallWithDistance) {
  const Mapped& m = env1();
  const auto& goal = m.config.worlds[0].spec.goal;
  const std::size_t nx = m.maps.x.size(), ny = m.maps.y.size(), plane = nx * ny;
  for (const ScaleMap& s : m.maps.scales) {
    std::vector<double> reward, distance;
    double best = -1, best_distance = 0;
    for (std::size_t p = 0; p < plane; ++p) {
      // Where no place cell of the scale fires the reward map is undefined (0/epsilon).
      bool silent = true;
      for (int c = 0; c < s.n_cells && silent; ++c) silent = !(s.place_rates[c * plane + p] > 0);
      if (silent || std::isnan(s.reward[p])) continue;
      const double d = std::hypot(m.maps.x[p % nx] - goal.x, m.maps.y[p / nx] - goal.y);
      reward.push_back(s.reward[p]);
      distance.push_back(d);
      if (s.reward[p] > best) {
        best = s.reward[p];
        best_distance = d;
      }
    }
    // The broad maps of the large scale are flat-topped: the argmax wanders on the
    // plateau, so the peak is located as the centroid of the points within 2% of it.
    double cx = 0, cy = 0;
    int top = 0;
    for (std::size_t p = 0; p < plane; ++p) {
      if (!(s.reward[p] >= 0.98 * best)) continue;
      cx += m.maps.x[p % nx];
      cy += m.maps.y[p / nx];
      ++top;
    }
    const double peak_distance = std::hypot(cx / top - goal.x, cy / top - goal.y);
    const double rho = spearman(reward, distance);
    std::printf("scale %s: reward peak %.3f, argmax %.2f m and top-2%% centroid %.2f m from the goal, "
                "Spearman(reward, distance) = %.3f over %zu points\n",
                s.scale.c_str(), best, best_distance, peak_distance, rho, reward.size());
    // Within a field radius of the goal: the large scale's fields average 21 m2 (radius
    // 2.6 m), and where its plateau's centroid falls depends on float rounding in the
    // chaotic mapping (1.51 m in the -march=native build, 2.08 m in the portable one).
    EXPECT_LE(peak_distance, s.scale == "large" ? 3.0 : 2.0) << s.scale;
    EXPECT_LT(rho, -0.6) << s.scale;
  }
}

TEST(Emergent, FrozenMultiscaleAgentReachesTheGoal) {
  const Mapped& m = env1();
  const auto& strategies = m.config.strategies;
  const auto it = std::find_if(strategies.begin(), strategies.end(), [](const auto& s) { return s.name == "multiscale"; });
  ASSERT_NE(it, strategies.end());
  model::Agent agent = trial_agent(m.config, *it, m.world, 7);
  sim::Simulation sim = make_simulation(m.config, m.config.worlds[0], 7);
  const EpisodeResult r = run_episode(sim, agent, m.config.worlds[0].spec.start, {120 * 60.0, true, true});
  std::printf("multiscale: %lld steps to the goal\n", static_cast<long long>(r.steps));
  EXPECT_TRUE(r.reached_goal);
  // The straight line is 21.2 m - 0.5 m at 0.0476 m a step: about 435 steps at best.
  EXPECT_GE(r.steps, 400);
}

}  // namespace
}  // namespace msnav
