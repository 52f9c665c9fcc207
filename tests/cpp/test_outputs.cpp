// The output half of the hardening (docs/reliability.md): a full disk, files that are
// not ours, two writers, durability, damaged shards and temporaries left by a kill.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/mount.h>
#include <sys/statvfs.h>
#include <sys/wait.h>
#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <thread>

#include "experiment/hdf5.h"
#include "experiment/output_file.h"
#include "experiment/results.h"
#include "test_util.h"

namespace msnav {
namespace {

namespace fs = std::filesystem;
using test::text_of;

const std::string kShrink =
    " --set mapping.oja_hours=0.05 --set mapping.adjacency_hours=0.05 --set time_limit_minutes=4 --set maps.resolution=1.0";

std::string smoke() { return test::source_path("experiments/smoke.yaml"); }
std::string msnav() { return MSNAV_BIN; }
std::string run_args(const std::string& out) { return " run " + smoke() + kShrink + " --quiet --threads 2 --out " + out; }

fs::path scratch_dir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("msnav-outputs-" + std::to_string(getpid())) / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

// The names in `dir` holding ".tmp-" (a temporary left behind).
std::vector<std::string> temporaries_in(const fs::path& dir) {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().filename().string().find(".tmp-") != std::string::npos) out.push_back(e.path().string());
  return out;
}

// The uninterrupted run, and its two shards, made once per test process.
const fs::path& reference_dir() {
  static const fs::path dir = [] {
    const fs::path d = scratch_dir("reference");
    std::string out;
    EXPECT_EQ(test::run_command(msnav() + run_args((d / "ref.h5").string()), &out), 0) << out;
    EXPECT_EQ(test::run_command(msnav() + run_args((d / "s0.h5").string()) + " --shard 0/2", &out), 0) << out;
    EXPECT_EQ(test::run_command(msnav() + run_args((d / "s1.h5").string()) + " --shard 1/2", &out), 0) << out;
    return d;
  }();
  return dir;
}
std::string reference() { return (reference_dir() / "ref.h5").string(); }
std::string shard(int k) { return (reference_dir() / ("s" + std::to_string(k) + ".h5")).string(); }

// A tmpfs at `dir` (unmounted by the destructor); skipped where mounting is refused.
struct Tmpfs {
  explicit Tmpfs(const fs::path& d) : dir(d) {}
  bool mount(const std::string& options) {
    mounted = ::mount("tmpfs", dir.c_str(), "tmpfs", 0, options.c_str()) == 0;
    return mounted;
  }
  bool remount(const std::string& options) {
    return ::mount("tmpfs", dir.c_str(), "tmpfs", MS_REMOUNT, options.c_str()) == 0;
  }
  std::uint64_t used_bytes() const {
    struct statvfs s {};
    statvfs(dir.c_str(), &s);
    return static_cast<std::uint64_t>(s.f_blocks - s.f_bfree) * s.f_frsize;
  }
  ~Tmpfs() {
    if (mounted) ::umount2(dir.c_str(), MNT_DETACH);
  }
  fs::path dir;
  bool mounted = false;
};

// The syscalls of `command` that sync, rename and unlink, one a line, with paths (strace -y).
std::string traced(const std::string& command, const fs::path& log, std::string* output) {
  test::run_command("strace -f -y -qq -e trace=fsync,fdatasync,rename,renameat,renameat2,unlink,unlinkat -o " +
                        log.string() + " " + command,
                    output);
  return text_of(log);
}

TEST(Outputs, AFullDiskFailsCleanlyKeepsTheJournalAndTheRerunCompletes) {
  const std::string ref = reference();
  const fs::path dir = scratch_dir("full_disk");
  Tmpfs disk(dir);
  // Room for the journal alone: the lock file, the journal and the private directory
  // take the three inodes beside the root, so the temporary file cannot be created.
  if (!disk.mount("size=16m,nr_inodes=4")) GTEST_SKIP() << "cannot mount a tmpfs here (needs root): " << std::strerror(errno);
  const std::string out = (dir / "out.h5").string();
  std::string text;
  EXPECT_EQ(test::run_command(msnav() + run_args(out), &text), 1) << text;
  EXPECT_NE(text.find(out + ": no space left on device"), std::string::npos) << text;
  EXPECT_NE(text.find("every task is recorded in " + out + ".journal"), std::string::npos) << text;
  EXPECT_EQ(text.find("Segmentation"), std::string::npos) << text;
  EXPECT_FALSE(fs::exists(out));
  EXPECT_TRUE(temporaries_in(dir).empty());
  EXPECT_FALSE(fs::exists(lock_path(out)));
  ASSERT_TRUE(fs::exists(out + ".journal"));

  // Room for half of the result: the write fails in the middle of the file.
  ASSERT_TRUE(disk.remount("size=" + std::to_string(disk.used_bytes() + fs::file_size(ref) / 2) + ",nr_inodes=100"));
  EXPECT_EQ(test::run_command(msnav() + run_args(out), &text), 1) << text;
  EXPECT_NE(text.find(out + ": no space left on device"), std::string::npos) << text;
  EXPECT_NE(text.find("cannot write the file"), std::string::npos) << "the failure was meant to be in the writing: " << text;
  EXPECT_FALSE(fs::exists(out));
  EXPECT_TRUE(temporaries_in(dir).empty());
  ASSERT_TRUE(fs::exists(out + ".journal"));

  // Space freed: the same command writes the result from the journal, synced before the
  // rename, the directory synced after it, and only then the journal deleted.
  ASSERT_TRUE(disk.remount("size=64m"));
  if (!fs::exists("/usr/bin/strace")) {
    ASSERT_EQ(test::run_command(msnav() + run_args(out), &text), 0) << text;
    test::expect_same_results(ref, out);
    GTEST_SKIP() << "no strace here: the order of fsync, rename and the journal's deletion is not checked";
  }
  const std::string trace = traced(msnav() + run_args(out), dir.parent_path() / "full_disk.strace", &text);
  ASSERT_TRUE(fs::exists(out)) << text;
  test::expect_same_results(ref, out);
  EXPECT_FALSE(fs::exists(out + ".journal"));
  EXPECT_TRUE(temporaries_in(dir).empty());
  const auto file_sync = trace.find("/out.h5>)");   // fsync of the temporary, by its fd's path
  const auto rename = trace.find("rename");
  const auto dir_sync = trace.find("fsync", rename);
  const auto journal_gone = trace.find("out.h5.journal\"", rename);
  ASSERT_NE(rename, std::string::npos) << trace;
  EXPECT_NE(trace.rfind("fsync", rename), std::string::npos) << trace;
  EXPECT_LT(file_sync, rename) << trace;
  EXPECT_NE(dir_sync, std::string::npos) << trace;
  EXPECT_LT(dir_sync, journal_gone) << trace;
}

TEST(Outputs, AFullDiskDuringAMergeFailsCleanlyAndTheMergeCanBeRepeated) {
  const std::string ref = reference();
  const fs::path dir = scratch_dir("full_disk_merge");
  Tmpfs disk(dir);
  if (!disk.mount("size=" + std::to_string(fs::file_size(ref) / 2))) GTEST_SKIP() << "cannot mount a tmpfs here (needs root)";
  const std::string out = (dir / "merged.h5").string();
  const std::string merge = msnav() + " merge " + out + " " + shard(0) + " " + shard(1);
  std::string text;
  EXPECT_EQ(test::run_command(merge, &text), 1) << text;
  EXPECT_NE(text.find(out + ": no space left on device"), std::string::npos) << text;
  EXPECT_NE(text.find("nothing was written to " + out), std::string::npos) << text;
  EXPECT_FALSE(fs::exists(out));
  EXPECT_TRUE(temporaries_in(dir).empty());
  EXPECT_FALSE(fs::exists(lock_path(out)));
  ASSERT_TRUE(disk.remount("size=64m"));
  ASSERT_EQ(test::run_command(merge, &text), 0) << text;
  test::expect_same_results(ref, out);
}

TEST(Outputs, LinksAtTheJournalOrLockAreRefusedAndMergeRefusesAnOutputInTheWay) {
  const fs::path dir = scratch_dir("links");
  const fs::path victim = dir / "victim.txt";
  { std::ofstream(victim) << "precious\n"; }
  std::string text;
  for (const std::string suffix : {".journal", ".lock"}) {
    const std::string out = (dir / ("out" + suffix + ".h5")).string();
    fs::create_symlink(victim, out + suffix);
    EXPECT_EQ(test::run_command(msnav() + run_args(out), &text), 2) << text;
    EXPECT_NE(text.find(out + suffix + ": is a symbolic link"), std::string::npos) << text;
    EXPECT_EQ(text_of(victim), "precious\n");
    EXPECT_FALSE(fs::exists(out));
  }

  // merge OUT: the rules and messages of run --out.
  const std::string foreign = (dir / "foreign.h5").string();
  { std::ofstream(foreign) << "not an HDF5 file\n"; }
  EXPECT_EQ(test::run_command(msnav() + " merge " + foreign + " " + shard(0) + " " + shard(1), &text), 2) << text;
  EXPECT_NE(text.find(foreign + ": exists and is not a readable msnav result"), std::string::npos) << text;
  EXPECT_NE(text.find("refusing to overwrite"), std::string::npos) << text;
  EXPECT_EQ(text_of(foreign), "not an HDF5 file\n");
  const std::string a_shard = (dir / "a_shard.h5").string();
  fs::copy_file(shard(0), a_shard);
  EXPECT_EQ(test::run_command(msnav() + " merge " + a_shard + " " + shard(0) + " " + shard(1), &text), 2) << text;
  EXPECT_NE(text.find(a_shard + ": shard_index: holds shard 0/2 of this experiment, not 0/1"), std::string::npos) << text;
  // A complete merged file is left alone, as run leaves a complete result.
  const std::string merged = (dir / "merged.h5").string();
  ASSERT_EQ(test::run_command(msnav() + " merge " + merged + " " + shard(0) + " " + shard(1), &text), 0) << text;
  const auto before = fs::last_write_time(merged);
  EXPECT_EQ(test::run_command(msnav() + " merge " + merged + " " + shard(0) + " " + shard(1), &text), 0) << text;
  EXPECT_NE(text.find(merged + " is already complete"), std::string::npos) << text;
  EXPECT_EQ(before, fs::last_write_time(merged));
}

TEST(Outputs, ASecondWriterOfTheSameOutputIsRefusedNamingTheFirst) {
  const fs::path dir = scratch_dir("two_writers");
  const std::string out = (dir / "out.h5").string();
  // The first writer: the smoke experiment at full size (minutes), killed at the end.
  const pid_t first = fork();
  ASSERT_GE(first, 0);
  if (first == 0) {
    const int null = ::open("/dev/null", O_WRONLY);
    dup2(null, 2);
    execl(MSNAV_BIN, MSNAV_BIN, "run", smoke().c_str(), "--quiet", "--threads", "1", "--out", out.c_str(),
          static_cast<char*>(nullptr));
    _exit(127);
  }
  const std::string pid = std::to_string(first);
  bool locked = false;
  for (int i = 0; i < 600 && !locked; ++i) {
    locked = text_of(lock_path(out)) == pid + "\n";
    if (!locked) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  std::string text;
  EXPECT_TRUE(locked) << "the first writer never took its lock";
  EXPECT_EQ(test::run_command(msnav() + run_args(out), &text), 2) << text;
  EXPECT_NE(text.find(out + " is being written by process " + pid), std::string::npos) << text;
  // (merge takes the lock before it reads a shard)
  const std::string no_shard = (dir / "no_such_shard.h5").string();
  EXPECT_EQ(test::run_command(msnav() + " merge " + out + " " + no_shard, &text), 2) << text;
  EXPECT_NE(text.find(out + " is being written by process " + pid), std::string::npos) << text;
  int status = 0;
  EXPECT_EQ(waitpid(first, &status, WNOHANG), 0) << "the first writer ended before the second was refused";
  kill(first, SIGKILL);
  waitpid(first, &status, 0);
  EXPECT_FALSE(fs::exists(out));
  // Its lock file is left, but no longer held: the next writer takes it over (and
  // deletes it when done).
  EXPECT_TRUE(fs::exists(lock_path(out)));
  EXPECT_EQ(test::run_command(msnav() + " merge " + out + " " + no_shard, &text), 2) << text;
  EXPECT_EQ(text.find("is being written"), std::string::npos) << text;
  EXPECT_NE(text.find(no_shard), std::string::npos) << text;
  EXPECT_FALSE(fs::exists(lock_path(out)));
}

TEST(Outputs, StaleTemporariesOfWritersThatAreGoneAreRemovedAndNothingElse) {
  const fs::path dir = scratch_dir("stale");
  const pid_t gone = fork();
  if (gone == 0) _exit(0);
  int status = 0;
  waitpid(gone, &status, 0);
  const std::string dead = std::to_string(gone), alive = std::to_string(getpid());
  const std::string out = (dir / "out.h5").string();
  auto make_dir = [&](const std::string& name) {
    fs::create_directory(dir / name);
    std::ofstream(dir / name / "out.h5") << "partial";
  };
  make_dir("out.h5.tmp-" + dead + "-a1B2c3");          // this version's, writer gone: removed
  std::ofstream(dir / ("out.h5.tmp-" + dead)) << "x";  // an earlier version's, writer gone: removed
  make_dir("out.h5.tmp-" + alive + "-a1B2c3");         // writer alive: kept
  make_dir("other.h5.tmp-" + dead + "-a1B2c3");        // another output's: kept
  std::ofstream(dir / ("out.h5.tmp-" + dead + ".bak")) << "x";  // not the pattern: kept
  fs::create_symlink("/etc/hostname", dir / ("out.h5.tmp-" + dead + "-zzzzzz"));  // a link: kept
  std::string text;
  // Through merge (the shards are never read: removal comes with the lock, first).
  EXPECT_EQ(test::run_command(msnav() + " merge " + out + " " + (dir / "missing.h5").string(), &text), 2) << text;
  EXPECT_NE(text.find("removed " + (dir / ("out.h5.tmp-" + dead + "-a1B2c3")).string()), std::string::npos) << text;
  EXPECT_FALSE(fs::exists(dir / ("out.h5.tmp-" + dead + "-a1B2c3")));
  EXPECT_FALSE(fs::exists(dir / ("out.h5.tmp-" + dead)));
  EXPECT_TRUE(fs::exists(dir / ("out.h5.tmp-" + alive + "-a1B2c3" ) / "out.h5"));
  EXPECT_TRUE(fs::exists(dir / ("other.h5.tmp-" + dead + "-a1B2c3") / "out.h5"));
  EXPECT_TRUE(fs::exists(dir / ("out.h5.tmp-" + dead + ".bak")));
  EXPECT_TRUE(fs::is_symlink(dir / ("out.h5.tmp-" + dead + "-zzzzzz")));
  EXPECT_TRUE(fs::exists("/etc/hostname"));
}

TEST(Outputs, AnOutputNamingADirectoryIsRefusedBeforeAnythingIsCreated) {
  const fs::path dir = scratch_dir("directory_out");
  std::string text;
  const std::string newdir = (dir / "newdir").string() + "/";
  EXPECT_EQ(test::run_command(msnav() + run_args(newdir), &text), 2) << text;
  EXPECT_NE(text.find(newdir + ": names a directory, not a file"), std::string::npos) << text;
  EXPECT_EQ(test::run_command(msnav() + " merge " + newdir + " no_such_shard.h5", &text), 2) << text;
  EXPECT_NE(text.find(newdir + ": names a directory, not a file"), std::string::npos) << text;
  EXPECT_FALSE(fs::exists(dir / "newdir"));
  EXPECT_EQ(test::run_command(msnav() + " merge " + dir.string() + " no_such_shard.h5", &text), 2) << text;
  EXPECT_NE(text.find(dir.string() + ": is a directory, not a file"), std::string::npos) << text;
}

// Flips bytes in the middle of the first stored chunk of `dataset` in `file`.
void damage_chunk(const std::string& file, const std::string& dataset) {
  haddr_t address = 0;
  hsize_t size = 0;
  {
    h5::File f = h5::File::open_read(file);
    h5::Handle ds = h5::open_dataset(f, dataset);
    h5::Handle dcpl(H5Dget_create_plist(ds), H5Pclose);
    unsigned flags = 0, config = 0;
    std::size_t n = 0;
    ASSERT_GE(H5Pget_filter_by_id2(dcpl, H5Z_FILTER_FLETCHER32, &flags, &n, nullptr, 0, nullptr, &config), 0)
        << dataset << " has no Fletcher32 checksum";
    h5::Handle space(H5Dget_space(ds), H5Sclose);
    ASSERT_GE(H5Dget_chunk_info(ds, space, 0, nullptr, &flags, &address, &size), 0);
  }
  ASSERT_GT(size, 16u);
  std::fstream io(file, std::ios::in | std::ios::out | std::ios::binary);
  for (hsize_t i = size / 2; i < size / 2 + 8; ++i) {
    io.seekg(static_cast<std::streamoff>(address + i));
    const char c = static_cast<char>(io.get() ^ 0x5a);
    io.seekp(static_cast<std::streamoff>(address + i));
    io.put(c);
  }
}

TEST(Outputs, ADamagedChunkOfAShardIsNamedByMergeAndByAnalyze) {
  const fs::path dir = scratch_dir("damaged");
  const std::string damaged = (dir / "s1.h5").string();
  fs::copy_file(shard(1), damaged);
  const ResultHeader h = read_header(damaged);
  const auto rows = read_rows(damaged, false);
  ASSERT_FALSE(rows.empty());
  const std::string object = trial_group(h, rows.front()) + "/trajectory";
  damage_chunk(damaged, object);
  std::string text;
  const std::string out = (dir / "merged.h5").string();
  EXPECT_EQ(test::run_command(msnav() + " merge " + out + " " + shard(0) + " " + damaged, &text), 2) << text;
  EXPECT_NE(text.find(damaged + ": " + trial_group(h, rows.front()) + ": cannot be read"), std::string::npos) << text;
  EXPECT_NE(text.find(object), std::string::npos) << text;
  EXPECT_FALSE(fs::exists(out));
  EXPECT_TRUE(temporaries_in(dir).empty());

  const std::string analyze = "/usr/bin/python3 " + test::source_path("scripts/analyze.py") + " " + damaged + " --out " +
                              (dir / "report").string();
  EXPECT_EQ(test::run_command(analyze, &text), 2) << text;
  EXPECT_EQ(text.find("Traceback"), std::string::npos) << text;
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 1) << text;
  EXPECT_NE(text.find(object), std::string::npos) << text;
}

}  // namespace
}  // namespace msnav
