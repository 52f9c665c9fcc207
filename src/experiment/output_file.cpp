#include "experiment/output_file.h"

#include <dirent.h>
#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <stdexcept>

#include "experiment/config_error.h"

namespace msnav {

namespace {

std::string directory_of(const std::string& path) {
  const std::string dir = std::filesystem::path(path).parent_path().string();
  return dir.empty() ? "." : dir;
}

std::string base_of(const std::string& path) { return std::filesystem::path(path).filename().string(); }

std::string system_error(const std::string& path, const std::string& what) {
  return path + ": " + what + ": " + std::strerror(errno);
}

// "PID" of a name "<base>.tmp-PID" or "<base>.tmp-PID-XXXXXX" (`suffixed` says which), or 0.
pid_t temporary_owner(const std::string& name, const std::string& base, bool& suffixed) {
  const std::string prefix = base + ".tmp-";
  if (name.size() <= prefix.size() || name.compare(0, prefix.size(), prefix) != 0) return 0;
  const std::string rest = name.substr(prefix.size());
  std::size_t digits = 0;
  while (digits < rest.size() && digits < 10 && std::isdigit(static_cast<unsigned char>(rest[digits]))) ++digits;
  if (digits == 0 || rest[0] == '0') return 0;
  if (digits == rest.size()) {
    suffixed = false;
  } else if (rest.size() == digits + 7 && rest[digits] == '-') {
    for (std::size_t i = digits + 1; i < rest.size(); ++i)
      if (!std::isalnum(static_cast<unsigned char>(rest[i]))) return 0;
    suffixed = true;
  } else {
    return 0;
  }
  const long long pid = std::stoll(rest.substr(0, digits));
  return pid > 0 && pid <= 0x3fffffff ? static_cast<pid_t>(pid) : 0;
}

bool process_gone(pid_t pid) { return ::kill(pid, 0) != 0 && errno == ESRCH; }

}  // namespace

std::string lock_path(const std::string& out) { return out + ".lock"; }

OutputLock::OutputLock(const std::string& out) : path_(lock_path(out)) {
  // Retried when the file was deleted or replaced between open and flock (its owner
  // releasing it): a lock on an unlinked file would lock nothing.
  for (int attempt = 0; attempt < 100; ++attempt) {
    fd_ = ::open(path_.c_str(), O_RDWR | O_CREAT | O_NOFOLLOW | O_CLOEXEC, 0644);
    if (fd_ < 0 && errno == ELOOP)
      throw ConfigError(path_, "", "is a symbolic link: refusing to follow it (move it away)");
    if (fd_ < 0) throw std::runtime_error(system_error(path_, "cannot create the lock file"));
    struct stat own {};
    if (::fstat(fd_, &own) != 0 || !S_ISREG(own.st_mode)) {
      ::close(fd_);
      throw ConfigError(path_, "", "is not a regular file: move it away");
    }
    const int refused = ::flock(fd_, LOCK_EX | LOCK_NB) == 0 ? 0 : errno;
    if (refused == EWOULDBLOCK) {
      char buf[32] = {0};
      const ssize_t n = ::pread(fd_, buf, sizeof buf - 1, 0);
      ::close(fd_);
      fd_ = -1;
      std::string pid = n > 0 ? std::string(buf, static_cast<std::size_t>(n)) : "";
      pid = pid.substr(0, pid.find('\n'));
      throw ConfigError(out + " is being written by process " + (pid.empty() ? "(unknown)" : pid), "",
                        "wait for it to finish, or choose another output file");
    }
    // Some cluster file systems have no flock (Lustre mounted without -o flock): the
    // run goes on unguarded rather than not at all.
    if (refused != 0)
      std::fprintf(stderr, "msnav: warning: %s: cannot lock (%s): a second writer of %s would not be refused\n",
                   path_.c_str(), std::strerror(refused), out.c_str());
    struct stat named {};
    if (::stat(path_.c_str(), &named) == 0 && named.st_dev == own.st_dev && named.st_ino == own.st_ino) {
      const std::string pid = std::to_string(::getpid()) + "\n";
      if (::ftruncate(fd_, 0) != 0 || ::pwrite(fd_, pid.data(), pid.size(), 0) != static_cast<ssize_t>(pid.size()))
        throw std::runtime_error(system_error(path_, "cannot write the lock file"));
      return;
    }
    ::close(fd_);
    fd_ = -1;
  }
  throw std::runtime_error(path_ + ": cannot take the lock (the file keeps being replaced)");
}

OutputLock::~OutputLock() {
  if (fd_ < 0) return;
  ::unlink(path_.c_str());  // while still holding it: a waiting writer retries on a fresh file
  ::close(fd_);
}

std::vector<std::string> remove_stale_temporaries(const std::string& out) {
  const std::string dir = directory_of(out), base = base_of(out);
  std::vector<std::string> removed;
  DIR* d = ::opendir(dir.c_str());
  if (!d) return removed;
  std::vector<std::string> names;
  while (const dirent* e = ::readdir(d)) names.emplace_back(e->d_name);
  ::closedir(d);
  for (const std::string& name : names) {
    bool suffixed = false;
    const pid_t pid = temporary_owner(name, base, suffixed);
    if (pid == 0 || pid == ::getpid() || !process_gone(pid)) continue;
    const std::string path = dir + "/" + name;
    struct stat st {};
    if (::lstat(path.c_str(), &st) != 0 || st.st_uid != ::geteuid()) continue;
    if (!suffixed) {
      if (S_ISREG(st.st_mode) && ::unlink(path.c_str()) == 0) removed.push_back(path);
      continue;
    }
    // A private directory: its one file (named as the output) and then the directory.
    if (!S_ISDIR(st.st_mode)) continue;
    const std::string inner = path + "/" + base;
    struct stat in {};
    if (::lstat(inner.c_str(), &in) == 0 && !S_ISDIR(in.st_mode)) ::unlink(inner.c_str());
    if (::rmdir(path.c_str()) == 0) removed.push_back(path);
  }
  if (!removed.empty()) sync_directory(dir);
  return removed;
}

TemporaryOutput::TemporaryOutput(const std::string& out) : out_(out) {
  std::string name = directory_of(out) + "/" + base_of(out) + ".tmp-" + std::to_string(::getpid()) + "-XXXXXX";
  if (!::mkdtemp(name.data())) throw std::runtime_error(write_failure(out, errno));
  dir_ = name;
  file_ = dir_ + "/" + base_of(out);
}

TemporaryOutput::~TemporaryOutput() {
  if (dir_.empty()) return;
  ::unlink(file_.c_str());
  ::rmdir(dir_.c_str());
}

void TemporaryOutput::commit() {
  const int fd = ::open(file_.c_str(), O_RDONLY | O_NOFOLLOW | O_CLOEXEC);
  if (fd < 0) throw std::runtime_error(system_error(file_, "cannot reopen the written file"));
  struct stat st {};
  const bool regular = ::fstat(fd, &st) == 0 && S_ISREG(st.st_mode) && st.st_uid == ::geteuid();
  const int synced = regular ? ::fsync(fd) : 0;
  const int error = errno;
  ::close(fd);
  if (!regular) throw std::runtime_error(file_ + ": is not the regular file this process wrote");
  if (synced != 0) throw std::runtime_error(write_failure(out_, error));
  if (::rename(file_.c_str(), out_.c_str()) != 0)
    throw std::runtime_error(out_ + ": cannot move the finished file into place: " + std::strerror(errno));
  ::rmdir(dir_.c_str());
  dir_.clear();
  sync_directory(directory_of(out_));
}

void sync_directory(const std::string& dir) {
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) throw std::runtime_error(system_error(dir, "cannot open the directory to sync it"));
  const int status = ::fsync(fd);
  const int error = errno;
  ::close(fd);
  if (status != 0) throw std::runtime_error(dir + ": cannot sync the directory: " + std::strerror(error));
}

std::string write_failure(const std::string& out, int error_number) {
  if (error_number == ENOSPC) return out + ": no space left on device while writing it";
  if (error_number == EDQUOT) return out + ": disk quota exceeded while writing it";
  return out + ": cannot be written: " + std::strerror(error_number);
}

}  // namespace msnav
