#include "experiment/journal.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "common/rng.h"
#include "experiment/config_error.h"

namespace msnav {

namespace {

constexpr std::uint32_t kMagic = 0x4a4e534d;  // "MSNJ"
// kMap holds place rates densely (written by earlier versions, still read); kSparseMap
// holds only their non-zero entries: most cells are silent at most grid points. kRow
// (format 1 rows, without variant and root seed) is no longer read: a journal of
// that format belongs to a config hash of that format, and is refused by its header.
// kRowV2 rows (without exploring_steps) are still read, with exploring_steps -1; kRowV3
// rows (without decisions) are still read, with none.
enum : std::uint32_t { kHeader = 1, kMap = 3, kSparseMap = 4, kRowV2 = 5, kRowV3 = 6, kRowV4 = 7 };

class Writer {
 public:
  template <typename T>
  void pod(const T& v) {
    out_.append(reinterpret_cast<const char*>(&v), sizeof v);
  }
  void str(const std::string& s) {
    pod<std::uint64_t>(s.size());
    out_ += s;
  }
  template <typename T>
  void vec(const std::vector<T>& v) {
    pod<std::uint64_t>(v.size());
    out_.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
  }
  // n, then the indices and values of the entries whose bits are not all zero
  // (so NaN and -0 survive bit for bit).
  void sparse(const std::vector<float>& v) {
    if (v.size() > UINT32_MAX) throw std::runtime_error("map too large for the journal");
    std::vector<std::uint32_t> index;
    std::vector<float> value;
    for (std::size_t i = 0; i < v.size(); ++i) {
      std::uint32_t bits;
      std::memcpy(&bits, &v[i], 4);
      if (bits == 0) continue;
      index.push_back(static_cast<std::uint32_t>(i));
      value.push_back(v[i]);
    }
    pod<std::uint64_t>(v.size());
    vec(index);
    vec(value);
  }
  const std::string& data() const { return out_; }

 private:
  std::string out_;
};

class Reader {
 public:
  Reader(const char* p, std::size_t n) : p_(p), n_(n) {}
  template <typename T>
  T pod() {
    need(sizeof(T));
    T v;
    std::memcpy(&v, p_ + at_, sizeof v);
    at_ += sizeof v;
    return v;
  }
  std::string str() {
    const auto n = pod<std::uint64_t>();
    need(n);
    std::string s(p_ + at_, n);
    at_ += n;
    return s;
  }
  template <typename T>
  std::vector<T> vec() {
    const auto n = pod<std::uint64_t>();
    need(n * sizeof(T));
    std::vector<T> v(n);
    std::memcpy(v.data(), p_ + at_, n * sizeof(T));
    at_ += n * sizeof(T);
    return v;
  }
  std::vector<float> sparse() {
    const auto n = pod<std::uint64_t>();
    const auto index = vec<std::uint32_t>();
    const auto value = vec<float>();
    if (index.size() != value.size()) throw std::runtime_error("bad sparse vector");
    std::vector<float> v(n, 0.0f);
    for (std::size_t i = 0; i < index.size(); ++i) {
      if (index[i] >= n) throw std::runtime_error("bad sparse vector");
      v[index[i]] = value[i];
    }
    return v;
  }

