#pragma once
// The network file (docs/results-format.md, Network files): the learned networks of
// a path-efficiency experiment's mappings, written by `msnav map` and read by
// `msnav run --networks` in place of mapping. A network is identified by its network
// key (the mapping configuration without the map settings and the other worlds, with
// the world file's contents), its root seed and its world; a run uses it only when all
// three match and the build's numerics are the ones it was computed with.
#include <map>
#include <memory>
#include <string>
#include <tuple>
#include <vector>

#include "experiment/experiment_config.h"
#include "experiment/tasks.h"
#include "experiment/trial.h"

namespace msnav {

constexpr const char* kNetworksFileType = "msnav-networks";
constexpr int kNetworksFormatVersion = 2;  // 2: network_key (1 matched on the mapping key)

// The group of a mapping's network: /networks/<variant>/seed_<root>/<world>, under the
// first variant that shares the mapping (as its maps are in a result file).
std::string network_group(const Experiment& e, const Mapping& m);

// Writes `networks` (one per entry of `mappings`) into a complete network file at
// `path` (the caller writes to a temporary and renames).
void write_networks_file(const std::string& path, const Experiment& e, const std::vector<Mapping>& mappings,
                         const std::vector<std::shared_ptr<const MappedWorld>>& networks, int shard_index,
                         int shard_count, const std::string& command_line);

// The header of a network file: throws ConfigError naming the file when it is not one.
struct NetworksHeader {
  std::string experiment, config_hash, numerics;
  int shard_index = 0;
  int shard_count = 1;
};
NetworksHeader read_networks_header(const std::string& path);

// The networks of one or more files, indexed when opened and loaded when asked for.
class NetworkLibrary {
 public:
  // Refuses (ConfigError naming the file) a file that is not a network file, one
  // computed by a build of other numerics, and a network found in two files.
  explicit NetworkLibrary(const std::vector<std::string>& files);

  // Throws ConfigError unless every mapping in `needed` has its network, saying which
  // is missing and how the files' networks differ from it.
  void require(const Experiment& e, const std::vector<Mapping>& needed) const;

  // The network of a mapping (thread-safe: HDF5 serialises its calls).
  std::shared_ptr<const MappedWorld> load(const Experiment& e, const Mapping& m) const;

 private:
  using Key = std::tuple<std::string, std::uint64_t, std::string>;  // network key, root seed, world
  struct Entry {
    std::string file, group;
  };
  std::map<Key, Entry> entries_;
  std::vector<std::string> files_;
};

}  // namespace msnav
