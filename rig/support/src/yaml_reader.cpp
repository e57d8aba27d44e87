#include "handrig/rig_support/yaml_reader.hpp"

#include <cmath>

namespace handrig::rig_support {

namespace {

std::string listed(const std::set<std::string>& names) {
  std::string list;
  for (const std::string& a : names) list += (list.empty() ? "" : ", ") + a;
  return list;
}

}  // namespace

void YamlReader::fail(const YAML::Node& node, const std::string& key, const std::string& what) const {
  std::string where = file_ + ": " + key;
  if (node.IsDefined() && node.Mark().line >= 0) where += " (line " + std::to_string(node.Mark().line + 1) + ")";
  throw ConfigError(where + ": " + what);
}

void YamlReader::only_keys(const YAML::Node& map, const std::string& key, const std::set<std::string>& allowed) const {
  mapping(map, key.empty() ? "(top level)" : key);
  std::set<std::string> seen;
  for (const auto& entry : map) {
    const std::string name = entry.first.as<std::string>();
    const std::string path = key.empty() || key == "(top level)" ? name : key + "." + name;
    if (!allowed.contains(name)) fail(entry.first, path, "unknown key (allowed: " + listed(allowed) + ")");
    // yaml-cpp keeps both entries of a repeated key and operator[] finds the first: the second
    // would be ignored without a word.
    if (!seen.insert(name).second) fail(entry.first, path, "duplicate key (each key may appear once)");
  }
}

void YamlReader::mapping(const YAML::Node& map, const std::string& key) const {
  if (!map.IsMap()) fail(map, key, "must be a mapping");
}

double YamlReader::number(const YAML::Node& node, const std::string& key) const {
  if (!node.IsScalar()) fail(node, key, "must be a number");
  double value = 0.0;
  try {
    value = node.as<double>();
  } catch (const YAML::BadConversion&) {
    fail(node, key, "must be a number, not '" + node.Scalar() + "'");
  }
  if (!std::isfinite(value)) fail(node, key, "must be finite");
  return value;
}

double YamlReader::positive(const YAML::Node& node, const std::string& key) const {
  const double value = number(node, key);
  if (!(value > 0.0)) fail(node, key, "must be > 0");
  return value;
}

double YamlReader::non_negative(const YAML::Node& node, const std::string& key) const {
  const double value = number(node, key);
  if (value < 0.0) fail(node, key, "must be >= 0");
  return value;
}

int YamlReader::positive_int(const YAML::Node& node, const std::string& key) const {
  const double value = number(node, key);
  if (value < 1.0 || value > 1e7 || value != std::floor(value)) fail(node, key, "must be a whole number from 1 to 10000000");
  return static_cast<int>(value);
}

std::uint64_t YamlReader::seed(const YAML::Node& node, const std::string& key) const {
  const double value = number(node, key);
  if (value < 0.0 || value > 4294967295.0 || value != std::floor(value))
    fail(node, key, "must be a whole number from 0 to 4294967295");
  return static_cast<std::uint64_t>(value);
}

bool YamlReader::boolean(const YAML::Node& node, const std::string& key) const {
  if (!node.IsScalar()) fail(node, key, "must be true or false");
  try {
    return node.as<bool>();
  } catch (const YAML::BadConversion&) {
    fail(node, key, "must be true or false, not '" + node.Scalar() + "'");
  }
}

std::string YamlReader::text(const YAML::Node& node, const std::string& key) const {
  if (!node.IsScalar()) fail(node, key, "must be a string");
  return node.Scalar();
}

std::string YamlReader::choice(const YAML::Node& node, const std::string& key,
                               const std::vector<std::string>& allowed) const {
  const std::string value = text(node, key);
  for (const std::string& a : allowed) {
    if (a == value) return value;
  }
  std::string list;
  for (const std::string& a : allowed) list += (list.empty() ? "" : ", ") + a;
  fail(node, key, "'" + value + "' is not one of " + list);
}

std::vector<std::string> YamlReader::choices(const YAML::Node& node, const std::string& key,
                                             const std::vector<std::string>& allowed) const {
  if (node.IsScalar() && node.Scalar() == "all") return allowed;
  if (!node.IsSequence() || node.size() == 0) fail(node, key, "must be a non-empty list (or 'all')");
  std::vector<std::string> out;
  for (std::size_t i = 0; i < node.size(); ++i) {
    const std::string item = key + "[" + std::to_string(i) + "]";
    const std::string value = choice(node[i], item, allowed);
    for (const std::string& seen : out) {
      if (seen == value) fail(node[i], item, "'" + value + "' is listed twice");
    }
    out.push_back(value);
  }
  return out;
}

YAML::Node load_yaml_file(const std::string& path) {
  try {
    return YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    throw ConfigError(path + ": cannot read it");
  } catch (const YAML::ParserException& error) {
    throw ConfigError(path + ": line " + std::to_string(error.mark.line + 1) + ": not valid YAML: " + error.msg);
  }
}

}  // namespace handrig::rig_support
