#pragma once
// Progress of a run. Every piece of work under way (a world's mapping, a trial, a run
// of episodes) holds a slot whose atomics its worker sets every few hundred steps, with
// no lock in the step loop; the writer thread reads the slots to draw a line with the
// phase, the simulated time done, the step rate and an ETA.
#include <atomic>
#include <chrono>
#include <cstdint>
#include <list>
#include <mutex>
#include <string>
#include <vector>

namespace msnav {

enum class Phase : int { starting, oja, adjacency, discovery, trial, episode };
enum class WorkKind : int { mapping, trial, run };
constexpr int kWorkKinds = 3;

// One piece of work under way. The worker calls begin_phase and advance; the writer
// only reads.
struct ProgressSlot {
  WorkKind kind = WorkKind::trial;
  std::string label;
  double oja_sim_s = 0.0, adjacency_sim_s = 0.0;  // mapping: the planned phases A and B
  int episodes = 0;                                // run: its episodes
  std::chrono::steady_clock::time_point started;

  std::atomic<int> phase{static_cast<int>(Phase::starting)};
  std::atomic<int> episode{0};            // run: the episode under way
  std::atomic<double> phase_sim_s{0.0};   // simulated seconds done in the current phase
  std::atomic<double> before_sim_s{0.0};  // simulated seconds of the phases before it
  std::atomic<std::int64_t>* steps = nullptr;  // the run's counted steps, shared by every slot

  void begin_phase(Phase p, int episode_index = 0) {
    before_sim_s.store(before_sim_s.load(std::memory_order_relaxed) + phase_sim_s.load(std::memory_order_relaxed),
                       std::memory_order_relaxed);
    phase_sim_s.store(0.0, std::memory_order_relaxed);
    episode.store(episode_index, std::memory_order_relaxed);
    phase.store(static_cast<int>(p), std::memory_order_relaxed);
  }
  // `sim_s` simulated seconds into the phase, `new_steps` counted steps since the last call.
  void advance(double sim_s, std::int64_t new_steps) {
    phase_sim_s.store(sim_s, std::memory_order_relaxed);
    if (steps) steps->fetch_add(new_steps, std::memory_order_relaxed);
  }
  // The share of the work done (0..1), or -1 when it cannot be told (a trial runs
  // until its goal). Goal discovery, also run until the goal, is guessed to need as
  // much simulated time again as it has taken.
  double fraction() const;
  // "env1_open mapping: adjacency 1h12m of 3h00m simulated".
  std::string describe() const;
};

// What the ETA is computed from, per kind of work: how many pieces are not started,
// the wall time of the finished ones, and for each one under way its wall time so
// far and its fraction done (or -1).
struct WorkTally {
  int unstarted = 0;
  int finished = 0;
  double finished_wall_s = 0.0;
  std::vector<std::pair<double, double>> active;  // (wall seconds so far, fraction or -1)
};
struct Eta {
  bool known = false;  // every kind with work left has an estimate
  double seconds = 0.0;
  bool partial = false;  // known only for the kinds in `of` (e.g. "mapping")
  std::string of;
};
// Each kind's pieces take as long as its finished ones took on average (or, before
// any finishes, as its running ones extrapolate to); the pieces share `threads`
// workers, and the run lasts at least as long as its longest remaining piece.
Eta estimate_eta(const WorkTally (&tally)[kWorkKinds], int threads);

class ProgressBoard {
 public:
  // `pieces[k]`: the pieces of work of kind k this run will do.
  ProgressBoard(int threads, const int (&pieces)[kWorkKinds]);

  // A piece of work begins: a mapping with its planned phases A and B (simulated
  // seconds), a trial, or a run of `episodes` episodes (maybe mapped first).
  ProgressSlot* start(WorkKind kind, const std::string& label, double oja_sim_s = 0.0, double adjacency_sim_s = 0.0,
                      int episodes = 0);
  void finish(ProgressSlot* slot);
  // `n` pieces of `kind` will not run after all (their world's mapping failed).
  void skip(WorkKind kind, int n);

  std::int64_t steps() const { return steps_.load(std::memory_order_relaxed); }
  // "[3/32] 21500 steps/s, elapsed 1m02s, ETA 5m10s | env1_open mapping: oja 12m of
  // 3h00m simulated; ..."; `width` > 0 cuts it to fewer characters than that.
  std::string line(std::size_t finished, std::size_t total, double elapsed_s, std::size_t width = 0);

 private:
  int threads_;
  std::mutex mutex_;
  std::list<ProgressSlot> slots_;
  WorkTally tally_[kWorkKinds];
  std::atomic<std::int64_t> steps_{0};
};

// "45s", "12m05s", "3h02m".
std::string format_duration(double seconds);

}  // namespace msnav
