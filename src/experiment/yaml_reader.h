#pragma once
// Typed, validating access to a YAML document: every error names the file and the
// dotted key path, and unknown keys are refused.
#include <yaml-cpp/yaml.h>

#include <initializer_list>
#include <optional>
#include <string>
#include <vector>

#include "experiment/config_error.h"

namespace msnav {

class YamlNode {
 public:
  YamlNode(YAML::Node node, std::string file, std::string path)
      : node_(std::move(node)), file_(std::move(file)), path_(std::move(path)) {}

  // Parses a file; refuses a missing, empty or non-mapping document.
  static YamlNode load_file(const std::string& file);
  static YamlNode load_string(const std::string& text, const std::string& file);

  const std::string& file() const { return file_; }
  const std::string& path() const { return path_; }
  const YAML::Node& raw() const { return node_; }
  bool is_map() const { return node_.IsMap(); }
  bool is_sequence() const { return node_.IsSequence(); }

  [[noreturn]] void fail(const std::string& what) const;

  // Map access.
  void expect_map() const;
  void allow_only(std::initializer_list<const char*> keys) const;
  void allow_only(const std::vector<std::string>& keys) const;
  bool has(const std::string& key) const;
  YamlNode at(const std::string& key) const;  // required
  std::optional<YamlNode> find(const std::string& key) const;
  std::vector<std::string> keys() const;

  // Sequence access.
  std::size_t size() const;
  YamlNode operator[](std::size_t i) const;

  // Scalars.
  double as_double() const;
  long long as_int() const;
  bool as_bool() const;
  std::string as_string() const;
  std::vector<double> as_doubles(std::size_t expected_size) const;

  double positive_double() const;
  double nonnegative_double() const;

 private:
  YAML::Node node_;
  std::string file_;
  std::string path_;
};

}  // namespace msnav
