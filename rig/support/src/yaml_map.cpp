#include "handrig/rig_support/yaml_map.hpp"

#include <algorithm>
#include <sstream>
#include <vector>
#include <stdexcept>

namespace handrig::rig_support {

void yaml_fail(const std::string& where, const std::string& what) { throw std::invalid_argument{where + ": " + what}; }

std::string yaml_join(const std::string& where, const std::string& key) {
  return where.empty() ? key : where + "." + key;
}

std::string yaml_text(const YAML::Node& node) {
  if (node.IsScalar()) return node.Scalar();
  std::ostringstream s;
  s << node;
  return s.str();
}

YamlMap::YamlMap(const YAML::Node& node, std::string where, std::initializer_list<const char*> keys)
    : node_{node}, where_{std::move(where)} {
  if (!node_.IsMap()) yaml_fail(where_.empty() ? "the document" : where_, "expected a mapping");
  std::vector<std::string> seen;
  for (const auto& item : node_) {
    const std::string key = item.first.as<std::string>();
    // yaml-cpp keeps both entries of a repeated key and lookups find the first.
    if (std::find(seen.begin(), seen.end(), key) != seen.end()) {
      yaml_fail(yaml_join(where_, key), "duplicate key (each key may appear once)");
    }
    seen.push_back(key);
    bool known = false;
    for (const char* k : keys) known = known || key == k;
    if (!known) {
      std::string list;
      for (const char* k : keys) list += (list.empty() ? "" : ", ") + std::string{k};
      yaml_fail(yaml_join(where_, key), "unknown key (expected one of: " + list + ")");
    }
  }
}

double YamlMap::positive(const char* key, double fallback) const {
  const double v = read<double>(key, fallback);
  if (!(v > 0.0) || !std::isfinite(v)) yaml_fail(path(key), "must be a positive number");
  return v;
}

double YamlMap::non_negative(const char* key, double fallback) const {
  const double v = read<double>(key, fallback);
  if (!(v >= 0.0) || !std::isfinite(v)) yaml_fail(path(key), "must be a number >= 0");
  return v;
}

std::vector<double> YamlMap::numbers(const YAML::Node& v, const std::string& where, std::size_t n) {
  if (!v.IsSequence() || v.size() != n) yaml_fail(where, "expected a list of " + std::to_string(n) + " numbers");
  std::vector<double> out(n);
  for (std::size_t i = 0; i < n; ++i) {
    try {
      out[i] = v[i].as<double>();
    } catch (const YAML::Exception&) {
      yaml_fail(where + "[" + std::to_string(i) + "]", "not a number");
    }
    if (!std::isfinite(out[i])) yaml_fail(where + "[" + std::to_string(i) + "]", "not a finite number");
  }
  return out;
}

}  // namespace handrig::rig_support
