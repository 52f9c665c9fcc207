#include "experiment/progress.h"

#include <algorithm>
#include <cstdio>

namespace msnav {

namespace {
using Clock = std::chrono::steady_clock;
}  // namespace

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

double ProgressSlot::fraction() const {
  const Phase p = static_cast<Phase>(phase.load(std::memory_order_relaxed));
  const double done = phase_sim_s.load(std::memory_order_relaxed);
  if (kind == WorkKind::mapping) {
    const double planned = oja_sim_s + adjacency_sim_s;
    if (planned <= 0.0) return -1.0;
    // Goal discovery runs until the goal: guess that as much of it is left as is done.
    const double f = p == Phase::oja         ? done / planned
                     : p == Phase::adjacency ? (oja_sim_s + done) / planned
                     : p == Phase::discovery ? (planned + done) / (planned + 2.0 * done)
                                             : 0.0;
    return std::min(f, 0.99);
  }
  if (kind == WorkKind::run && episodes > 0) return static_cast<double>(episode.load(std::memory_order_relaxed)) / episodes;
  return -1.0;
}

std::string ProgressSlot::describe() const {
  const Phase p = static_cast<Phase>(phase.load(std::memory_order_relaxed));
  const std::string done = format_duration(phase_sim_s.load(std::memory_order_relaxed));
  const std::string prefix = label + (kind == WorkKind::mapping ? ": " : kind == WorkKind::run ? ": mapping " : ": ");
  switch (p) {
    case Phase::starting:
      return label + ": starting";
    case Phase::oja:
      return prefix + "oja " + done + " of " + format_duration(oja_sim_s) + " simulated";
    case Phase::adjacency:
      return prefix + "adjacency " + done + " of " + format_duration(adjacency_sim_s) + " simulated";
    case Phase::discovery:
      return label + ": goal discovery, " + done + " simulated";
    case Phase::episode:
      return label + ": episode " + std::to_string(episode.load(std::memory_order_relaxed)) + " of " +
             std::to_string(episodes) + ", " + done + " simulated";
    case Phase::trial:
      break;
  }
  return label + ": " + done + " simulated";
}

Eta estimate_eta(const WorkTally (&tally)[kWorkKinds], int threads) {
  static const char* const names[kWorkKinds] = {"mapping", "trials", "runs"};
  Eta eta;
  double total = 0.0, longest = 0.0;
  bool all = true, any = false;
  for (int k = 0; k < kWorkKinds; ++k) {
    const WorkTally& t = tally[k];
    if (t.unstarted == 0 && t.active.empty()) continue;
    double mean = -1.0;
    if (t.finished > 0) {
      mean = t.finished_wall_s / t.finished;
    } else {
      double sum = 0.0;
      int n = 0;
      for (const auto& [wall, f] : t.active)
        if (f >= 0.01) sum += wall / f, ++n;
      if (n > 0) mean = sum / n;
    }
    double left = 0.0;
    bool known = true;
    for (const auto& [wall, f] : t.active) {
      double r;
      if (f >= 0.01) {
        r = wall * (1.0 - f) / f;
      } else if (mean >= 0.0) {
        r = std::max(mean - wall, 0.0);
      } else {
        known = false;
        break;
      }
      left += r;
      longest = std::max(longest, r);
    }
    if (known && t.unstarted > 0) {
      if (mean >= 0.0) {
        left += t.unstarted * mean;
        longest = std::max(longest, mean);
      } else {
        known = false;
      }
    }
    if (!known) {
      all = false;
      continue;
    }
    total += left;
    eta.of += std::string(any ? " and " : "") + names[k];
    any = true;
  }
  eta.known = all;
  eta.partial = !all && any;
  if (!eta.partial) eta.of.clear();
  eta.seconds = std::max(total / std::max(threads, 1), longest);
  return eta;
}

ProgressBoard::ProgressBoard(int threads, const int (&pieces)[kWorkKinds]) : threads_(threads) {
  for (int k = 0; k < kWorkKinds; ++k) tally_[k].unstarted = pieces[k];
}

ProgressSlot* ProgressBoard::start(WorkKind kind, const std::string& label, double oja_sim_s, double adjacency_sim_s,
                                   int episodes) {
  std::lock_guard<std::mutex> lock(mutex_);
  ProgressSlot& s = slots_.emplace_back();
  s.kind = kind;
  s.label = label;
  s.oja_sim_s = oja_sim_s;
  s.adjacency_sim_s = adjacency_sim_s;
  s.episodes = episodes;
  s.started = Clock::now();
  s.steps = &steps_;
  WorkTally& t = tally_[static_cast<int>(kind)];
  t.unstarted = std::max(t.unstarted - 1, 0);
  return &s;
}

void ProgressBoard::finish(ProgressSlot* slot) {
  std::lock_guard<std::mutex> lock(mutex_);
  WorkTally& t = tally_[static_cast<int>(slot->kind)];
  ++t.finished;
  t.finished_wall_s += std::chrono::duration<double>(Clock::now() - slot->started).count();
  slots_.remove_if([&](const ProgressSlot& s) { return &s == slot; });
}

void ProgressBoard::skip(WorkKind kind, int n) {
  std::lock_guard<std::mutex> lock(mutex_);
  WorkTally& t = tally_[static_cast<int>(kind)];
  t.unstarted = std::max(t.unstarted - n, 0);
}

std::string ProgressBoard::line(std::size_t finished, std::size_t total, double elapsed_s, std::size_t width) {
  std::string running;
  WorkTally tally[kWorkKinds];
  {
    std::lock_guard<std::mutex> lock(mutex_);
    const Clock::time_point now = Clock::now();
    for (int k = 0; k < kWorkKinds; ++k) {
      tally[k] = tally_[k];
      tally[k].active.clear();
    }
    for (const ProgressSlot& s : slots_) {
      tally[static_cast<int>(s.kind)].active.emplace_back(std::chrono::duration<double>(now - s.started).count(),
                                                          s.fraction());
      running += (running.empty() ? "" : "; ") + s.describe();
    }
  }
  const Eta eta = estimate_eta(tally, threads_);
  std::string when = "ETA ?";
  if (eta.known) when = "ETA " + format_duration(eta.seconds);
  if (eta.partial) when = "ETA " + format_duration(eta.seconds) + " for the " + eta.of;
  char head[160];
  std::snprintf(head, sizeof head, "[%zu/%zu] %.0f steps/s, elapsed %s, %s", finished, total,
                elapsed_s > 0 ? static_cast<double>(steps()) / elapsed_s : 0.0, format_duration(elapsed_s).c_str(),
                when.c_str());
  std::string out = head;
  if (!running.empty()) out += " | " + running;
  if (width > 0 && out.size() >= width) out.resize(width - 1);
  return out;
}

}  // namespace msnav
