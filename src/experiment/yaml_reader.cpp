#include "experiment/yaml_reader.h"

#include <filesystem>
#include <fstream>
#include <map>

#include "common/numbers.h"

namespace msnav {

namespace fs = std::filesystem;

bool read_input_file(const std::string& file, std::string& text, std::string& why) {
  // An input file is YAML by its name: a file of another kind (/etc/shadow, /dev/zero)
  // is never read, so no error message can quote a line of it.
  const std::string ext = fs::path(file).extension().string();
  if (ext != ".yaml" && ext != ".yml") {
    why = "is not a YAML file (the name must end in .yaml or .yml)";
    return false;
  }
  std::error_code ec;
  const fs::file_status status = fs::status(file, ec);
  if (ec || !fs::exists(status)) {
    why = "not found";
    return false;
  }
  if (fs::is_directory(status)) {
    why = "is a directory, not a file";
    return false;
  }
  std::ifstream in(file, std::ios::binary);
  if (!in) {
    why = "cannot be read (permissions?)";
    return false;
  }
  text.clear();
  char buf[65536];
  while (in.read(buf, sizeof buf) || in.gcount() > 0) {
    text.append(buf, static_cast<std::size_t>(in.gcount()));
    if (text.size() > kMaxInputBytes) {
      why = "is larger than " + std::to_string(kMaxInputBytes >> 20) + " MiB, the cap on an input file";
      return false;
    }
  }
  if (in.bad()) {
    why = "cannot be read";
    return false;
  }
  return true;
}

namespace {

std::string line_of(const YAML::Node& n) {
  return n.Mark().line >= 0 ? std::to_string(n.Mark().line + 1) : "?";
}

// Every node is visited once per path to it: an alias counts each time it is used,
// so a document of nested aliases (a "billion laughs") is refused, not walked for ever.
constexpr long kMaxNodes = 1000000;

void check_node(const YAML::Node& n, const std::string& file, const std::string& path, long& visited) {
  if (++visited > kMaxNodes)
    throw ConfigError(file, "", "more than " + std::to_string(kMaxNodes) + " YAML values (counting each use of an alias)");
  if (n.IsSequence()) {
    for (std::size_t i = 0; i < n.size(); ++i) check_node(n[i], file, path + "[" + std::to_string(i) + "]", visited);
    return;
  }
  if (!n.IsMap()) return;
  std::map<std::string, YAML::Node> keys;
  for (const auto& kv : n) {
    if (!kv.first.IsScalar())
      throw ConfigError(file, (path.empty() ? "" : path + " ") + "(line " + line_of(kv.first) + ")",
                        "a key must be a plain name, not a list, a mapping or null");
    const std::string key_path = path.empty() ? kv.first.Scalar() : path + "." + kv.first.Scalar();
    const auto [seen, fresh] = keys.emplace(kv.first.Scalar(), kv.first);
    if (!fresh)
      throw ConfigError(file, key_path,
                        "is given twice, at lines " + line_of(seen->second) + " and " + line_of(kv.first) +
                            " (a mapping may hold a key once)");
    check_node(kv.second, file, key_path, visited);
  }
}

// Whether `n` is `tree` or lies inside it (keys included).
bool contains(const YAML::Node& tree, const YAML::Node& n) {
  if (!tree.IsDefined()) return false;
  if (tree.is(n)) return true;
  if (tree.IsSequence()) {
    for (std::size_t i = 0; i < tree.size(); ++i)
      if (contains(tree[i], n)) return true;
  } else if (tree.IsMap()) {
    for (const auto& kv : tree)
      if (contains(kv.first, n) || contains(kv.second, n)) return true;
  }
  return false;
}

}  // namespace

void check_document(const YAML::Node& root, const std::string& file) {
  long visited = 0;
  check_node(root, file, "", visited);
}

YAML::Node YamlNode::parse(const std::string& text, const std::string& file) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw ConfigError(file, "", "YAML syntax error at line " + std::to_string(e.mark.line + 1) + ", column " +
                                    std::to_string(e.mark.column + 1) + ": " + e.msg);
  }
  check_document(root, file);
  return root;
}

YamlNode YamlNode::load_string(const std::string& text, const std::string& file) {
  YAML::Node root = parse(text, file);
  if (!root || root.IsNull()) throw ConfigError(file, "", "the file is empty");
  if (!root.IsMap()) throw ConfigError(file, "", "expected a YAML mapping of keys at the top level");
  return YamlNode(root, file, "");
}

