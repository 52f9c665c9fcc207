#include "experiment/yaml_reader.h"

#include <cmath>
#include <fstream>
#include <sstream>

namespace msnav {

YamlNode YamlNode::load_string(const std::string& text, const std::string& file) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw ConfigError(file, "", "YAML syntax error at line " + std::to_string(e.mark.line + 1) + ", column " +
                                    std::to_string(e.mark.column + 1) + ": " + e.msg);
  }
  if (!root || root.IsNull()) throw ConfigError(file, "", "the file is empty");
  if (!root.IsMap()) throw ConfigError(file, "", "expected a YAML mapping of keys at the top level");
  return YamlNode(root, file, "");
}

YamlNode YamlNode::load_file(const std::string& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw ConfigError(file, "", "cannot open the file (does it exist?)");
  std::stringstream text;
  text << in.rdbuf();
  return load_string(text.str(), file);
}

void YamlNode::fail(const std::string& what) const {
  std::string where = path_.empty() ? "" : path_;
  if (node_ && node_.Mark().line >= 0 && !path_.empty()) where += " (line " + std::to_string(node_.Mark().line + 1) + ")";
  throw ConfigError(file_, where, what);
}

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
      YamlNode(kv.first, file_, path_.empty() ? key : path_ + "." + key).fail("unknown key (allowed: " + list + ")");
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
  if (!child) throw ConfigError(file_, p, "missing required key");
  return YamlNode(child, file_, p);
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
  return YamlNode(node_[i], file_, path_ + "[" + std::to_string(i) + "]");
}

double YamlNode::as_double() const {
  if (!node_.IsScalar()) fail("expected a number");
  try {
    const double v = node_.as<double>();
    if (!std::isfinite(v)) fail("expected a finite number");
    return v;
  } catch (const YAML::Exception&) {
    fail("expected a number, got '" + node_.Scalar() + "'");
  }
}

long long YamlNode::as_int() const {
  if (!node_.IsScalar()) fail("expected an integer");
  try {
    return node_.as<long long>();
  } catch (const YAML::Exception&) {
    fail("expected an integer, got '" + node_.Scalar() + "'");
  }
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
