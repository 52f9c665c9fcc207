#pragma once
// Typed, validating access to a YAML document: every error names the file and the
// dotted key path, and unknown keys are refused.
#include <yaml-cpp/yaml.h>

#include <initializer_list>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "experiment/config_error.h"

namespace msnav {

// The cap on an input file (experiment or world): 16 MiB, far beyond any real one.
constexpr std::size_t kMaxInputBytes = std::size_t{16} << 20;

// Reads an input file whole into `text`; false, with why not in `why` ("not found",
// "is a directory, not a file", "is larger than ..."), when it cannot. Only a name
// ending in .yaml or .yml is read, and no more than the cap of it.
bool read_input_file(const std::string& file, std::string& text, std::string& why);

// Refuses what yaml-cpp accepts silently in a document (or a --set value): a key
// given twice in one mapping (yaml-cpp keeps the first), naming both lines, and a key
// that is not a plain scalar (a list, mapping or null). `file` names the source.
void check_document(const YAML::Node& root, const std::string& file);

// A value that came from somewhere other than the file's text (a --set, a profile),
// and how to name it in an error: "--set params.r_w=1e300".
struct ValueOrigin {
  YAML::Node value;
  std::string text;
};
using ValueOrigins = std::shared_ptr<const std::vector<ValueOrigin>>;

class YamlNode {
 public:
  YamlNode(YAML::Node node, std::string file, std::string path, ValueOrigins origins = nullptr)
      : node_(std::move(node)), file_(std::move(file)), path_(std::move(path)), origins_(std::move(origins)) {}

  // Parses a file; refuses a missing, empty or non-mapping document.
  static YamlNode load_file(const std::string& file);
  static YamlNode load_string(const std::string& text, const std::string& file);
  // The parsed document of `text` without the checks of a whole file (a world or experiment).
  static YAML::Node parse(const std::string& text, const std::string& file);

  const std::string& file() const { return file_; }
  const std::string& path() const { return path_; }
  const YAML::Node& raw() const { return node_; }
  bool is_map() const { return node_.IsMap(); }
  bool is_sequence() const { return node_.IsSequence(); }

  // Throws ConfigError naming the file, the key and where its value came from: the
  // line in the file, or the --set (profile) that gave it.
  [[noreturn]] void fail(const std::string& what) const;
  std::string where() const;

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
  long long as_int(long long lo, long long hi) const;  // decimal, in lo..hi
  bool as_bool() const;
  std::string as_string() const;
  std::vector<double> as_doubles(std::size_t expected_size) const;

  double positive_double() const;
  double nonnegative_double() const;

 private:
  YAML::Node node_;
  std::string file_;
  std::string path_;
  ValueOrigins origins_;
};

}  // namespace msnav
