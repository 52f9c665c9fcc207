#pragma once
#include <stdexcept>
#include <string>

namespace msnav {

// A bad input file: its message names the file and the key ("file: key: what").
class ConfigError : public std::runtime_error {
 public:
  ConfigError(const std::string& file, const std::string& key, const std::string& what)
      : std::runtime_error(file + ": " + (key.empty() ? "" : key + ": ") + what) {}
};

}  // namespace msnav
