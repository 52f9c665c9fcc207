// Saved networks (msnav map, msnav run --networks) end to end, through the msnav
// binary: a run on saved networks gives what a run that maps gives, bit for bit;
// networks of another config, seed or world, and files that are not networks, are
// refused with exit 2; a network file appears only complete.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <thread>

#include "experiment/hdf5.h"
#include "experiment/results.h"
#include "test_util.h"

namespace msnav {
namespace {

namespace fs = std::filesystem;
using test::expect_same_rows;

// The smoke experiment shrunk as the runner tests shrink it.
const std::string kShrink =
    " --set mapping.oja_hours=0.05 --set mapping.adjacency_hours=0.05 --set time_limit_minutes=4 --set maps.resolution=1.0";

std::string smoke() { return test::source_path("experiments/smoke.yaml"); }
std::string msnav() { return MSNAV_BIN; }

fs::path dir() {
  const fs::path d = fs::temp_directory_path() / ("msnav-networks-test-" + std::to_string(getpid()));
  fs::create_directories(d);
  return d;
}

fs::path scratch(const std::string& name) {
  const fs::path p = dir() / name;
  fs::remove(p);
  fs::remove(p.string() + ".journal");
  return p;
}

int run(const std::string& args, std::string* output = nullptr) {
  return test::run_command(msnav() + " run " + smoke() + kShrink + " --quiet " + args, output);
}
int map(const std::string& args, std::string* output = nullptr) {
  return test::run_command(msnav() + " map " + smoke() + kShrink + " --quiet " + args, output);
}

// Made once per test process, when first needed (ctest runs each test alone): the run
// that maps, the networks of both worlds in one file, and map shard k of 2 (one world).
template <typename Make>
std::string made_once(const std::string& name, Make&& make) {
  const std::string p = scratch(name).string();
  std::string out;
  EXPECT_EQ(make(p, &out), 0) << out;
  return p;
}
const std::string& reference() {
  static const std::string p = made_once("reference.h5", [](const std::string& p, std::string* out) {
    return run("--threads 2 --out " + p, out);
  });
  return p;
}
const std::string& networks() {
  static const std::string p = made_once("networks.h5", [](const std::string& p, std::string* out) {
    return map("--threads 2 --out " + p, out);
  });
  return p;
}
const std::string& map_shard(int k) {
  static std::string p[2];
  if (p[k].empty())
    p[k] = made_once("networks_" + std::to_string(k) + ".h5", [k](const std::string& p, std::string* out) {
      return map("--threads 1 --shard " + std::to_string(k) + "/2 --out " + p, out);
    });
  return p[k];
}

// The scratch folder goes when the process ends (network files are tens of MB).
struct RemoveScratch : ::testing::Environment {
  void TearDown() override { fs::remove_all(dir()); }
};
const auto* const remove_scratch = ::testing::AddGlobalTestEnvironment(new RemoveScratch);

// Rows, trajectories and every map drawn from the networks, bit for bit.
void expect_same_results_and_maps(const std::string& a, const std::string& b) {
  test::expect_same_results(a, b);
  h5::File fa = h5::File::open_read(a), fb = h5::File::open_read(b);
  int maps = 0;
  for (const auto& path : h5::dataset_paths(fa)) {
    if (path.rfind("/maps/", 0) != 0) continue;
    ++maps;
    ASSERT_TRUE(h5::exists(fb, path)) << path;
    // Bit for bit (NaN marks grid points inside obstacles, and NaN != NaN).
    const std::vector<float> va = h5::read_floats(fa, path), vb = h5::read_floats(fb, path);
    EXPECT_TRUE(va.size() == vb.size() && std::memcmp(va.data(), vb.data(), va.size() * sizeof(float)) == 0) << path;
  }
  EXPECT_GT(maps, 0);
}

TEST(Networks, ARunOnSavedNetworksEqualsARunThatMaps) {
  const auto p = scratch("on_networks.h5");
  std::string out;
  ASSERT_EQ(run("--threads 2 --networks " + networks() + " --out " + p.string(), &out), 0) << out;
  expect_same_results_and_maps(reference(), p.string());
}

TEST(Networks, MapShardsServeShardedRunsWhoseMergeEqualsTheRunThatMaps) {
  std::string out;
  ASSERT_EQ(test::run_command(msnav() + " map " + smoke() + " --count", &out), 0) << out;
  EXPECT_EQ(out, "2\n");  // two worlds, one root seed, one mapping configuration
  const auto s0 = scratch("run_shard0.h5"), s1 = scratch("run_shard1.h5"), merged = scratch("run_merged.h5");
  const std::string both = " --networks " + map_shard(0) + " --networks " + map_shard(1);
  ASSERT_EQ(run("--threads 1 --shard 0/2" + both + " --out " + s0.string(), &out), 0) << out;
  // A shard needs only its own world's network.
  ASSERT_EQ(run("--threads 1 --shard 1/2 --networks " + map_shard(1) + " --out " + s1.string(), &out), 0) << out;
  ASSERT_EQ(test::run_command(msnav() + " merge " + merged.string() + " " + s0.string() + " " + s1.string(), &out), 0)
      << out;
  expect_same_results_and_maps(reference(), merged.string());
}

TEST(Networks, TheFileHoldsEveryScaleOfEveryMappingWithItsKeyAndSeeds) {
  h5::File f = h5::File::open_read(networks());
  EXPECT_EQ(h5::read_string_attr(f, "/", "file_type"), "msnav-networks");
  EXPECT_EQ(h5::read_int_attr(f, "/", "network_count"), 2);
  EXPECT_EQ(h5::read_string_attr(f, "/", "config_hash"), read_header(reference()).config_hash);
  for (const char* world : {"env1_open", "env3_two_obstacles"}) {
    const std::string g = std::string("/networks/default/seed_1/") + world;
    ASSERT_TRUE(h5::exists(f, g)) << g;
    EXPECT_EQ(h5::read_string_attr(f, g, "world"), world);
    EXPECT_EQ(h5::read_uint64_list_attr(f, g, "root_seed"), std::vector<std::uint64_t>{1});
    EXPECT_EQ(h5::read_string_attr(f, g, "mapping_key").size(), 16u);
    EXPECT_EQ(h5::read_string_attr(f, g, "network_key").size(), 16u);
    for (const char* scale : {"small", "medium", "large"}) {
      const std::string s = g + "/scales/" + scale;
      const auto w = h5::dims(f, s + "/w_pb");
      ASSERT_EQ(w.size(), 2u) << s;
      EXPECT_EQ(h5::dims(f, s + "/adjacency_a"), (std::vector<hsize_t>{w[0], w[0]}));
      EXPECT_EQ(h5::dims(f, s + "/reward"), (std::vector<hsize_t>{w[0]}));
      EXPECT_EQ(h5::dims(f, s + "/activity/v"), (std::vector<hsize_t>{w[0]}));
    }
    EXPECT_EQ(h5::read_int_attr(f, g + "/discovery", "reached_goal"), 1);
  }
  // One mapping key for the experiment, one network key per world.
  EXPECT_EQ(h5::read_string_attr(f, "/networks/default/seed_1/env1_open", "mapping_key"),
            h5::read_string_attr(f, "/networks/default/seed_1/env3_two_obstacles", "mapping_key"));
  EXPECT_NE(h5::read_string_attr(f, "/networks/default/seed_1/env1_open", "network_key"),
            h5::read_string_attr(f, "/networks/default/seed_1/env3_two_obstacles", "network_key"));
}

TEST(Networks, NetworksServeRunsWithOtherMapSettingsOrSomeOfTheWorlds) {
  // The map settings are no part of a network: maps off, the same trials.
  const auto p = scratch("no_maps.h5");
  std::string out;
  ASSERT_EQ(run("--set maps.enabled=false --networks " + networks() + " --out " + p.string(), &out), 0) << out;
  expect_same_rows(read_rows(reference(), true), read_rows(p.string(), true));
  h5::File f = h5::File::open_read(p.string());
  EXPECT_FALSE(h5::exists(f, "/maps/default"));

  // Nor are the other worlds: the smoke experiment with its second world alone (the
  // same name, the world given by another path) runs on the two-world file and gives
  // the reference's rows of that world.
  const auto one = scratch("one_world.yaml");
  std::string text = test::text_of(smoke());
  const std::string worlds = "worlds: [../worlds/env1_open.yaml, ../worlds/env3_two_obstacles.yaml]";
  ASSERT_NE(text.find(worlds), std::string::npos) << text;
  text.replace(text.find(worlds), worlds.size(), "worlds: [" + test::source_path("worlds/env3_two_obstacles.yaml") + "]");
  std::ofstream(one) << text;
  const auto q = scratch("one_world.h5");
  ASSERT_EQ(test::run_command(msnav() + " run " + one.string() + kShrink + " --quiet --networks " + networks() +
                                  " --out " + q.string(),
                              &out),
            0)
      << out;
  std::vector<TrialRow> env3;
  for (const auto& r : read_rows(reference(), true))
    if (r.world == "env3_two_obstacles") env3.push_back(r);
  ASSERT_FALSE(env3.empty());
  expect_same_rows(env3, read_rows(q.string(), true));
}

TEST(Networks, NetworksOfAnotherConfigSeedOrWorldAreRefused) {
  const auto p = scratch("refused.h5");
  std::string out;
  // Another mapping configuration: the mapping key differs.
  EXPECT_EQ(run("--set mapping.oja_hours=0.04 --networks " + networks() + " --out " + p.string(), &out), 2);
  EXPECT_NE(out.find(networks()), std::string::npos) << out;
  EXPECT_NE(out.find("mapped with another configuration"), std::string::npos) << out;
  // Another world file under the same name: the network key holds its contents.
  const auto moved = scratch("env3_two_obstacles.yaml");
  std::ofstream(moved) << test::text_of(test::source_path("worlds/env3_two_obstacles.yaml")) << "# edited\n";
  const auto other = scratch("other_world.yaml");
  {
    std::string text = test::text_of(smoke());
    const std::string from = "../worlds/env3_two_obstacles.yaml";
    text.replace(text.find(from), from.size(), moved.string());
    text.replace(text.find("../worlds/env1_open.yaml"), std::string("../worlds/env1_open.yaml").size(),
                 test::source_path("worlds/env1_open.yaml"));
    std::ofstream(other) << text;
  }
  EXPECT_EQ(test::run_command(msnav() + " run " + other.string() + kShrink + " --quiet --networks " + networks() +
                                  " --out " + p.string(),
                              &out),
            2);
  EXPECT_NE(out.find("its network of world env3_two_obstacles, root seed 1 was mapped with another configuration"),
            std::string::npos)
      << out;
  // Another root seed.
  EXPECT_EQ(run("--set seed=99 --networks " + networks() + " --out " + p.string(), &out), 2);
  EXPECT_NE(out.find("no network of world env1_open, root seed 99"), std::string::npos) << out;
  // A world the files lack.
  EXPECT_EQ(run("--networks " + map_shard(0) + " --out " + p.string(), &out), 2);
  EXPECT_NE(out.find("no network of world env3_two_obstacles"), std::string::npos) << out;
  // A network given twice.
  EXPECT_EQ(run("--networks " + networks() + " --networks " + map_shard(1) + " --out " + p.string(), &out), 2);
  EXPECT_NE(out.find("give each network once"), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(p));
}

TEST(Networks, FewerTrialsOnSavedNetworksGiveTheSameFirstTrials) {
  // The trial count is no part of the mapping: a run of one trial a strategy uses the
  // networks and gives the reference's trial 0 rows, whose seeds do not depend on it.
  const auto p = scratch("one_trial.h5");
  std::string out;
  ASSERT_EQ(run("--set trials=1 --networks " + networks() + " --out " + p.string(), &out), 0) << out;
  std::vector<TrialRow> first;
  for (const auto& r : read_rows(reference(), true))
    if (r.index == 0) first.push_back(r);
  expect_same_rows(first, read_rows(p.string(), true));
}

TEST(Networks, CorruptOrForeignFilesAreRefused) {
  const auto p = scratch("refused.h5");
  std::string out;
  const auto text = scratch("text.h5");
  { std::ofstream(text) << "not an HDF5 file\n"; }
  EXPECT_EQ(run("--networks " + text.string() + " --out " + p.string(), &out), 2);
  EXPECT_NE(out.find(text.string() + ": not a readable msnav network file"), std::string::npos) << out;
  EXPECT_EQ(run("--networks " + reference() + " --out " + p.string(), &out), 2);
  EXPECT_NE(out.find("not an msnav network file"), std::string::npos) << out;
  const auto cut = scratch("cut.h5");
  fs::copy_file(networks(), cut);
  fs::resize_file(cut, fs::file_size(cut) / 2);
  EXPECT_EQ(run("--networks " + cut.string() + " --out " + p.string(), &out), 2);
  EXPECT_NE(out.find(cut.string()), std::string::npos) << out;
  EXPECT_EQ(run("--networks " + scratch("absent.h5").string() + " --out " + p.string(), &out), 2);
  EXPECT_FALSE(fs::exists(p));

  // msnav map never overwrites what is not its own file, and leaves its own complete one be.
  EXPECT_EQ(map("--out " + reference(), &out), 2);
  EXPECT_NE(out.find("refusing to overwrite"), std::string::npos) << out;
  const auto before = fs::last_write_time(networks());
  EXPECT_EQ(test::run_command(msnav() + " map " + smoke() + kShrink + " --out " + networks(), &out), 0) << out;
  EXPECT_NE(out.find("already complete"), std::string::npos) << out;
  EXPECT_EQ(before, fs::last_write_time(networks()));
}

TEST(Networks, PolicyLearningHasNoMappingToSave) {
  std::string out;
  const std::string policy = test::source_path("experiments/smoke_policy.yaml");
  EXPECT_EQ(test::run_command(msnav() + " map " + policy + " --out " + scratch("policy.h5").string(), &out), 2);
  EXPECT_NE(out.find("policy-learning experiment: it has no mapping phase"), std::string::npos) << out;
  EXPECT_EQ(test::run_command(msnav() + " run " + policy + " --networks " + networks() + " --out " +
                                  scratch("policy.h5").string(), &out),
            2);
  EXPECT_NE(out.find("no mapping phase"), std::string::npos) << out;
}

TEST(Networks, ANetworkFileAppearsOnlyComplete) {
  // Interrupted while mapping: neither the file nor a temporary is left.
  const auto p = scratch("interrupted.h5");
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    execl(msnav().c_str(), "msnav", "map", smoke().c_str(), "--quiet", "--threads", "1", "--out", p.c_str(),
          static_cast<char*>(nullptr));
    _exit(127);
  }
  std::this_thread::sleep_for(std::chrono::seconds(1));  // (the smoke mapping takes far longer)
  kill(pid, SIGINT);
  int status = 0;
  waitpid(pid, &status, 0);
  EXPECT_FALSE(fs::exists(p));
  for (const auto& entry : fs::directory_iterator(dir()))
    EXPECT_EQ(entry.path().filename().string().find("interrupted.h5"), std::string::npos) << entry.path();
  // A finished one leaves no temporary beside it.
  networks();
  for (const auto& entry : fs::directory_iterator(dir()))
    EXPECT_EQ(entry.path().filename().string().find(".tmp-"), std::string::npos) << entry.path();
}

}  // namespace
}  // namespace msnav