 private:
  void need(std::size_t n) const {
    if (at_ + n > n_) throw std::runtime_error("short record");
  }
  const char* p_;
  std::size_t n_;
  std::size_t at_ = 0;
};

std::string encode(const TrialRow& r) {
  Writer w;
  w.str(r.experiment);
  w.str(r.variant);
  w.pod(r.root_seed);
  w.str(r.world);
  w.str(r.strategy);
  w.pod(r.run);
  w.pod(r.index);
  w.pod(r.attempt);
  w.pod<std::uint8_t>(r.replaced);
  w.pod(r.seed);
  w.pod(r.steps);
  w.pod<std::uint8_t>(r.reached_goal);
  w.pod<std::uint8_t>(r.timed_out);
  w.pod(r.sim_time_s);
  w.pod(r.wall_time_s);
  w.pod<std::uint8_t>(r.failed);
  w.str(r.error);
  w.vec(r.trajectory);
  w.vec(r.dominant);
  w.pod(r.exploring_steps);
  w.pod(r.decision_width);
  w.vec(r.decisions);
  return w.data();
}

TrialRow decode_row(Reader& in, std::uint32_t type) {
  TrialRow r;
  r.experiment = in.str();
  r.variant = in.str();
  r.root_seed = in.pod<std::uint64_t>();
  r.world = in.str();
  r.strategy = in.str();
  r.run = in.pod<std::int32_t>();
  r.index = in.pod<std::int32_t>();
  r.attempt = in.pod<std::int32_t>();
  r.replaced = in.pod<std::uint8_t>();
  r.seed = in.pod<std::uint64_t>();
  r.steps = in.pod<std::int64_t>();
  r.reached_goal = in.pod<std::uint8_t>();
  r.timed_out = in.pod<std::uint8_t>();
  r.sim_time_s = in.pod<double>();
  r.wall_time_s = in.pod<double>();
  r.failed = in.pod<std::uint8_t>();
  r.error = in.str();
  r.trajectory = in.vec<float>();
  r.dominant = in.vec<std::int8_t>();
  r.exploring_steps = type >= kRowV3 ? in.pod<std::int64_t>() : -1;
  if (type >= kRowV4) {
    r.decision_width = in.pod<std::int32_t>();
    r.decisions = in.vec<float>();
  }
  return r;
}

std::string encode(const MapSet& m) {
  Writer w;
  w.str(m.path);
  w.vec(m.x);
  w.vec(m.y);
  w.pod<std::uint64_t>(m.scales.size());
  for (const auto& s : m.scales) {
    w.str(s.scale);
    w.pod(s.sigma_r);
    w.pod(s.n_cells);
    w.sparse(s.place_rates);
    w.vec(s.reward);
  }
  return w.data();
}

MapSet decode_map(Reader& in, bool sparse) {
  MapSet m;
  m.path = in.str();
  m.x = in.vec<double>();
  m.y = in.vec<double>();
  const auto n = in.pod<std::uint64_t>();
  for (std::uint64_t i = 0; i < n; ++i) {
    ScaleMap s;
    s.scale = in.str();
    s.sigma_r = in.pod<double>();
    s.n_cells = in.pod<int>();
    s.place_rates = sparse ? in.sparse() : in.vec<float>();
    s.reward = in.vec<float>();
    m.scales.push_back(std::move(s));
  }
  return m;
}

std::uint64_t checksum(const std::string& payload) { return hash_string(payload); }

}  // namespace

// Reads the records already in the journal (fd_ at its start); returns the length of
// its intact part and sets resumed_ when it has a header of this config and shard.
std::size_t Journal::read_existing(const std::string& config_hash, int shard_index, int shard_count) {
  const std::string& path = path_;
  std::string existing;
  char buf[1 << 16];
  for (;;) {
    const ssize_t n = ::read(fd_, buf, sizeof buf);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) throw std::runtime_error(path + ": cannot read the journal: " + std::strerror(errno));
    if (n == 0) break;
    existing.append(buf, static_cast<std::size_t>(n));
  }
  // Parse every complete, intact record; the first bad one ends the journal.
  std::size_t good = 0;
  bool header_seen = false;
  std::size_t at = 0;
  while (at + 16 <= existing.size()) {
    std::uint32_t magic, type;
    std::uint64_t length;
    std::memcpy(&magic, existing.data() + at, 4);
    std::memcpy(&type, existing.data() + at + 4, 4);
    std::memcpy(&length, existing.data() + at + 8, 8);
    if (magic != kMagic || at + 16 + length + 8 > existing.size()) break;
    const std::string payload = existing.substr(at + 16, length);
    std::uint64_t sum;
    std::memcpy(&sum, existing.data() + at + 16 + length, 8);
    if (sum != checksum(payload)) break;
    try {
      Reader in(payload.data(), payload.size());
      if (type == kHeader) {
        const std::string hash = in.str();
        const int k = in.pod<std::int32_t>(), n = in.pod<std::int32_t>();
        if (hash != config_hash)
          throw ConfigError(path, "config_hash", "this journal belongs to a run of a different experiment config (" + hash +
                                                     ", now " + config_hash + "); delete it or choose another --out");
        if (k != shard_index || n != shard_count)
          throw ConfigError(path, "shard", "this journal belongs to shard " + std::to_string(k) + "/" + std::to_string(n) +
                                               "; delete it or choose another --out");
        header_seen = true;
      } else if ((type == kRowV2 || type == kRowV3 || type == kRowV4) && header_seen) {
        rows_.push_back(decode_row(in, type));
      } else if ((type == kMap || type == kSparseMap) && header_seen) {
        maps_.push_back(decode_map(in, type == kSparseMap));
      } else {
        break;
      }
    } catch (const std::runtime_error& e) {
      if (dynamic_cast<const ConfigError*>(&e)) throw;
      break;
    }
    at += 16 + length + 8;
    good = at;
  }
  if (!existing.empty() && !header_seen)
    throw ConfigError(path, "", "not an msnav journal, or damaged at its start; delete it to start afresh");
  resumed_ = header_seen;
  return good;
}

