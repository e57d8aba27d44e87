#pragma once
// The configuration of `rig emulate` (docs/emulator.md "Configuration"), read from YAML in this
// one place into the emulator's typed structs. Every error names the key that is wrong, as a
// path from the document's root ("faults.schedule[2].kind: unknown fault kind 'melt'").

#include <filesystem>
#include <string>
#include <vector>

#include "handrig/emulator/hand_emulator.hpp"

namespace handrig::rig_emulate {

struct EmulateConfig {
  emulator::EmulatorConfig emulator{};
  /// SocketCAN interface names: one (one_bus) or three (bus_per_finger); `--iface` overrides.
  std::vector<std::string> interfaces{};
};

/// Parses a configuration document. Throws std::invalid_argument naming the key at fault;
/// `source` (a file name) prefixes the message. A non-empty `interfaces_override` (`--iface`)
/// replaces bus.interfaces, whose own count is then not checked; the override's is.
EmulateConfig parse_emulate_config(const std::string& yaml_text, const std::string& source = "config",
                                   const std::vector<std::string>& interfaces_override = {});
/// Reads and parses a file; throws std::invalid_argument (also if it cannot be read).
EmulateConfig load_emulate_config(const std::filesystem::path& path,
                                  const std::vector<std::string>& interfaces_override = {});

}  // namespace handrig::rig_emulate
