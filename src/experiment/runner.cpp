#include "experiment/runner.h"

#include <tbb/concurrent_queue.h>
#include <tbb/global_control.h>
#include <tbb/task_group.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <set>
#include <thread>
#include <tuple>

#include "common/rng.h"
#include "experiment/config_error.h"
#include "experiment/journal.h"
#include "experiment/maps.h"
#include "experiment/results.h"
#include "experiment/trial.h"

namespace msnav {

namespace {

std::atomic<bool> g_cancel{false};
extern "C" void on_signal(int) { g_cancel.store(true); }

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

struct Task {
  int id = 0;
  int world = 0;
  int strategy = 0;
  int run = 0;
  int trial = 0;  // -1 for a policy-learning run (all its episodes)
  std::uint64_t seed = 0;
};

struct Message {
  enum Kind { row, map, task_done, all_done } kind = row;
  TrialRow trial;
  MapSet maps;
  int task = -1;
  std::string label;
  double seconds = 0.0;
};

using RowKey = std::tuple<std::string, std::string, int, int>;
RowKey key_of(const TrialRow& r) { return {r.world, r.strategy, r.run, r.index}; }

std::vector<Task> all_tasks(const ExperimentConfig& c) {
  std::vector<Task> tasks;
  for (std::size_t w = 0; w < c.worlds.size(); ++w) {
    for (std::size_t s = 0; s < c.strategies.size(); ++s) {
      const std::string& wn = c.worlds[w].spec.name;
      const std::string& sn = c.strategies[s].name;
      if (c.kind == ExperimentKind::path_efficiency) {
        for (int t = 0; t < c.trials; ++t)
          tasks.push_back({static_cast<int>(tasks.size()), static_cast<int>(w), static_cast<int>(s), 0, t, task_seed(c, wn, sn, 0, t)});
      } else {
        for (int r = 0; r < c.runs; ++r)
          tasks.push_back({static_cast<int>(tasks.size()), static_cast<int>(w), static_cast<int>(s), r, -1, task_seed(c, wn, sn, r, -1)});
      }
    }
  }
  return tasks;
}

TrialRow make_row(const ExperimentConfig& c, const Task& t, int index) {
  TrialRow r;
  r.experiment = c.name;
  r.world = c.worlds[t.world].spec.name;
  r.strategy = c.strategies[t.strategy].name;
  r.run = t.run;
  r.index = index;
  r.seed = t.seed;
  return r;
}

void fill(TrialRow& row, EpisodeResult&& e, double wall) {
  row.steps = e.steps;
  row.reached_goal = e.reached_goal;
  row.timed_out = e.timed_out;
  row.sim_time_s = e.sim_time_s;
  row.wall_time_s = wall;
  row.trajectory = std::move(e.trajectory);
  row.dominant = std::move(e.dominant);
}

std::vector<MapScale> map_scales(const ExperimentConfig& c, const std::vector<std::shared_ptr<const model::ScaleWeights>>& w,
                                 const std::vector<int>& indices) {
  std::vector<MapScale> out;
  for (std::size_t i = 0; i < indices.size(); ++i) out.push_back({&c.scales[indices[i]], w[i]});
  return out;
}

std::string format_duration(double s) {
  char buf[32];
  if (s < 60) {
    std::snprintf(buf, sizeof buf, "%.0fs", s);
  } else if (s < 3600) {
    std::snprintf(buf, sizeof buf, "%dm%02ds", static_cast<int>(s) / 60, static_cast<int>(s) % 60);
  } else {
    std::snprintf(buf, sizeof buf, "%dh%02dm", static_cast<int>(s) / 3600, (static_cast<int>(s) % 3600) / 60);
  }
  return buf;
}

}  // namespace

std::uint64_t task_seed(const ExperimentConfig& c, const std::string& world, const std::string& strategy, int run, int trial) {
  std::uint64_t h = hash_combine(c.seed, hash_string(c.name));
  h = hash_combine(h, hash_string(world));
  h = hash_combine(h, hash_string(strategy));
  h = hash_combine(h, static_cast<std::uint64_t>(run));
  return hash_combine(h, static_cast<std::uint64_t>(static_cast<std::int64_t>(trial)));
}

std::uint64_t mapping_seed(const ExperimentConfig& c, const std::string& world) {
  std::uint64_t h = hash_combine(c.seed, hash_string(c.name));
  return hash_combine(hash_combine(h, hash_string(world)), hash_string("mapping"));
}

std::string output_path(const ExperimentConfig& config, const RunOptions& o) {
  if (!o.out.empty()) return o.out;
  if (o.shard_count <= 1) return config.output;
  std::string base = config.output;
  if (base.size() > 3 && base.substr(base.size() - 3) == ".h5") base.resize(base.size() - 3);
  return base + ".shard-" + std::to_string(o.shard_index) + "-of-" + std::to_string(o.shard_count) + ".h5";
}

int run_experiment(const ExperimentConfig& c, const RunOptions& o) {
  const std::string out = output_path(c, o);
  const bool policy = c.kind == ExperimentKind::policy_learning;
  if (o.shard_count < 1 || o.shard_index < 0 || o.shard_index >= o.shard_count)
    throw ConfigError("--shard", "", "expected K/N with 0 <= K < N");
  const std::filesystem::path parent = std::filesystem::path(out).parent_path();
  if (!parent.empty()) std::filesystem::create_directories(parent);

  const std::vector<Task> every = all_tasks(c);
  std::vector<Task> mine;
  // Contiguous slices: tasks are world-major, so a shard maps as few worlds as it can.
  const std::size_t lo = every.size() * o.shard_index / o.shard_count;
  const std::size_t hi = every.size() * (o.shard_index + 1) / o.shard_count;
  for (std::size_t i = lo; i < hi; ++i) mine.push_back(every[i]);

  const std::string journal_path = out + ".journal";
  const bool have_journal = std::filesystem::exists(journal_path);
  if (std::filesystem::exists(out)) {
    ResultHeader h;
    try {
      h = read_header(out);
    } catch (const ConfigError& e) {
      throw ConfigError(out, "", std::string("exists and is not a readable msnav result (") + e.what() +
                                     "); refusing to overwrite it: move it away or choose another --out");
    }
    if (h.config_hash != c.hash)
      throw ConfigError(out, "config_hash", "holds results of a different experiment config (" + h.config_hash + " vs " +
                                                c.hash + "); it is never appended to: choose another --out");
    if (h.shard_index != o.shard_index || h.shard_count != o.shard_count)
      throw ConfigError(out, "shard_index", "holds shard " + std::to_string(h.shard_index) + "/" + std::to_string(h.shard_count) +
                                                " of this experiment, not " + std::to_string(o.shard_index) + "/" +
                                                std::to_string(o.shard_count) + ": choose another --out");
    if (!have_journal) {
      if (!o.quiet) std::fprintf(stderr, "msnav: %s is already complete for this experiment\n", out.c_str());
      for (const auto& r : read_rows(out, false))
        if (r.failed) return 1;
      return 0;
    }
  }

  Journal journal(journal_path, c.hash, o.shard_index, o.shard_count);
  std::map<RowKey, TrialRow> rows;
  for (const auto& r : journal.rows()) rows[key_of(r)] = r;
  std::map<std::string, MapSet> maps;
  for (const auto& m : journal.maps()) maps[m.path] = m;

  auto task_complete = [&](const Task& t) {
    const TrialRow probe = make_row(c, t, 0);
    if (!policy) {
      auto it = rows.find({probe.world, probe.strategy, t.run, t.trial});
      return it != rows.end() && !it->second.failed;
    }
    for (int e = 0; e < c.episodes; ++e) {
      auto it = rows.find({probe.world, probe.strategy, t.run, e});
      if (it == rows.end() || it->second.failed) return false;
    }
    return true;
  };
  std::vector<Task> pending;
  for (const Task& t : mine)
    if (!task_complete(t)) pending.push_back(t);
  if (journal.resumed() && !o.quiet)
    std::fprintf(stderr, "msnav: resuming %s: %zu of %zu tasks already done\n", out.c_str(), mine.size() - pending.size(),
                 mine.size());

  const int threads = o.threads > 0 ? o.threads : std::max(1u, std::thread::hardware_concurrency());
  g_cancel.store(false);
  auto old_int = std::signal(SIGINT, on_signal);
  auto old_term = std::signal(SIGTERM, on_signal);

  tbb::concurrent_bounded_queue<Message> queue;
  tbb::global_control control(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(threads));
  tbb::task_group group;
  const double limit_s = c.time_limit_minutes * 60.0;

  auto fail_row = [&](const Task& t, int index, const std::string& error) {
    Message m;
    m.kind = Message::row;
    m.trial = make_row(c, t, index);
    m.trial.failed = true;
    m.trial.error = error.substr(0, 255);
    queue.push(std::move(m));
  };
  auto done = [&](const Task& t, std::string label, double seconds) {
    Message m;
    m.kind = Message::task_done;
    m.task = t.id;
    m.label = std::move(label);
    m.seconds = seconds;
    queue.push(std::move(m));
  };

  auto run_trial = [&, limit_s](const Task& t, std::shared_ptr<const MappedWorld> mapped) {
    const Clock::time_point start = Clock::now();
    const WorldEntry& w = c.worlds[t.world];
    TrialRow row = make_row(c, t, t.trial);
    std::string label = w.spec.name + " " + row.strategy + " trial " + std::to_string(t.trial) + ": ";
    try {
      if (!mapped) throw std::runtime_error("the world's mapping failed");
      model::Agent agent = frozen_agent(c, c.strategies[t.strategy], *mapped, t.seed);
      sim::Simulation sim = make_simulation(c, w, t.seed);
      EpisodeResult result = run_episode(sim, agent, w.spec.start, {limit_s, true, true, &g_cancel});
      fill(row, std::move(result), seconds_since(start));
      label += std::to_string(row.steps) + " steps" + (row.timed_out ? " (timed out)" : "");
      Message m;
      m.trial = std::move(row);
      queue.push(std::move(m));
    } catch (const Cancelled&) {
      return;
    } catch (const std::exception& e) {
      fail_row(t, t.trial, e.what());
      label += std::string("FAILED: ") + e.what();
    }
    done(t, label, seconds_since(start));
  };

  auto map_and_run = [&](int world, std::vector<Task> tasks) {
    const WorldEntry& w = c.worlds[world];
    std::shared_ptr<const MappedWorld> mapped;
    try {
      auto m = std::make_shared<MappedWorld>(map_world(c, w, mapping_seed(c, w.spec.name), &g_cancel));
      const std::string path = w.spec.name + "/mapping";
      if (c.maps && !maps.count(path)) {
        std::vector<int> all;
        for (std::size_t i = 0; i < c.scales.size(); ++i) all.push_back(static_cast<int>(i));
        Message msg;
        msg.kind = Message::map;
        msg.maps = compute_maps(w.spec, c.robot.rangefinder, map_scales(c, m->weights, all), c.map_resolution, path);
        queue.push(std::move(msg));
      }
      mapped = std::move(m);
    } catch (const Cancelled&) {
      return;
    } catch (const std::exception& e) {
      for (const Task& t : tasks) {
        fail_row(t, t.trial, std::string("mapping failed: ") + e.what());
        done(t, w.spec.name + " " + c.strategies[t.strategy].name + " trial " + std::to_string(t.trial) + ": FAILED: mapping: " + e.what(), 0.0);
      }
      return;
    }
    for (const Task& t : tasks) group.run([&, t, mapped] { run_trial(t, mapped); });
  };

  auto run_policy = [&, limit_s](const Task& t) {
    const Clock::time_point start = Clock::now();
    const WorldEntry& w = c.worlds[t.world];
    const model::StrategySpec& strategy = c.strategies[t.strategy];
    std::string label = w.spec.name + " " + strategy.name + " run " + std::to_string(t.run) + ": ";
    int episode = 0;
    try {
      model::Agent agent = fresh_agent(c, strategy, t.seed);
      sim::Simulation sim = make_simulation(c, w, t.seed);
      if (c.oja_hours > 0 || c.adjacency_hours > 0) {
        // Optional pre-mapping, as in Experiment 1's phases A and B.
        agent.mode = model::Mode::explore;
        agent.learning = {true, false, false, false};
        run_episode(sim, agent, w.spec.start, {c.oja_hours * 3600.0, false, false, &g_cancel});
        agent.learning = {false, true, false, false};
        run_episode(sim, agent, sim.pose(), {c.adjacency_hours * 3600.0, false, false, &g_cancel});
      }
      std::int64_t total = 0;
      for (episode = 0; episode < c.episodes; ++episode) {
        const Clock::time_point es = Clock::now();
        if (episode == 0) {
          agent.mode = model::Mode::explore;
          agent.learning = {true, true, false, true};
        } else {
          agent.mode = model::Mode::exploit;
          agent.learning = {true, true, true, true};
        }
        const double limit = episode == 0 ? c.discovery_limit_minutes * 60.0 : limit_s;
        TrialRow row = make_row(c, t, episode);
        EpisodeResult result = run_episode(sim, agent, w.spec.start, {limit, true, true, &g_cancel});
        fill(row, std::move(result), seconds_since(es));
        total += row.steps;
        Message m;
        m.trial = std::move(row);
        queue.push(std::move(m));
        if (c.maps && std::find(c.map_episodes.begin(), c.map_episodes.end(), episode) != c.map_episodes.end()) {
          std::vector<std::shared_ptr<const model::ScaleWeights>> weights;
          std::vector<int> indices;
          for (const auto& sc : agent.scales()) {
            weights.push_back(sc.weights);
            indices.push_back(sc.global_index);
          }
          Message mm;
          mm.kind = Message::map;
          mm.maps = compute_maps(w.spec, c.robot.rangefinder, map_scales(c, weights, indices), c.map_resolution,
                                 w.spec.name + "/" + strategy.name + "/run_" + std::to_string(t.run) + "/episode_" +
                                     std::to_string(episode));
          queue.push(std::move(mm));
        }
      }
      char buf[96];
      std::snprintf(buf, sizeof buf, "%d episodes, %lld steps", c.episodes, static_cast<long long>(total));
      label += buf;
    } catch (const Cancelled&) {
      return;
    } catch (const std::exception& e) {
      fail_row(t, episode, e.what());
      label += "FAILED in episode " + std::to_string(episode) + ": " + e.what();
    }
    done(t, label, seconds_since(start));
  };

  std::thread scheduler([&] {
    if (!policy) {
      std::map<int, std::vector<Task>> by_world;
      for (const Task& t : pending) by_world[t.world].push_back(t);
      for (auto& [world, tasks] : by_world) group.run([&, world = world, tasks = tasks] { map_and_run(world, tasks); });
    } else {
      for (const Task& t : pending) group.run([&, t] { run_policy(t); });
    }
    group.wait();
    Message m;
    m.kind = Message::all_done;
    queue.push(std::move(m));
  });

  // The one writer: journals every message as it arrives and reports progress.
  const Clock::time_point start = Clock::now();
  const bool tty = isatty(STDERR_FILENO) && !o.quiet;
  const std::size_t total = mine.size();
  std::size_t finished = mine.size() - pending.size();
  std::int64_t steps = 0;
  Clock::time_point last_draw{};
  std::string write_error;
  for (;;) {
    Message m;
    queue.pop(m);
    if (m.kind == Message::all_done) break;
    try {
      if (m.kind == Message::row) {
        steps += m.trial.steps;
        journal.append(m.trial);
        rows[key_of(m.trial)] = std::move(m.trial);
      } else if (m.kind == Message::map) {
        journal.append(m.maps);
        maps[m.maps.path] = std::move(m.maps);
      } else if (m.kind == Message::task_done) {
        ++finished;
        if (!o.quiet && !tty) {
          std::fprintf(stderr, "[%zu/%zu] %s, %.1f s\n", finished, total, m.label.c_str(), m.seconds);
        }
      }
    } catch (const std::exception& e) {
      // The journal cannot be written: stop everything, keep what is durable.
      write_error = e.what();
      g_cancel.store(true);
    }
    if (tty && (m.kind == Message::task_done || seconds_since(last_draw) > 0.5)) {
      last_draw = Clock::now();
      const double el = seconds_since(start);
      const std::size_t now_done = finished - (mine.size() - pending.size());
      const double eta = now_done ? el / now_done * (total - finished) : 0.0;
      std::fprintf(stderr, "\r\033[K[%zu/%zu] %.0f steps/s, elapsed %s, ETA %s", finished, total, el > 0 ? steps / el : 0.0,
                   format_duration(el).c_str(), now_done ? format_duration(eta).c_str() : "?");
    }
  }
  scheduler.join();
  if (tty) std::fprintf(stderr, "\n");
  std::signal(SIGINT, old_int);
  std::signal(SIGTERM, old_term);
  if (!write_error.empty()) throw std::runtime_error(write_error);
  if (g_cancel.load()) {
    std::fprintf(stderr, "msnav: interrupted; %zu of %zu tasks are recorded in %s: run the same command again to resume\n",
                 finished, total, journal_path.c_str());
    return 130;
  }

  // Every task of this shard is recorded: write the result file in one piece.
  std::vector<TrialRow> final_rows;
  bool any_failed = false;
  for (auto& [k, r] : rows) {
    any_failed = any_failed || r.failed;
    final_rows.push_back(r);
  }
  std::vector<MapSet> final_maps;
  for (auto& [p, m] : maps) final_maps.push_back(m);
  const ResultHeader header = make_header(c, o.shard_index, o.shard_count, static_cast<std::int64_t>(every.size()));
  sort_rows(header, final_rows);
  write_atomically(out, [&](const std::string& tmp) { write_result_file(tmp, header, &c, final_rows, final_maps); });
  if (!any_failed) journal.remove();  // a failed task is retried by the next run of the same command
  if (!o.quiet) {
    std::fprintf(stderr, "msnav: wrote %s (%zu rows, %s)%s\n", out.c_str(), final_rows.size(),
                 format_duration(seconds_since(start)).c_str(), any_failed ? "; some tasks FAILED" : "");
  }
  return any_failed ? 1 : 0;
}

}  // namespace msnav