Journal::Journal(const std::string& path, const std::string& config_hash, int shard_index, int shard_count)
    : path_(path) {
  // Never through a symbolic link: a link planted at OUT.journal would have the run
  // truncate and write whatever it points to.
  fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_NOFOLLOW | O_CLOEXEC, 0644);
  if (fd_ < 0 && errno == ELOOP) throw ConfigError(path, "", "is a symbolic link: refusing to follow it (move it away)");
  if (fd_ < 0) throw std::runtime_error(path + ": cannot open the journal: " + std::strerror(errno));
  struct stat st {};
  if (::fstat(fd_, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd_);
    fd_ = -1;
    throw ConfigError(path, "", "is not a regular file: move it away");
  }
  std::size_t good = 0;
  try {
    good = read_existing(config_hash, shard_index, shard_count);
  } catch (...) {
    ::close(fd_);
    fd_ = -1;
    throw;
  }

  if (::ftruncate(fd_, static_cast<off_t>(good)) != 0 || ::lseek(fd_, static_cast<off_t>(good), SEEK_SET) < 0)
    throw std::runtime_error(path + ": cannot truncate the journal: " + std::strerror(errno));
  if (!resumed_) {
    Writer w;
    w.str(config_hash);
    w.pod<std::int32_t>(shard_index);
    w.pod<std::int32_t>(shard_count);
    write_record(kHeader, w.data());
  }
}

Journal::~Journal() {
  if (fd_ >= 0) ::close(fd_);
}

void Journal::write_record(std::uint32_t type, const std::string& payload) {
  std::string rec(16, '\0');
  const std::uint64_t length = payload.size();
  std::memcpy(rec.data(), &kMagic, 4);
  std::memcpy(rec.data() + 4, &type, 4);
  std::memcpy(rec.data() + 8, &length, 8);
  rec += payload;
  const std::uint64_t sum = checksum(payload);
  rec.append(reinterpret_cast<const char*>(&sum), 8);
  std::size_t done = 0;
  while (done < rec.size()) {
    const ssize_t n = ::write(fd_, rec.data() + done, rec.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) throw std::runtime_error(path_ + ": cannot write the journal: " + std::strerror(errno));
    done += static_cast<std::size_t>(n);
  }
  if (::fdatasync(fd_) != 0) throw std::runtime_error(path_ + ": cannot sync the journal: " + std::strerror(errno));
}

void Journal::append(const TrialRow& row) { write_record(kRowV4, encode(row)); }
void Journal::append(const MapSet& map) { write_record(kSparseMap, encode(map)); }

void Journal::remove() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  std::remove(path_.c_str());
}

}  // namespace msnav