YamlNode YamlNode::load_file(const std::string& file) {
  std::string text, why;
  if (!read_input_file(file, text, why))
    throw ConfigError(file, "", why == "not found" ? "cannot open the file (does it exist?)" : "the file " + why);
  return load_string(text, file);
}

std::string YamlNode::where() const {
  if (path_.empty()) return "";
  if (origins_ && node_.IsDefined())
    for (const ValueOrigin& o : *origins_)
      if (contains(o.value, node_)) return path_ + " (from " + o.text + ")";
  if (node_.IsDefined() && node_.Mark().line >= 0) return path_ + " (line " + std::to_string(node_.Mark().line + 1) + ")";
  return path_;
}

void YamlNode::fail(const std::string& what) const { throw ConfigError(file_, where(), what); }

void YamlNode::expect_map() const {
  if (!node_.IsMap()) fail("expected a mapping of keys");
}

void YamlNode::allow_only(const std::vector<std::string>& allowed) const {
  expect_map();
  for (const auto& kv : node_) {
    const std::string key = kv.first.as<std::string>();
    bool ok = false;
    for (const auto& a : allowed) ok = ok || key == a;
    if (!ok) {
      std::string list;
      for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
      YamlNode(kv.first, file_, path_.empty() ? key : path_ + "." + key, origins_).fail("unknown key (allowed: " + list + ")");
    }
  }
}

void YamlNode::allow_only(std::initializer_list<const char*> keys) const {
  allow_only(std::vector<std::string>(keys.begin(), keys.end()));
}

bool YamlNode::has(const std::string& key) const { return node_.IsMap() && node_[key]; }

YamlNode YamlNode::at(const std::string& key) const {
  expect_map();
  const std::string p = path_.empty() ? key : path_ + "." + key;
  YAML::Node child = node_[key];
  if (!child) {
    // The line of the mapping it is missing from (none for the top level).
    const std::string at_line = path_.empty() ? "" : where().substr(path_.size());
    throw ConfigError(file_, p + at_line, "missing required key");
  }
  return YamlNode(child, file_, p, origins_);
}

std::optional<YamlNode> YamlNode::find(const std::string& key) const {
  if (!has(key)) return std::nullopt;
  return at(key);
}

std::vector<std::string> YamlNode::keys() const {
  expect_map();
  std::vector<std::string> out;
  for (const auto& kv : node_) out.push_back(kv.first.as<std::string>());
  return out;
}

std::size_t YamlNode::size() const {
  if (!node_.IsSequence()) fail("expected a list");
  return node_.size();
}

YamlNode YamlNode::operator[](std::size_t i) const {
  return YamlNode(node_[i], file_, path_ + "[" + std::to_string(i) + "]", origins_);
}

double YamlNode::as_double() const {
  if (!node_.IsScalar()) fail("expected a number");
  if (const auto v = parse_decimal_number(node_.Scalar())) return *v;
  fail("expected a finite decimal number, got '" + node_.Scalar() + "'");
}

long long YamlNode::as_int(long long lo, long long hi) const {
  if (!node_.IsScalar()) fail(integer_expectation(lo, hi));
  if (const auto v = parse_decimal_integer(node_.Scalar(), lo, hi)) return *v;
  fail(integer_expectation(lo, hi) + ", got '" + node_.Scalar() + "'");
}

bool YamlNode::as_bool() const {
  if (!node_.IsScalar()) fail("expected true or false");
  try {
    return node_.as<bool>();
  } catch (const YAML::Exception&) {
    fail("expected true or false, got '" + node_.Scalar() + "'");
  }
}

std::string YamlNode::as_string() const {
  if (!node_.IsScalar()) fail("expected a string");
  return node_.Scalar();
}

std::vector<double> YamlNode::as_doubles(std::size_t expected_size) const {
  if (!node_.IsSequence() || node_.size() != expected_size)
    fail("expected a list of " + std::to_string(expected_size) + " numbers");
  std::vector<double> out;
  for (std::size_t i = 0; i < expected_size; ++i) out.push_back((*this)[i].as_double());
  return out;
}

double YamlNode::positive_double() const {
  const double v = as_double();
  if (!(v > 0)) fail("must be positive (got " + node_.Scalar() + ")");
  return v;
}

double YamlNode::nonnegative_double() const {
  const double v = as_double();
  if (v < 0) fail("must not be negative (got " + node_.Scalar() + ")");
  return v;
}

}  // namespace msnav
