#pragma once
// How a result file reaches its path (run and merge alike): one writer at a time (a
// lock beside it), a temporary nobody else can name or replace, synced, renamed into
// place, its directory synced; what a killed writer left behind is removed next time.
#include <string>
#include <vector>

namespace msnav {

// An exclusive hold on an output path for one run or merge: flock on OUT.lock (created
// O_NOFOLLOW; it holds the owner's pid). A second writer of the same OUT is refused at
// once (ConfigError: "OUT is being written by process PID"). The lock file is deleted
// when released; one left by a killed writer is simply taken over.
class OutputLock {
 public:
  explicit OutputLock(const std::string& out);
  ~OutputLock();
  OutputLock(const OutputLock&) = delete;
  OutputLock& operator=(const OutputLock&) = delete;

 private:
  std::string path_;
  int fd_ = -1;
};

std::string lock_path(const std::string& out);

// Removes the temporaries of `out` left by writers that are gone (killed during the
// final write): only names of msnav's own pattern for that output (OUT.tmp-PID-XXXXXX
// directories, and OUT.tmp-PID files of earlier versions), only when process PID no
// longer exists. Call it holding the OutputLock. Returns the names removed.
std::vector<std::string> remove_stale_temporaries(const std::string& out);

// A private directory beside `out` (mkdtemp: OUT.tmp-PID-XXXXXX, mode 0700) and the
// name of the file to write inside it. The file itself is created O_CREAT|O_EXCL|
// O_NOFOLLOW (h5::File::create builds it in memory and writes it so), and in a
// directory that only this process can write, with a name nobody can predict, nothing
// can be put in its way or swapped for it between its creation and the rename.
class TemporaryOutput {
 public:
  explicit TemporaryOutput(const std::string& out);
  ~TemporaryOutput();  // removes whatever is left of the temporary (after a failure)
  TemporaryOutput(const TemporaryOutput&) = delete;
  TemporaryOutput& operator=(const TemporaryOutput&) = delete;

  const std::string& file() const { return file_; }
  // The written file checked to be a regular file, synced, renamed to `out`, and out's
  // directory synced: once this returns, the result survives a power cut.
  void commit();

 private:
  std::string out_, dir_, file_;
};

// Syncs a directory (a rename or unlink in it is durable once this returns).
void sync_directory(const std::string& dir);

// The message of a write that failed for want of space (or another system error):
// "OUT: no space left on device while writing it".
std::string write_failure(const std::string& out, int error_number);

}  // namespace msnav
