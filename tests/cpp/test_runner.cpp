// The experiment runner end to end, through the msnav binary: results independent
// of thread count, shards and interruption; merge's refusals; config errors.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <fcntl.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <thread>

#include "experiment/journal.h"
#include "experiment/results.h"
#include "test_util.h"

namespace msnav {
namespace {

namespace fs = std::filesystem;

// The smoke experiment, shrunk further so each run takes a few seconds.
const std::string kShrink =
    " --set mapping.oja_hours=0.05 --set mapping.adjacency_hours=0.05 --set time_limit_minutes=4 --set maps.resolution=1.0";

std::string smoke() { return test::source_path("experiments/smoke.yaml"); }
std::string msnav() { return MSNAV_BIN; }

fs::path scratch(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("msnav-test-" + std::to_string(getpid()));
  fs::create_directories(dir);
  const fs::path p = dir / name;
  fs::remove(p);
  fs::remove(p.string() + ".journal");
  return p;
}

int run(const std::string& args, std::string* output = nullptr) {
  return test::run_command(msnav() + " run " + smoke() + kShrink + " --quiet " + args, output);
}

// Everything but wall-clock time must be identical.
void expect_same_results(const std::string& a, const std::string& b) {
  const auto ra = read_rows(a, true), rb = read_rows(b, true);
  ASSERT_EQ(ra.size(), rb.size());
  for (std::size_t i = 0; i < ra.size(); ++i) {
    SCOPED_TRACE(ra[i].world + " " + ra[i].strategy + " " + std::to_string(ra[i].index));
    EXPECT_EQ(ra[i].world, rb[i].world);
    EXPECT_EQ(ra[i].strategy, rb[i].strategy);
    EXPECT_EQ(ra[i].run, rb[i].run);
    EXPECT_EQ(ra[i].index, rb[i].index);
    EXPECT_EQ(ra[i].seed, rb[i].seed);
    EXPECT_EQ(ra[i].steps, rb[i].steps);
    EXPECT_EQ(ra[i].reached_goal, rb[i].reached_goal);
    EXPECT_EQ(ra[i].timed_out, rb[i].timed_out);
    EXPECT_EQ(ra[i].sim_time_s, rb[i].sim_time_s);
    EXPECT_EQ(ra[i].failed, rb[i].failed);
    EXPECT_TRUE(ra[i].trajectory == rb[i].trajectory);
    EXPECT_TRUE(ra[i].dominant == rb[i].dominant);
  }
  EXPECT_EQ(read_header(a).config_hash, read_header(b).config_hash);
}

// One uninterrupted 2-thread run, shared by the tests below.
const std::string& reference() {
  static const std::string path = [] {
    const auto p = scratch("reference.h5");
    std::string out;
    EXPECT_EQ(run("--threads 2 --out " + p.string(), &out), 0) << out;
    return p.string();
  }();
  return path;
}

TEST(Runner, ReferenceRunHasEveryTrialAndTrajectory) {
  const auto rows = read_rows(reference(), true);
  ASSERT_EQ(rows.size(), 8u);  // 2 worlds x 2 strategies x 2 trials
  for (const auto& r : rows) {
    EXPECT_FALSE(r.failed) << r.error;
    EXPECT_GT(r.steps, 0);
    EXPECT_EQ(r.trajectory.size(), 3u * r.steps);
    EXPECT_EQ(r.dominant.size(), static_cast<std::size_t>(r.steps));
    EXPECT_NE(r.reached_goal, r.timed_out);
    EXPECT_GE(r.sim_time_s, r.steps * 0.192 - 1e-6);
  }
  EXPECT_FALSE(fs::exists(reference() + ".journal"));
  // Trials of one world and strategy differ only by their seeds.
  EXPECT_NE(rows[0].seed, rows[1].seed);
}

TEST(Runner, OneThreadEqualsTwoThreads) {
  const auto p = scratch("one_thread.h5");
  std::string out;
  ASSERT_EQ(run("--threads 1 --out " + p.string(), &out), 0) << out;
  expect_same_results(reference(), p.string());
}

TEST(Runner, TwoShardsMergedEqualTheUnshardedRun) {
  const auto s0 = scratch("shard0.h5"), s1 = scratch("shard1.h5"), merged = scratch("merged.h5");
  std::string out;
  ASSERT_EQ(run("--threads 1 --shard 0/2 --out " + s0.string(), &out), 0) << out;
  ASSERT_EQ(run("--threads 2 --shard 1/2 --out " + s1.string(), &out), 0) << out;
  EXPECT_EQ(read_rows(s0.string(), false).size(), 4u);
  // Shard order on the command line does not matter.
  ASSERT_EQ(test::run_command(msnav() + " merge " + merged.string() + " " + s1.string() + " " + s0.string(), &out), 0) << out;
  expect_same_results(reference(), merged.string());
  const auto h = read_header(merged.string());
  EXPECT_EQ(h.shard_count, 1);

  // Refusals: a missing shard, a duplicated shard, shards of different configs.
  const auto bad = scratch("bad_merge.h5");
  EXPECT_EQ(test::run_command(msnav() + " merge " + bad.string() + " " + s0.string(), &out), 2);
  EXPECT_NE(out.find("shard 1 of 2 missing"), std::string::npos) << out;
  EXPECT_EQ(test::run_command(msnav() + " merge " + bad.string() + " " + s0.string() + " " + s0.string(), &out), 2);
  EXPECT_NE(out.find("given twice"), std::string::npos) << out;
  const auto other = scratch("other_config_shard1.h5");
  ASSERT_EQ(run("--set seed=99 --shard 1/2 --out " + other.string(), &out), 0) << out;
  EXPECT_EQ(test::run_command(msnav() + " merge " + bad.string() + " " + s0.string() + " " + other.string(), &out), 2);
  EXPECT_NE(out.find("different experiment config"), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(bad));
}

TEST(Runner, KilledRunResumesToTheUninterruptedResult) {
  const auto p = scratch("killed.h5");
  const auto log = scratch("killed.log");
  // Start without --quiet so the log shows finished tasks; kill -9 after the second.
  const std::string cmd = msnav() + " run " + smoke() + kShrink + " --threads 2 --out " + p.string();
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    dup2(fd, 2);
    execl("/bin/sh", "sh", "-c", ("exec " + cmd).c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  bool killed = false;
  for (int i = 0; i < 1200 && !killed; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    std::ifstream in(log);
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (text.find("[2/8]") != std::string::npos) {
      kill(pid, SIGKILL);
      killed = true;
    }
  }
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(killed) << "the run finished or stalled before it could be killed";
  ASSERT_TRUE(WIFSIGNALED(status));
  EXPECT_FALSE(fs::exists(p)) << "no result file before the run completes";
  EXPECT_TRUE(fs::exists(p.string() + ".journal"));
  std::string out;
  ASSERT_EQ(test::run_command(cmd, &out), 0) << out;
  EXPECT_NE(out.find("resuming"), std::string::npos) << out;
  expect_same_results(reference(), p.string());
  // Running it once more finds it complete and leaves it alone.
  const auto before = fs::last_write_time(p);
  ASSERT_EQ(test::run_command(cmd, &out), 0) << out;
  EXPECT_NE(out.find("already complete"), std::string::npos) << out;
  EXPECT_EQ(before, fs::last_write_time(p));
}

TEST(Runner, NeverAppendsToAResultOfAnotherConfigOrAForeignFile) {
  const auto p = scratch("guarded.h5");
  fs::copy_file(reference(), p);
  std::string out;
  EXPECT_EQ(run("--set seed=5 --out " + p.string(), &out), 2);
  EXPECT_NE(out.find(p.string()), std::string::npos) << out;
  EXPECT_NE(out.find("different experiment config"), std::string::npos) << out;
  expect_same_results(reference(), p.string());  // untouched

  const auto foreign = scratch("foreign.h5");
  { std::ofstream(foreign) << "not an HDF5 file\n"; }
  EXPECT_EQ(run("--out " + foreign.string(), &out), 2);
  EXPECT_NE(out.find("refusing to overwrite"), std::string::npos) << out;
  std::ifstream in(foreign);
  std::string first;
  std::getline(in, first);
  EXPECT_EQ(first, "not an HDF5 file");
}

TEST(Journal, MapsComeBackBitForBitAndSilentEntriesAreNotStored) {
  // 2000 place-rate entries, 7 of them non-zero: NaN (inside a wall), -0, a
  // subnormal and ordinary rates; the rest exactly 0.
  MapSet m;
  m.path = "env1_open/mapping";
  m.x = {-0.5, 0.5};
  m.y = {-0.5, 0.5};
  ScaleMap s;
  s.scale = "small";
  s.sigma_r = 0.5;
  s.n_cells = 500;
  s.place_rates.assign(2000, 0.0f);
  const float specials[] = {std::nanf(""), -0.0f, 1e-42f, 0.25f, 1.0f, 0.999f, 3e-8f};
  for (int i = 0; i < 7; ++i) s.place_rates[i * 283] = specials[i];
  s.reward = {0.0f, 0.5f, 1.0f, std::nanf("")};
  m.scales.push_back(s);
  const auto path = scratch("maps.h5.journal");
  fs::remove(path);
  {
    Journal j(path.string(), "hash", 0, 1);
    j.append(m);
  }
  // Header (about 60 bytes) plus 7 x 8 bytes of sparse entries: far under the
  // 8000 bytes the dense rates would take.
  EXPECT_LT(fs::file_size(path), 1000u);
  Journal j(path.string(), "hash", 0, 1);
  ASSERT_EQ(j.maps().size(), 1u);
  const ScaleMap& back = j.maps()[0].scales.at(0);
  ASSERT_EQ(back.place_rates.size(), s.place_rates.size());
  EXPECT_EQ(std::memcmp(back.place_rates.data(), s.place_rates.data(), 4 * s.place_rates.size()), 0);
  EXPECT_EQ(std::memcmp(back.reward.data(), s.reward.data(), 4 * s.reward.size()), 0);
  EXPECT_EQ(back.n_cells, 500);
  EXPECT_EQ(j.maps()[0].path, m.path);
}

TEST(Runner, ResultsOfAnotherConfigInTheJournalAreRefused) {
  const auto p = scratch("journal_guard.h5");
  { std::ofstream(p.string() + ".journal") << "garbage that is no journal"; }
  std::string out;
  EXPECT_EQ(run("--out " + p.string(), &out), 2);
  EXPECT_NE(out.find(".journal"), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(p));
}


TEST(Runner, EveryMalformedExperimentGetsItsClearErrorAndExitTwo) {
  int count = 0;
  fs::remove("/tmp/msnav-fixture-should-not-exist.h5");
  for (const auto& entry : fs::directory_iterator(test::source_path("tests/fixtures/experiments"))) {
    ++count;
    const std::string path = entry.path().string();
    std::string out;
    EXPECT_EQ(test::run_command(msnav() + " run " + path + " --quiet", &out), 2) << path << ": " << out;
    const std::string fragment = test::expected_fragment(entry.path());
    if (fragment.find(".yaml") == std::string::npos) {
      EXPECT_NE(out.find(path), std::string::npos) << out;
    }
    if (!fragment.empty()) {
      EXPECT_NE(out.find(fragment), std::string::npos) << "want '" << fragment << "': " << out;
    }
    EXPECT_EQ(std::count(out.begin(), out.end(), '\n'), 1) << out;
    EXPECT_FALSE(fs::exists("/tmp/msnav-fixture-should-not-exist.h5")) << path;
  }
  EXPECT_GE(count, 15);
  std::string out;
  EXPECT_EQ(test::run_command(msnav() + " run " + smoke() + " --set nonsense", &out), 2);
  EXPECT_NE(out.find("--set nonsense"), std::string::npos) << out;
  EXPECT_EQ(test::run_command(msnav() + " run " + smoke() + " --shard 2/2", &out), 2);
  EXPECT_NE(out.find("--shard"), std::string::npos) << out;
}

}  // namespace
}  // namespace msnav
