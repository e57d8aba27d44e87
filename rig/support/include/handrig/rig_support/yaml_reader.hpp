#pragma once
// Reading one YAML file's values so that every error names the file, the key (as a dotted path
// from the document's root) and its line: "lift.yaml: controller.phases.hold_s (line 31): must
// be >= 0". `rig run` reads its experiments with it (the optimizer's and the manipulation ones);
// YamlMap (yaml_map.hpp) is the same idea for readers that walk a mapping at a time.

#include <yaml-cpp/yaml.h>

#include <array>
#include <cstddef>
#include <cstdint>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

namespace handrig::rig_support {

/// A configuration error: the message names the file, the key and the line.
struct ConfigError : std::invalid_argument {
  using std::invalid_argument::invalid_argument;
};

class YamlReader {
 public:
  explicit YamlReader(std::string file) : file_(std::move(file)) {}

  /// Throws ConfigError "<file>: <key> (line N): <what>".
  [[noreturn]] void fail(const YAML::Node& node, const std::string& key, const std::string& what) const;
  /// `map` must be a mapping whose keys are all in `allowed` (the error lists them).
  void only_keys(const YAML::Node& map, const std::string& key, const std::set<std::string>& allowed) const;
  void mapping(const YAML::Node& map, const std::string& key) const;

  [[nodiscard]] double number(const YAML::Node& node, const std::string& key) const;  ///< finite
  [[nodiscard]] double positive(const YAML::Node& node, const std::string& key) const;
  [[nodiscard]] double non_negative(const YAML::Node& node, const std::string& key) const;
  /// A whole number from 1 to 10,000,000.
  [[nodiscard]] int positive_int(const YAML::Node& node, const std::string& key) const;
  /// A random generator's seed: a whole number from 0 to 4294967295.
  [[nodiscard]] std::uint64_t seed(const YAML::Node& node, const std::string& key) const;
  [[nodiscard]] bool boolean(const YAML::Node& node, const std::string& key) const;
  [[nodiscard]] std::string text(const YAML::Node& node, const std::string& key) const;
  /// One of `allowed`.
  [[nodiscard]] std::string choice(const YAML::Node& node, const std::string& key,
                                   const std::vector<std::string>& allowed) const;
  /// A non-empty list of distinct values of `allowed`, or the word `all`.
  [[nodiscard]] std::vector<std::string> choices(const YAML::Node& node, const std::string& key,
                                                 const std::vector<std::string>& allowed) const;
  /// A list of exactly N finite numbers; `what` describes it in the error.
  template <std::size_t N>
  [[nodiscard]] std::array<double, N> numbers(const YAML::Node& node, const std::string& key, const char* what) const {
    if (!node.IsSequence() || node.size() != N) fail(node, key, std::string("must be a list of ") + what);
    std::array<double, N> out{};
    for (std::size_t i = 0; i < N; ++i) out[i] = number(node[i], key + "[" + std::to_string(i) + "]");
    return out;
  }

 private:
  std::string file_;
};

/// Loads a YAML file; throws ConfigError naming the file (and the line of a syntax error).
YAML::Node load_yaml_file(const std::string& path);

}  // namespace handrig::rig_support
