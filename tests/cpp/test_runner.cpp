// The experiment runner end to end, through the msnav binary: results independent
// of thread count, shards and interruption; merge's refusals; config errors.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <thread>

#include "experiment/hdf5.h"
#include "experiment/journal.h"
#include "experiment/results.h"
#include "model/agent.h"
#include "test_util.h"

namespace msnav {
namespace {

namespace fs = std::filesystem;
using test::expect_same_results;
using test::expect_same_rows;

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


// One uninterrupted 2-thread run by `runner`, into the scratch file `name`.
template <typename Run>
std::string made_once(const std::string& name, Run&& runner) {
  const auto p = scratch(name);
  std::string out;
  EXPECT_EQ(runner("--threads 2 --out " + p.string(), &out), 0) << out;
  return p.string();
}

// The smoke experiment's reference run, shared by the tests below.
const std::string& reference() {
  static const std::string path = made_once("reference.h5", run);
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

TEST(Runner, AFileNamesItsBuildAndShardsOfAnotherBuildAreNotMixed) {
  const ResultHeader ref = read_header(reference());
  EXPECT_EQ(ref.numerics, numerics_fingerprint());
  EXPECT_NE(ref.numerics.find("; arch " MSNAV_ARCH ";"), std::string::npos) << ref.numerics;
  EXPECT_NE(ref.command_line.find(" run "), std::string::npos) << ref.command_line;
  EXPECT_NE(ref.command_line.find("--threads 2"), std::string::npos) << ref.command_line;
  EXPECT_EQ(ref.threads, 2);

  const auto s0 = scratch("build_shard0.h5"), s1 = scratch("build_shard1.h5"), merged = scratch("build_merged.h5");
  std::string out;
  ASSERT_EQ(run("--threads 2 --shard 0/2 --out " + s0.string(), &out), 0) << out;
  ASSERT_EQ(run("--threads 2 --shard 1/2 --out " + s1.string(), &out), 0) << out;
  // Shard 1 as a build that recorded no numerics (or another build) wrote it.
  const hid_t f = H5Fopen(s1.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  ASSERT_GE(H5Adelete(f, "numerics"), 0);
  H5Fclose(f);
  EXPECT_EQ(test::run_command(msnav() + " merge " + merged.string() + " " + s0.string() + " " + s1.string(), &out), 2);
  EXPECT_NE(out.find(s1.string()), std::string::npos) << out;
  EXPECT_NE(out.find("numerics"), std::string::npos) << out;
  EXPECT_NE(out.find("another build"), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(merged));
  // Told to, merge mixes them, and the merged file says so.
  ASSERT_EQ(test::run_command(msnav() + " merge --any-build " + merged.string() + " " + s0.string() + " " + s1.string(), &out),
            0)
      << out;
  EXPECT_EQ(read_header(merged.string()).numerics.rfind("mixed builds: " + ref.numerics, 0), 0u);
  expect_same_rows(read_rows(reference(), true), read_rows(merged.string(), true));
  // A complete file of another build is never resumed into.
  EXPECT_EQ(run("--threads 2 --shard 1/2 --out " + s1.string(), &out), 0) << out;  // no numerics: an older file
  const hid_t g = H5Fopen(s0.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  ASSERT_GE(g, 0);
  ASSERT_GE(H5Adelete(g, "numerics"), 0);
  const hid_t space = H5Screate(H5S_SCALAR);
  const hid_t type = H5Tcopy(H5T_C_S1);
  H5Tset_size(type, H5T_VARIABLE);
  const hid_t attr = H5Acreate2(g, "numerics", type, space, H5P_DEFAULT, H5P_DEFAULT);
  const char* other = "clang 99; arch native";
  ASSERT_GE(H5Awrite(attr, type, &other), 0);
  H5Aclose(attr);
  H5Tclose(type);
  H5Sclose(space);
  H5Fclose(g);
  EXPECT_EQ(run("--threads 2 --shard 0/2 --out " + s0.string(), &out), 2);
  EXPECT_NE(out.find("another build (clang 99; arch native"), std::string::npos) << out;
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
    const std::string text = test::text_of(log);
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

// Rewrites a result file's /trials without one of its fields, as an older build wrote it.
void drop_trials_field(const std::string& path, const char* field) {
  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  const hid_t ds = H5Dopen2(f, "/trials", H5P_DEFAULT);
  const hid_t full = H5Dget_type(ds);
  const hid_t space = H5Dget_space(ds);
  const hssize_t n = H5Sget_simple_extent_npoints(space);
  std::vector<char> rows(static_cast<std::size_t>(n) * H5Tget_size(full));
  ASSERT_GE(H5Dread(ds, full, H5S_ALL, H5S_ALL, H5P_DEFAULT, rows.data()), 0);
  const hid_t less = H5Tcreate(H5T_COMPOUND, H5Tget_size(full));
  for (int i = 0; i < H5Tget_nmembers(full); ++i) {
    char* name = H5Tget_member_name(full, i);
    const hid_t mt = H5Tget_member_type(full, i);
    if (std::strcmp(name, field) != 0) H5Tinsert(less, name, H5Tget_member_offset(full, i), mt);
    H5Tclose(mt);
    H5free_memory(name);
  }
  H5Dclose(ds);
  ASSERT_GE(H5Ldelete(f, "/trials", H5P_DEFAULT), 0);
  const hid_t out = H5Dcreate2(f, "/trials", less, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  ASSERT_GE(H5Dwrite(out, full, H5S_ALL, H5S_ALL, H5P_DEFAULT, rows.data()), 0);
  H5Dclose(out);
  H5Tclose(less);
  H5Tclose(full);
  H5Sclose(space);
  H5Fclose(f);
}

// exploring_steps counts the steps whose dominant scale is -1; a run told to keep no
// trajectories computes the same rows (its own config hash) and writes the table only,
// shards and merge included.
TEST(Runner, WithoutTrajectoriesTheRowsAreTheSameAndNoPathIsStored) {
  const auto rows = read_rows(reference(), true);
  std::int64_t exploring = 0;
  for (const auto& r : rows) {
    const auto counted = std::count_if(r.dominant.begin(), r.dominant.end(), [](std::int8_t d) { return d < 0; });
    EXPECT_EQ(r.exploring_steps, counted);
    exploring += r.exploring_steps;
  }
  EXPECT_GT(exploring, 0);  // the sensing-only steps at least

  const auto s0 = scratch("bare_shard0.h5"), s1 = scratch("bare_shard1.h5"), merged = scratch("bare_merged.h5");
  std::string out;
  ASSERT_EQ(run("--set trajectories=false --threads 2 --shard 0/2 --out " + s0.string(), &out), 0) << out;
  ASSERT_EQ(run("--set trajectories=false --threads 1 --shard 1/2 --out " + s1.string(), &out), 0) << out;
  ASSERT_EQ(test::run_command(msnav() + " merge " + merged.string() + " " + s0.string() + " " + s1.string(), &out), 0) << out;
  const ResultHeader h = read_header(merged.string());
  EXPECT_FALSE(h.trajectories);
  EXPECT_TRUE(read_header(reference()).trajectories);
  EXPECT_NE(h.config_hash, read_header(reference()).config_hash);
  EXPECT_NE(h.config_yaml.find("trajectories: false"), std::string::npos);
  auto bare = read_rows(merged.string(), true);
  for (const auto& r : bare) EXPECT_TRUE(r.trajectory.empty() && r.dominant.empty());
  auto stripped = rows;
  for (auto& r : stripped) r.trajectory.clear(), r.dominant.clear();
  test::expect_same_rows(stripped, bare);
  {
    h5::File f = h5::File::open_read(merged.string());
    EXPECT_FALSE(h5::exists(f, "/smoke"));  // no trial groups
    EXPECT_TRUE(h5::exists(f, "/worlds"));
  }
  EXPECT_LT(fs::file_size(merged), fs::file_size(reference()));
  // Shards written before the column (their /trials without exploring_steps) are read
  // and merged, their rows' exploring_steps -1.
  for (const auto& shard : {s0, s1}) drop_trials_field(shard.string(), "exploring_steps");
  const auto old_merged = scratch("bare_old_merged.h5");
  ASSERT_EQ(test::run_command(msnav() + " merge " + old_merged.string() + " " + s0.string() + " " + s1.string(), &out), 0)
      << out;
  for (auto& r : stripped) r.exploring_steps = -1;
  test::expect_same_rows(stripped, read_rows(old_merged.string(), false));
  // A bad value names the key.
  EXPECT_EQ(run("--set trajectories=sometimes --out " + scratch("bad_trajectories.h5").string(), &out), 2);
  EXPECT_NE(out.find("trajectories"), std::string::npos) << out;
}

// With decisions kept, the paths are the reference's step for step (logging changes
// nothing), across shards, threads and merge; every drive of a path has its decision
// row, at the drive's first step, whose heading the path takes and which the rule of
// the action angle gives from the row's own Q values. A drive lasts decision_steps (10)
// steps at most: a bumper or the goal ends it sooner.
TEST(Runner, DecisionsAreLoggedWithoutChangingThePaths) {
  const auto s0 = scratch("dec_shard0.h5"), s1 = scratch("dec_shard1.h5"), merged = scratch("dec_merged.h5");
  std::string out;
  ASSERT_EQ(run("--set decisions=true --threads 2 --shard 0/2 --out " + s0.string(), &out), 0) << out;
  ASSERT_EQ(run("--set decisions=true --threads 1 --shard 1/2 --out " + s1.string(), &out), 0) << out;
  ASSERT_EQ(test::run_command(msnav() + " merge " + merged.string() + " " + s0.string() + " " + s1.string(), &out), 0) << out;
  EXPECT_NE(read_header(merged.string()).config_yaml.find(" decisions: true"), std::string::npos);
  EXPECT_EQ(read_header(reference()).config_yaml.find(" decisions:"), std::string::npos);  // off: not emitted
  const auto rows = read_rows(merged.string(), true);
  auto without = rows;
  for (auto& r : without) r.decisions.clear(), r.decision_width = 0;
  test::expect_same_rows(read_rows(reference(), true), without);
  int checked_headings = 0;
  for (const auto& r : rows) {
    SCOPED_TRACE(r.world + " " + r.strategy + " " + std::to_string(r.index));
    const int scales = r.strategy == "multiscale" ? 3 : 1;
    ASSERT_EQ(r.decision_width, model::kDecisionFixedColumns + 16 * scales);
    const std::size_t n = r.decisions.size() / r.decision_width;
    ASSERT_EQ(r.decisions.size(), n * r.decision_width);
    std::vector<std::size_t> logged;
    double last_step = -1;
    for (std::size_t d = 0; d < n; ++d) {
      const float* row = &r.decisions[d * r.decision_width];
      EXPECT_GE(row[0], last_step);  // in step order
      last_step = row[0];
      EXPECT_EQ(row[4], -1.0f);  // no cooldown in these runs: no scale left out
      if (row[1] != 0.0f) {
        EXPECT_TRUE(std::isnan(row[2]) == (row[1] == 1.0f));  // no valid scale: no heading
        continue;
      }
      const auto k = static_cast<std::size_t>(row[0]);
      logged.push_back(k);
      ASSERT_LT(k, r.dominant.size());
      EXPECT_EQ(r.dominant[k], static_cast<int>(row[3]));
      // The path turns in place to the decision's heading, then drives.
      EXPECT_NEAR(std::remainder(r.trajectory[3 * k + 2] - row[2], 2 * M_PI), 0.0, 0.05);
      if (scales == 1) {  // the action angle: atan2 of the Q-weighted basis headings
        double sx = 0, sy = 0;
        for (int h = 0; h < 8; ++h) {
          sx += row[model::kDecisionFixedColumns + h] * std::cos(h * M_PI / 4);
          sy += row[model::kDecisionFixedColumns + h] * std::sin(h * M_PI / 4);
        }
        EXPECT_NEAR(std::remainder(std::atan2(sy, sx) - row[2], 2 * M_PI), 0.0, 1e-4);
        // A valid scale's best heading has Q >= 0.1, so its preplay is not empty: the
        // predictions' sums (after the 8 Q columns) are recorded, not left at zero.
        const float* q = row + model::kDecisionFixedColumns;
        const auto best = std::max_element(q, q + 8) - q;
        EXPECT_GT(q[8 + best], 0.0f);
        for (int h = 0; h < 8; ++h) EXPECT_GE(q[8 + h], 0.0f);
        ++checked_headings;
      }
    }
    // Each led step belongs to the drive of the last decision logged before it, at most
    // 10 steps on, with that decision's dominant scale; each run of led steps begins
    // with a logged drive.
    std::size_t d = 0;
    for (std::size_t k = 0; k < r.dominant.size(); ++k) {
      while (d < logged.size() && logged[d] <= k) ++d;
      if (r.dominant[k] < 0) continue;
      ASSERT_GT(d, 0u) << "step " << k << " led before any decision";
      const std::size_t start = logged[d - 1];
      EXPECT_LT(k - start, 10u) << "step " << k;
      for (std::size_t j = start; j <= k; ++j) ASSERT_EQ(r.dominant[j], r.dominant[k]) << "step " << j;
    }
    EXPECT_GT(logged.size(), 0u);
  }
  EXPECT_GT(checked_headings, 20);
  // A foreign decisions table (one column): reading the rows names the file and the table.
  {
    const std::string where = "/smoke/default/seed_1/env1_open/medium/run_0/trial_0/decisions";
    const hid_t f = H5Fopen(s0.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    ASSERT_GE(f, 0);
    if (H5Lexists(f, where.c_str(), H5P_DEFAULT) <= 0) {
      H5Fclose(f);
      GTEST_SKIP() << "shard 0 holds no " << where;
    }
    ASSERT_GE(H5Ldelete(f, where.c_str(), H5P_DEFAULT), 0);
    const hsize_t n = 3;
    const float values[3] = {1, 2, 3};
    const hid_t space = H5Screate_simple(1, &n, nullptr);
    const hid_t ds = H5Dcreate2(f, where.c_str(), H5T_NATIVE_FLOAT, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    ASSERT_GE(H5Dwrite(ds, H5T_NATIVE_FLOAT, H5S_ALL, H5S_ALL, H5P_DEFAULT, values), 0);
    H5Dclose(ds);
    H5Sclose(space);
    H5Fclose(f);
  }
  try {
    read_rows(s0.string(), true);
    ADD_FAILURE() << "a one-column decisions table was read";
  } catch (const ConfigError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(s0.string()), std::string::npos) << what;
    EXPECT_NE(what.find("trial_0/decisions"), std::string::npos) << what;
  }
  // Decisions are kept with the path: without it, the key is an error that names it.
  const auto bad = scratch("bad_decisions.h5");
  EXPECT_EQ(run("--set decisions=true --set trajectories=false --out " + bad.string(), &out), 2);
  EXPECT_NE(out.find("decisions"), std::string::npos) << out;
}

// A journal row keeps exploring_steps (a resumed run's rows equal an uninterrupted one's).
TEST(Journal, RowsKeepTheirExploringSteps) {
  const auto path = scratch("rows.h5.journal");
  TrialRow r;
  r.experiment = "e";
  r.variant = "default";
  r.world = "w";
  r.strategy = "large";
  r.steps = 120;
  r.exploring_steps = 37;
  r.trajectory = {1.0f, 2.0f, 3.0f};
  r.dominant = {-1};
  r.decision_width = 20;
  r.decisions.assign(40, 0.5f);
  r.decisions[2] = std::numeric_limits<float>::quiet_NaN();
  {
    Journal j(path.string(), "hash", 0, 1);
    j.append(r);
  }
  Journal j(path.string(), "hash", 0, 1);
  ASSERT_EQ(j.rows().size(), 1u);
  EXPECT_EQ(j.rows()[0].exploring_steps, 37);
  EXPECT_EQ(j.rows()[0].steps, 120);
  EXPECT_TRUE(j.rows()[0].trajectory == r.trajectory);
  test::expect_same_rows({r}, j.rows());  // the decisions too, NaN included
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


// ---------------------------------------------------------------- variants and seeds

std::string variants_file() { return test::source_path("tests/fixtures/variants/smoke_variants.yaml"); }

int run_variants(const std::string& args, std::string* output = nullptr) {
  return test::run_command(msnav() + " run " + variants_file() + " --quiet " + args, output);
}

std::vector<TrialRow> rows_of(const std::vector<TrialRow>& rows, const std::string& variant, std::uint64_t seed) {
  std::vector<TrialRow> out;
  for (const auto& r : rows)
    if (r.variant == variant && r.root_seed == seed) out.push_back(r);
  return out;
}

const std::string& variants_reference() {
  static const std::string path = made_once("variants.h5", run_variants);
  return path;
}

TEST(Variants, EveryVariantAndSeedRunsTheSameTasksWithTheSameSeeds) {
  const auto rows = read_rows(variants_reference(), true);
  ASSERT_EQ(rows.size(), 32u);  // 4 variants x 2 root seeds x 2 strategies x 2 trials
  const auto h = read_header(variants_reference());
  EXPECT_EQ(h.variant_names, (std::vector<std::string>{"base", "same", "safer", "gated"}));
  EXPECT_EQ(h.root_seeds, (std::vector<std::uint64_t>{1, 2}));
  ASSERT_EQ(h.variants.size(), 4u);
  EXPECT_EQ(h.variants[0].overrides, "{}");
  EXPECT_NE(h.variants[2].overrides.find("params.d_safe: 0.8"), std::string::npos) << h.variants[2].overrides;
  EXPECT_NE(h.variants[0].config_hash, h.variants[2].config_hash);
  for (const char* v : {"same", "safer", "gated"}) {
    for (std::uint64_t seed : {1, 2}) {
      const auto a = rows_of(rows, "base", seed), b = rows_of(rows, v, seed);
      ASSERT_EQ(a.size(), b.size());
      for (std::size_t i = 0; i < a.size(); ++i) EXPECT_EQ(a[i].seed, b[i].seed) << v << " " << i;
    }
  }
  // A variant equal to the base gives its rows bit for bit; a root seed changes them.
  expect_same_rows(rows_of(rows, "base", 1), rows_of(rows, "same", 1));
  EXPECT_NE(rows_of(rows, "base", 1)[0].seed, rows_of(rows, "base", 2)[0].seed);
  // Root seed 1 of the base is the plain experiment: variants do not change a run.
  std::string out;
  const auto plain = scratch("variants_plain.h5");
  ASSERT_EQ(run("--set 'worlds=[../worlds/env1_open.yaml]' --threads 2 --out " + plain.string(), &out), 0) << out;
  expect_same_rows(rows_of(rows, "base", 1), read_rows(plain.string(), true));
}

TEST(Variants, AVariantActingAfterMappingSharesTheMappingAndItsMaps) {
  const auto rows = read_rows(variants_reference(), true);
  // Sharing the base's mapping gives what a run of that variant alone gives.
  std::string out;
  const auto alone = scratch("variants_safer_alone.h5");
  ASSERT_EQ(run("--set 'worlds=[../worlds/env1_open.yaml]' --set params.d_safe=0.8 --out " + alone.string(), &out), 0)
      << out;
  expect_same_rows(rows_of(rows, "safer", 1), read_rows(alone.string(), true));
  // Its map sets are links to the base's; the gated variant (which maps afresh) has its own.
  h5::File f = h5::File::open_read(variants_reference());
  for (const char* seed : {"seed_1", "seed_2"}) {
    const std::string base = std::string("/maps/base/") + seed + "/env1_open/mapping";
    EXPECT_TRUE(h5::exists(f, base + "/x"));
    EXPECT_EQ(h5::soft_link_target(f, std::string("/maps/safer/") + seed + "/env1_open/mapping"), base);
    EXPECT_EQ(h5::soft_link_target(f, std::string("/maps/same/") + seed + "/env1_open/mapping"), base);
    EXPECT_EQ(h5::soft_link_target(f, std::string("/maps/gated/") + seed + "/env1_open/mapping"), "");
    EXPECT_TRUE(h5::exists(f, std::string("/maps/gated/") + seed + "/env1_open/mapping/x"));
  }
}

TEST(Variants, ThreeShardsMergedEqualTheUnshardedRun) {
  std::vector<fs::path> shards;
  std::string out, names;
  for (int k = 0; k < 3; ++k) {
    shards.push_back(scratch("variants_shard" + std::to_string(k) + ".h5"));
    ASSERT_EQ(run_variants("--threads 1 --shard " + std::to_string(k) + "/3 --out " + shards.back().string(), &out), 0)
        << out;
    names += " " + shards.back().string();
  }
  const auto merged = scratch("variants_merged.h5");
  ASSERT_EQ(test::run_command(msnav() + " merge " + merged.string() + names, &out), 0) << out;
  expect_same_rows(read_rows(variants_reference(), true), read_rows(merged.string(), true));
  h5::File f = h5::File::open_read(merged.string());
  EXPECT_EQ(h5::soft_link_target(f, "/maps/safer/seed_2/env1_open/mapping"), "/maps/base/seed_2/env1_open/mapping");
  EXPECT_TRUE(h5::exists(f, "/maps/base/seed_2/env1_open/mapping/x"));
}

TEST(Variants, SetRootSeedsReplacesTheFilesSeed) {
  std::string out;
  ASSERT_EQ(test::run_command(msnav() + " config " + smoke() + " --set 'root_seeds=[1, 2]'", &out), 0) << out;
  EXPECT_NE(out.find("root_seeds: [1, 2]"), std::string::npos) << out;
  ASSERT_EQ(test::run_command(msnav() + " config " + variants_file() + " --set seed=7", &out), 0) << out;
  EXPECT_NE(out.find("root_seeds: [7]"), std::string::npos) << out;
}

TEST(Protocols, ReplacedTimeOutsKeepTheCountedFirstAttempt) {
  // Every trial times out within 0.5 simulated minutes; replace_timeouts runs two more
  // attempts of each, and attempt 0 is the counted run's trial bit for bit.
  const std::string limit = " --set 'worlds=[../worlds/env1_open.yaml]' --set time_limit_minutes=0.5 --set maps.enabled=false";
  const auto counted = scratch("counted.h5"), replaced = scratch("replaced.h5");
  std::string out;
  ASSERT_EQ(run(limit + " --out " + counted.string(), &out), 0) << out;
  ASSERT_EQ(run(limit + " --set params.trial_protocol=replace_timeouts --set params.replacement_cap=2 --out " +
                    replaced.string(), &out), 0) << out;
  const auto c = read_rows(counted.string(), true), r = read_rows(replaced.string(), true);
  ASSERT_EQ(c.size(), 4u);
  ASSERT_EQ(r.size(), 12u);  // 4 trials x 3 attempts
  std::vector<TrialRow> first;
  for (std::size_t i = 0; i < r.size(); ++i) {
    EXPECT_TRUE(r[i].timed_out);
    EXPECT_EQ(r[i].attempt, static_cast<int>(i % 3));
    EXPECT_EQ(r[i].replaced, r[i].attempt < 2);  // the last attempt stands, at the limit
    if (r[i].attempt == 0) first.push_back(r[i]);
    if (r[i].attempt > 0) {
      EXPECT_NE(r[i].seed, r[i - r[i].attempt].seed);
    }
  }
  expect_same_rows(c, first);
}

TEST(Protocols, PolicyLearningReplacesTimedOutEpisodesAndCanFreezeExploitation) {
  const std::string base = msnav() + " run " + test::source_path("experiments/smoke_policy.yaml") +
                           " --quiet --set runs=1 --set episodes=6 --set 'strategies=[large]' --set time_limit_minutes=0.2";
  const auto replaced = scratch("policy_replaced.h5"), frozen = scratch("policy_frozen.h5");
  std::string out;
  ASSERT_EQ(test::run_command(base + " --set params.trial_protocol=replace_timeouts --set params.replacement_cap=1"
                                     " --set params.timeout_learning=discarded --out " + replaced.string(), &out), 0)
      << out;
  int replaced_rows = 0, final_rows = 0;
  for (const auto& r : read_rows(replaced.string(), false)) {
    if (r.index == 0) continue;  // episode 0 explores to the goal
    EXPECT_TRUE(r.timed_out);    // 12 simulated seconds are too few to reach it
    (r.replaced ? replaced_rows : final_rows)++;
    EXPECT_EQ(r.replaced, r.attempt == 0);
  }
  EXPECT_EQ(replaced_rows, 5);
  EXPECT_EQ(final_rows, 5);
  // The maps after episode 0 and after episode 5 of a run.
  const std::string run = "/maps/default/seed_3/env1_open/large/run_0/";
  auto maps = [&](const fs::path& file, const std::string& what) {
    h5::File f = h5::File::open_read(file.string());
    return std::make_pair(h5::read_floats(f, run + "episode_0/large/" + what), h5::read_floats(f, run + "episode_5/large/" + what));
  };
  // Every exploiting episode timed out and its learning was discarded: the network after
  // episode 5 is the one episode 0 left.
  auto [r0, r5] = maps(replaced, "place_rates");
  EXPECT_EQ(r0, r5);
  auto [w0, w5] = maps(replaced, "reward");
  EXPECT_EQ(w0, w5);
  // Kept (the default), Oja learning while exploiting moves the place fields; without
  // it (exploit_oja false) the fields after episode 5 are those of episode 0.
  const auto kept = scratch("policy_kept.h5");
  ASSERT_EQ(test::run_command(base + " --out " + kept.string(), &out), 0) << out;
  auto [k0, k5] = maps(kept, "place_rates");
  EXPECT_NE(k0, k5);
  ASSERT_EQ(test::run_command(base + " --set params.exploit_oja=false --out " + frozen.string(), &out), 0) << out;
  auto [f0, f5] = maps(frozen, "place_rates");
  EXPECT_EQ(f0, f5);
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
