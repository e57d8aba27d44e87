#pragma once
// Reading the rig's YAML files (experiments, the emulator's configuration) so that every error
// names where it is: a mapping node with its dotted path ("controller.compliance"), which refuses
// keys it does not know and values of the wrong kind, with a message naming the key.

#include <yaml-cpp/yaml.h>

#include <array>
#include <cmath>
#include <cstddef>
#include <initializer_list>
#include <string>
#include <vector>

namespace handrig::rig_support {

/// Throws std::invalid_argument "<where>: <what>".
[[noreturn]] void yaml_fail(const std::string& where, const std::string& what);
/// "where.key", or "key" at the top.
[[nodiscard]] std::string yaml_join(const std::string& where, const std::string& key);
/// A node as text for a message (its scalar, or its YAML).
[[nodiscard]] std::string yaml_text(const YAML::Node& node);

class YamlMap {
 public:
  /// Throws unless `node` is a mapping whose keys are all in `keys`.
  YamlMap(const YAML::Node& node, std::string where, std::initializer_list<const char*> keys);

  [[nodiscard]] bool has(const char* key) const { return static_cast<bool>(node_[key]); }
  [[nodiscard]] YAML::Node get(const char* key) const { return node_[key]; }
  [[nodiscard]] std::string path(const char* key) const { return yaml_join(where_, key); }
  [[nodiscard]] const std::string& where() const { return where_; }

  /// The value at `key` as T, `fallback` if absent; throws naming the key if it is not a T.
  template <typename T>
  T read(const char* key, T fallback) const {
    const YAML::Node v = node_[key];
    if (!v) return fallback;
    try {
      return v.as<T>();
    } catch (const YAML::Exception&) {
      yaml_fail(path(key), "bad value '" + yaml_text(v) + "'");
    }
  }
  [[nodiscard]] double positive(const char* key, double fallback) const;
  [[nodiscard]] double non_negative(const char* key, double fallback) const;
  /// `node` must be a list of `n` finite numbers; `where` names it in errors.
  [[nodiscard]] static std::vector<double> numbers(const YAML::Node& node, const std::string& where, std::size_t n);
  /// The list of `n` finite numbers at `key` (required).
  [[nodiscard]] std::vector<double> vector(const char* key, std::size_t n) const {
    return numbers(node_[key], path(key), n);
  }
  /// The list of N finite numbers at `key`, `fallback` if absent.
  template <std::size_t N>
  std::array<double, N> vector(const char* key, std::array<double, N> fallback) const {
    if (!node_[key]) return fallback;
    const std::vector<double> values{numbers(node_[key], path(key), N)};
    std::array<double, N> out{};
    for (std::size_t i = 0; i < N; ++i) out[i] = values[i];
    return out;
  }

 private:
  YAML::Node node_;
  std::string where_;
};

}  // namespace handrig::rig_support
