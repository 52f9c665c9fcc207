#pragma once
// The durable record of a run in progress (OUT.h5.journal): every finished trial
// and map is appended and synced at once, so an interrupted run (Ctrl-C, kill -9)
// resumes with everything it had finished. A torn last record is dropped.
#include <string>
#include <vector>

#include "experiment/maps.h"
#include "experiment/results.h"

namespace msnav {

class Journal {
 public:
  // Opens or creates the journal of a run; refuses one from another config or shard.
  Journal(const std::string& path, const std::string& config_hash, int shard_index, int shard_count);
  ~Journal();
  Journal(const Journal&) = delete;
  Journal& operator=(const Journal&) = delete;

  const std::string& path() const { return path_; }
  // What earlier sessions recorded (later records of the same row or map win).
  const std::vector<TrialRow>& rows() const { return rows_; }
  const std::vector<MapSet>& maps() const { return maps_; }
  bool resumed() const { return resumed_; }

  void append(const TrialRow& row);
  void append(const MapSet& map);
  // Deletes the journal file (after the final result file is in place).
  void remove();

 private:
  std::size_t read_existing(const std::string& config_hash, int shard_index, int shard_count);
  void write_record(std::uint32_t type, const std::string& payload);
  std::string path_;
  int fd_ = -1;
  bool resumed_ = false;
  std::vector<TrialRow> rows_;
  std::vector<MapSet> maps_;
};

}  // namespace msnav
