#include "experiment/runner.h"

#include <tbb/concurrent_queue.h>
#include <tbb/global_control.h>
#include <sys/ioctl.h>
#include <tbb/task_group.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdarg>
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
#include "experiment/networks.h"
#include "experiment/output_file.h"
#include "experiment/path_efficiency.h"
#include "experiment/policy_learning.h"
#include "experiment/progress.h"
#include "experiment/results.h"
#include "experiment/tasks.h"
#include "experiment/trial.h"

namespace msnav {

namespace {

std::atomic<bool> g_cancel{false};
extern "C" void on_signal(int) { g_cancel.store(true); }

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

struct Message {
  enum Kind { row, map, task_done, tick, all_done } kind = row;
  TrialRow trial;
  MapSet maps;
  int task = -1;
  std::string label;
  double seconds = 0.0;
};

// "variant seed world" (variant and seed only when there are several).
std::string world_label(const Experiment& e, const Task& t) {
  std::string label;
  if (e.variants.size() > 1) label += e.variants[t.variant].name + " ";
  if (e.root_seeds.size() > 1) label += "seed " + std::to_string(e.root_seeds[t.seed_index]) + " ";
  return label + e.base().worlds[t.world].spec.name;
}

// "variant seed world strategy trial N".
std::string task_label(const Experiment& e, const Task& t) {
  const std::string label = world_label(e, t) + " " + e.base().strategies[t.strategy].name;
  return label + (t.trial >= 0 ? " trial " + std::to_string(t.trial) : " run " + std::to_string(t.run));
}

// The width of the terminal on standard error (0 when unknown).
std::size_t terminal_width() {
  winsize ws{};
  return ioctl(STDERR_FILENO, TIOCGWINSZ, &ws) == 0 ? ws.ws_col : 0;
}

// Progress on standard error, for run and map alike: on a terminal the board's line
// redrawn twice a second (and at once when `now` asks), elsewhere (a Slurm log) a
// line every `every_s` seconds; nothing when quiet.
class ProgressPrinter {
 public:
  ProgressPrinter(bool quiet, double every_s)
      : quiet_(quiet), tty_(isatty(STDERR_FILENO) && !quiet), every_s_(every_s), start_(Clock::now()),
        last_(start_) {}
  bool tty() const { return tty_; }
  // Called often: draws when the interval has passed.
  void tick(ProgressBoard& board, std::size_t finished, std::size_t total, bool now = false) {
    if (tty_ && (now || seconds_since(last_) > 0.45)) {
      last_ = Clock::now();
      std::fprintf(stderr, "\r\033[K%s", board.line(finished, total, seconds_since(start_), terminal_width()).c_str());
      drawn_.store(true);
    } else if (!tty_ && !quiet_ && seconds_since(last_) >= every_s_) {
      last_ = Clock::now();
      std::fprintf(stderr, "%s\n", board.line(finished, total, seconds_since(start_)).c_str());
    }
  }
  // A line of its own (a finished task or mapping; printf's format), above the redrawn
  // one on a terminal. Whole, when workers note at once.
  __attribute__((format(printf, 2, 3))) void note(const char* format, ...) const {
    if (quiet_) return;
    flockfile(stderr);
    if (tty_) std::fputs("\r\033[K", stderr);
    va_list args;
    va_start(args, format);
    std::vfprintf(stderr, format, args);
    va_end(args);
    std::fputc('\n', stderr);
    drawn_.store(false);
    funlockfile(stderr);
  }
  // The redrawn line, if one is showing, is done with.
  void end() const {
    if (drawn_.load()) std::fprintf(stderr, "\n");
  }

 private:
  bool quiet_, tty_;
  double every_s_;
  Clock::time_point start_, last_;
  mutable std::atomic<bool> drawn_{false};  // a redrawn line shows, unfinished
};

// A task is done when each of its indices (its trial, or every episode of its run)
// has a final row (the attempt that was not replaced) that did not fail.
bool task_complete(const Experiment& e, const Task& t, const std::map<RowKey, TrialRow>& rows) {
  auto index_done = [&](int index) {
    const TrialRow probe = make_row(e, t, index, 0);
    for (auto it = rows.lower_bound(key_of(probe)); it != rows.end(); ++it) {
      const TrialRow& r = it->second;
      if (r.variant != probe.variant || r.root_seed != probe.root_seed || r.world != probe.world ||
          r.strategy != probe.strategy || r.run != probe.run || r.index != index)
        break;
      if (!r.replaced) return !r.failed;
    }
    return false;
  };
  if (t.trial >= 0) return index_done(t.trial);
  for (int ep = 0; ep < e.base().episodes; ++ep)
    if (!index_done(ep)) return false;
  return true;
}

}  // namespace

std::string output_path(const Experiment& e, const RunOptions& o) {
  std::string base = o.out.empty() ? e.output : o.out;
  if (base.empty())
    throw ConfigError(e.file, "output", "the experiment names no output file: give one with --out or an output key");
  if (!o.out.empty() || o.shard_count <= 1) return base;
  if (base.size() > 3 && base.substr(base.size() - 3) == ".h5") base.resize(base.size() - 3);
  return base + ".shard-" + std::to_string(o.shard_index) + "-of-" + std::to_string(o.shard_count) + ".h5";
}

int run_experiment(const Experiment& e, const RunOptions& o) {
  if (o.shard_count < 1 || o.shard_index < 0 || o.shard_index >= o.shard_count)
    throw ConfigError("--shard", "", "expected K/N with 0 <= K < N");
  const std::string out = output_path(e, o);
  const std::filesystem::path parent = std::filesystem::path(out).parent_path();
  if (!parent.empty()) std::filesystem::create_directories(parent);

  const std::vector<Task> every = all_tasks(e);
  std::vector<Task> mine;
  // Contiguous slices: tasks are seed- and world-major, so a shard maps as few worlds as it can.
  const std::size_t lo = every.size() * o.shard_index / o.shard_count;
  const std::size_t hi = every.size() * (o.shard_index + 1) / o.shard_count;
  for (std::size_t i = lo; i < hi; ++i) mine.push_back(every[i]);

  // Saved networks stand in for the mappings: every one this shard needs must be there.
  std::unique_ptr<NetworkLibrary> networks;
  if (!o.networks.empty()) {
    if (e.kind != ExperimentKind::path_efficiency)
      throw ConfigError(e.file, "kind", "is a policy-learning experiment, which has no mapping phase: --networks is for "
                                        "path-efficiency experiments");
    networks = std::make_unique<NetworkLibrary>(o.networks);
    networks->require(e, mappings_of(e, mine));
  }

  // One writer of `out` at a time, from before anything of it is read until the end.
  const OutputLock lock(out);
  for (const std::string& stale : remove_stale_temporaries(out))
    if (!o.quiet) std::fprintf(stderr, "msnav: removed %s, left by a writer that is gone\n", stale.c_str());
  const std::string journal_path = out + ".journal";
  std::error_code ec;
  const bool have_journal = std::filesystem::symlink_status(journal_path, ec).type() != std::filesystem::file_type::not_found;
  if (output_already_written(out, e.hash, numerics_fingerprint(), o.shard_index, o.shard_count) && !have_journal) {
    if (!o.quiet) std::fprintf(stderr, "msnav: %s is already complete for this experiment\n", out.c_str());
    for (const auto& r : read_rows(out, false))
      if (r.failed) return 1;
    return 0;
  }

  Journal journal(journal_path, e.hash, o.shard_index, o.shard_count);
  std::map<RowKey, TrialRow> rows;
  for (const auto& r : journal.rows()) rows[key_of(r)] = r;
  std::map<std::string, MapSet> maps;
  for (const auto& m : journal.maps()) maps[m.path] = m;
  std::set<std::string> recorded_maps;  // read-only while workers run
  for (const auto& [path, m] : maps) recorded_maps.insert(path);

  std::vector<Task> pending;
  for (const Task& t : mine)
    if (!task_complete(e, t, rows)) pending.push_back(t);
  if (journal.resumed() && !o.quiet)
    std::fprintf(stderr, "msnav: resuming %s: %zu of %zu tasks already done\n", out.c_str(), mine.size() - pending.size(),
                 mine.size());

  const int threads = o.threads > 0 ? o.threads : std::max(1u, std::thread::hardware_concurrency());
  g_cancel.store(false);
  auto old_int = std::signal(SIGINT, on_signal);
  auto old_term = std::signal(SIGTERM, on_signal);

  // Path efficiency: one mapping per root seed, world and mapping key, shared by the
  // trials of every variant with that key.
  std::map<std::tuple<int, int, std::string>, std::vector<Task>> by_mapping;
  if (e.kind == ExperimentKind::path_efficiency)
    for (const Task& t : pending) by_mapping[{t.seed_index, t.world, e.variants[t.variant].config.mapping_key}].push_back(t);
  const bool trials = e.kind == ExperimentKind::path_efficiency;
  const int pieces[kWorkKinds] = {static_cast<int>(by_mapping.size()), trials ? static_cast<int>(pending.size()) : 0,
                                  trials ? 0 : static_cast<int>(pending.size())};
  ProgressBoard board(threads, pieces);

  tbb::concurrent_bounded_queue<Message> queue;
  tbb::global_control control(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(threads));
  tbb::task_group group;

  TaskOutput output;
  output.row = [&](TrialRow&& r) {
    Message m;
    m.trial = std::move(r);
    queue.push(std::move(m));
  };
  output.want_map = [&](const std::string& path) { return !recorded_maps.count(path); };
  output.map = [&](MapSet&& set) {
    Message m;
    m.kind = Message::map;
    m.maps = std::move(set);
    queue.push(std::move(m));
  };
  output.cancel = &g_cancel;

  auto fail = [&](const Task& t, const std::string& error) {
    TrialRow r = make_row(e, t, t.trial >= 0 ? t.trial : 0, 0);
    r.failed = true;
    r.error = error.substr(0, 255);
    output.row(std::move(r));
  };
  auto done = [&](const Task& t, const std::string& summary, double seconds) {
    Message m;
    m.kind = Message::task_done;
    m.task = t.id;
    m.label = task_label(e, t) + ": " + summary;
    m.seconds = seconds;
    queue.push(std::move(m));
  };
  // Runs one task's work with its own progress slot; a failure becomes a failed row,
  // a cancel ends it silently.
  auto guarded = [&](const Task& t, auto&& work) {
    const Clock::time_point start = Clock::now();
    const ExperimentConfig& c = e.variants[t.variant].config;
    TaskOutput mine = output;
    mine.progress = trials ? board.start(WorkKind::trial, task_label(e, t))
                           : board.start(WorkKind::run, task_label(e, t), c.oja_hours * 3600.0,
                                         c.adjacency_hours * 3600.0, c.episodes);
    try {
      const std::string summary = work(mine);
      done(t, summary, seconds_since(start));
    } catch (const Cancelled&) {
    } catch (const std::exception& err) {
      fail(t, err.what());
      done(t, std::string("FAILED: ") + err.what(), seconds_since(start));
    }
    board.finish(mine.progress);
  };

  auto map_and_run = [&](std::vector<Task> tasks) {
    const ExperimentConfig& c = e.variants[tasks.front().variant].config;
    TaskOutput mapping = output;
    mapping.progress = board.start(WorkKind::mapping, world_label(e, tasks.front()) + " mapping", c.oja_hours * 3600.0,
                                   c.adjacency_hours * 3600.0);
    std::shared_ptr<const MappedWorld> mapped;
    try {
      mapped = map_for_trials(e, tasks.front(), mapping, networks.get());
    } catch (const Cancelled&) {
    } catch (const std::exception& err) {
      for (const Task& t : tasks) {
        fail(t, std::string("mapping failed: ") + err.what());
        done(t, std::string("FAILED: mapping: ") + err.what(), 0.0);
      }
      board.skip(WorkKind::trial, static_cast<int>(tasks.size()));
    }
    board.finish(mapping.progress);
    if (!mapped) return;
    for (const Task& t : tasks)
      group.run([&, t, mapped] { guarded(t, [&](const TaskOutput& out) { return run_path_trial(e, t, *mapped, out); }); });
  };

  std::thread scheduler([&] {
    if (e.kind == ExperimentKind::path_efficiency) {
      for (auto& [key, tasks] : by_mapping) group.run([&, tasks = tasks] { map_and_run(tasks); });
    } else {
      for (const Task& t : pending)
        group.run([&, t] { guarded(t, [&](const TaskOutput& out) { return run_policy_task(e, t, out); }); });
    }
    group.wait();
    Message m;
    m.kind = Message::all_done;
    queue.push(std::move(m));
  });

  // A tick twice a second, so that progress is drawn while no task finishes (a mapping
  // takes minutes).
  std::atomic<bool> ticking{!o.quiet};
  std::thread ticker([&] {
    while (ticking.load()) {
      for (int i = 0; i < 5 && ticking.load(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(100));
      Message m;
      m.kind = Message::tick;
      queue.push(std::move(m));
    }
  });

  // The one writer: journals every message as it arrives and reports progress: on a
  // terminal a line redrawn twice a second, elsewhere (a Slurm log) a line per task and
  // one every progress_seconds.
  const Clock::time_point start = Clock::now();
  ProgressPrinter progress(o.quiet, o.progress_seconds);
  const std::size_t total = mine.size();
  std::size_t finished = mine.size() - pending.size();
  std::string write_error;
  for (;;) {
    Message m;
    queue.pop(m);
    if (m.kind == Message::all_done) break;
    try {
      if (m.kind == Message::row) {
        journal.append(m.trial);
        rows[key_of(m.trial)] = std::move(m.trial);
      } else if (m.kind == Message::map) {
        journal.append(m.maps);
        maps[m.maps.path] = std::move(m.maps);
      } else if (m.kind == Message::task_done) {
        ++finished;
        // (On a terminal the redrawn line says it.)
        if (!progress.tty()) progress.note("[%zu/%zu] %s, %.1f s", finished, total, m.label.c_str(), m.seconds);
      }
    } catch (const std::exception& err) {
      // The journal cannot be written: stop everything, keep what is durable.
      write_error = err.what();
      g_cancel.store(true);
    }
    progress.tick(board, finished, total, m.kind == Message::task_done);
  }
  ticking.store(false);
  ticker.join();
  scheduler.join();
  progress.end();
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
  // Links of the variants sharing a mapping, for the (variant, seed, world) this shard holds.
  std::set<std::string> held;
  for (const Task& t : mine)
    held.insert(e.variants[t.variant].name + "/seed_" + std::to_string(e.root_seeds[t.seed_index]) + "/" +
                e.base().worlds[t.world].spec.name + "/mapping");
  std::vector<std::pair<std::string, std::string>> links;
  for (const auto& link : mapping_map_links(e))
    if (held.count(link.first)) links.push_back(link);
  ResultHeader header = make_header(e, o.shard_index, o.shard_count, static_cast<std::int64_t>(every.size()));
  header.command_line = o.command_line;
  header.threads = threads;
  sort_rows(header, final_rows);
  write_atomically(
      out, [&](const std::string& tmp) { write_result_file(tmp, header, &e, final_rows, final_maps, links); },
      "every task is recorded in " + journal_path + ": free space and run the same command again to write it");
  if (!any_failed) journal.remove();  // a failed task is retried by the next run of the same command
  if (!o.quiet) {
    std::fprintf(stderr, "msnav: wrote %s (%zu rows, %s)%s\n", out.c_str(), final_rows.size(),
                 format_duration(seconds_since(start)).c_str(), any_failed ? "; some tasks FAILED" : "");
  }
  return any_failed ? 1 : 0;
}

namespace {

// True when `o.out` is this experiment's network file of this shard, complete (a
// re-run leaves it be); throws ConfigError when it is anything else.
bool networks_already_written(const Experiment& e, const MapOptions& o) {
  if (!std::filesystem::exists(o.out)) return false;
  NetworksHeader h;
  try {
    h = read_networks_header(o.out);
  } catch (const ConfigError& err) {
    throw ConfigError(o.out, "", std::string("exists and is not a readable msnav network file (") + err.what() +
                                     "); refusing to overwrite it: move it away or choose another --out");
  }
  if (h.config_hash != e.hash || h.numerics != numerics_fingerprint() || h.shard_index != o.shard_index ||
      h.shard_count != o.shard_count)
    throw ConfigError(o.out, "config_hash", "holds networks of another experiment config, build or shard; it is "
                                            "never overwritten: move it away or choose another --out");
  if (!o.quiet) std::fprintf(stderr, "msnav: %s is already complete for this experiment\n", o.out.c_str());
  return true;
}

}  // namespace

int map_experiment(const Experiment& e, const MapOptions& o) {
  if (e.kind != ExperimentKind::path_efficiency)
    throw ConfigError(e.file, "kind", "is a policy-learning experiment: it has no mapping phase, so there is no network "
                                      "to save (msnav map is for path-efficiency experiments)");
  if (o.shard_count < 1 || o.shard_index < 0 || o.shard_index >= o.shard_count)
    throw ConfigError("--shard", "", "expected K/N with 0 <= K < N");
  if (o.out.empty()) throw ConfigError("--out", "", "msnav map needs the network file to write: --out NETWORKS.h5");
  const std::vector<Mapping> every = all_mappings(e);
  std::vector<Mapping> mine;
  const std::size_t lo = every.size() * o.shard_index / o.shard_count;
  const std::size_t hi = every.size() * (o.shard_index + 1) / o.shard_count;
  for (std::size_t i = lo; i < hi; ++i) mine.push_back(every[i]);

  const std::filesystem::path parent = std::filesystem::path(o.out).parent_path();
  if (!parent.empty()) std::filesystem::create_directories(parent);
  // One writer of the network file at a time, as for a result file.
  const OutputLock lock(o.out);
  for (const std::string& stale : remove_stale_temporaries(o.out))
    if (!o.quiet) std::fprintf(stderr, "msnav: removed %s, left by a writer that is gone\n", stale.c_str());
  if (networks_already_written(e, o)) return 0;

  auto label = [&](const Mapping& m) {
    Task t;
    t.variant = m.variant;
    t.seed_index = m.seed_index;
    t.world = m.world;
    return world_label(e, t);
  };
  const int threads = o.threads > 0 ? o.threads : std::max(1u, std::thread::hardware_concurrency());
  g_cancel.store(false);
  auto old_int = std::signal(SIGINT, on_signal);
  auto old_term = std::signal(SIGTERM, on_signal);
  const Clock::time_point start = Clock::now();
  std::vector<std::shared_ptr<const MappedWorld>> networks(mine.size());
  std::vector<std::string> errors(mine.size());
  const int pieces[kWorkKinds] = {static_cast<int>(mine.size()), 0, 0};
  ProgressBoard board(threads, pieces);
  std::atomic<std::size_t> finished{0};
  std::atomic<bool> mapping_done{false};
  ProgressPrinter progress(o.quiet, o.progress_seconds);
  {
    tbb::global_control control(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(threads));
    tbb::task_group group;
    std::thread scheduler([&] {
      for (std::size_t i = 0; i < mine.size(); ++i)
        group.run([&, i] {
          const ExperimentConfig& c = e.variants[mine[i].variant].config;
          ProgressSlot* slot = board.start(WorkKind::mapping, label(mine[i]) + " mapping", c.oja_hours * 3600.0,
                                           c.adjacency_hours * 3600.0);
          const Clock::time_point t0 = Clock::now();
          try {
            networks[i] = map_network(e, mine[i], &g_cancel, slot);
          } catch (const Cancelled&) {
          } catch (const std::exception& err) {
            errors[i] = err.what();
          }
          board.finish(slot);
          const std::size_t n = ++finished;
          if (networks[i])
            progress.note("[%zu/%zu] mapped %s, %.1f s", n, mine.size(), label(mine[i]).c_str(), seconds_since(t0));
        });
      group.wait();
      mapping_done.store(true);
    });
    while (!mapping_done.load()) {
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
      if (!mapping_done.load()) progress.tick(board, finished.load(), mine.size());
    }
    scheduler.join();
  }
  progress.end();
  std::signal(SIGINT, old_int);
  std::signal(SIGTERM, old_term);
  if (g_cancel.load()) {
    std::fprintf(stderr, "msnav: interrupted; nothing was written to %s\n", o.out.c_str());
    return 130;
  }
  bool any_failed = false;
  for (std::size_t i = 0; i < mine.size(); ++i)
    if (!errors[i].empty()) {
      any_failed = true;
      std::fprintf(stderr, "msnav: mapping %s FAILED: %s\n", label(mine[i]).c_str(), errors[i].c_str());
    }
  if (any_failed) {
    std::fprintf(stderr, "msnav: nothing was written to %s\n", o.out.c_str());
    return 1;
  }
  write_atomically(
      o.out,
      [&](const std::string& tmp) {
        write_networks_file(tmp, e, mine, networks, o.shard_index, o.shard_count, o.command_line);
      },
      "nothing was written to " + o.out + ": free space and map again");
  if (!o.quiet)
    std::fprintf(stderr, "msnav: wrote %s (%zu of %zu networks, %s)\n", o.out.c_str(), mine.size(), every.size(),
                 format_duration(seconds_since(start)).c_str());
  return 0;
}

}  // namespace msnav
