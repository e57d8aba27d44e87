#include "handrig/emulator/faults.hpp"

#include <charconv>
#include <cmath>

namespace handrig::emulator {

namespace {

struct KindName {
  FaultKind kind;
  std::string_view name;
};
constexpr std::array<KindName, 11> kKindNames{{
    {FaultKind::silent, "silent"},
    {FaultKind::late, "late"},
    {FaultKind::drop, "drop"},
    {FaultKind::duplicate, "duplicate"},
    {FaultKind::corrupt, "corrupt"},
    {FaultKind::babble, "babble"},
    {FaultKind::emcy, "emcy"},
    {FaultKind::stuck, "stuck"},
    {FaultKind::saturate, "saturate"},
    {FaultKind::bias, "bias"},
    {FaultKind::stop_following, "stop_following"},
}};

constexpr std::array<std::string_view, 9> kDeviceNames{"joint0", "joint1", "joint2", "ft0",     "ft1",
                                                       "ft2",    "tactile0", "tactile1", "tactile2"};

std::string_view trim(std::string_view s) noexcept {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t' || s.front() == '\r')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

/// Next whitespace-separated word of `rest` (removed from it); empty at the end.
std::string_view next_word(std::string_view& rest) noexcept {
  rest = trim(rest);
  std::size_t end = 0;
  while (end < rest.size() && rest[end] != ' ' && rest[end] != '\t') ++end;
  const std::string_view word = rest.substr(0, end);
  rest.remove_prefix(end);
  return word;
}

bool parse_u64(std::string_view text, std::uint64_t& out) noexcept {
  int base = 10;
  if (text.size() > 2 && text[0] == '0' && (text[1] == 'x' || text[1] == 'X')) {
    base = 16;
    text.remove_prefix(2);
  }
  if (text.empty()) return false;
  std::uint64_t value = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value, base);
  if (ec != std::errc{} || end != text.data() + text.size()) return false;
  out = value;
  return true;
}

bool parse_double(std::string_view text, double& out) noexcept {
  if (text.empty()) return false;
  double value = 0.0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec != std::errc{} || end != text.data() + text.size() || !std::isfinite(value)) return false;
  out = value;
  return true;
}

CommandParseResult fail(const char* error, std::string_view word) noexcept {
  return {.ok = false, .error = error, .word = word};
}

}  // namespace

std::string_view to_string(FaultKind kind) noexcept {
  for (const KindName& k : kKindNames) {
    if (k.kind == kind) return k.name;
  }
  return "invalid";
}

std::string_view to_string(CorruptMode mode) noexcept {
  return mode == CorruptMode::length ? "length" : "payload";
}

std::string_view device_name(DeviceRef device) noexcept {
  const std::size_t index = static_cast<std::size_t>(device.kind) * 3U + device.finger;
  return index < kDeviceNames.size() && device.finger < 3 ? kDeviceNames[index] : "invalid";
}

bool parse_device(std::string_view name, DeviceRef& out) noexcept {
  for (std::size_t i = 0; i < kDeviceNames.size(); ++i) {
    if (kDeviceNames[i] == name) {
      out = {.kind = static_cast<DeviceKind>(i / 3U), .finger = static_cast<std::uint8_t>(i % 3U)};
      return true;
    }
  }
  return false;
}

bool parse_fault_kind(std::string_view name, FaultKind& out) noexcept {
  for (const KindName& k : kKindNames) {
    if (k.name == name) {
      out = k.kind;
      return true;
    }
  }
  return false;
}

bool parse_corrupt_mode(std::string_view name, CorruptMode& out) noexcept {
  if (name == "length") {
    out = CorruptMode::length;
  } else if (name == "payload") {
    out = CorruptMode::payload;
  } else {
    return false;
  }
  return true;
}

const char* validate(const FaultSpec& spec) noexcept {
  if (spec.device.finger > 2) return "device: finger must be 0..2";
  if (!(spec.fraction >= 0.0 && spec.fraction <= 1.0)) return "fraction: must be within 0..1";
  if (spec.kind == FaultKind::late && (spec.late_cycles == 0 || spec.late_cycles > 1000)) {
    return "cycles: a late fault delays by 1..1000 cycles";
  }
  if (spec.kind == FaultKind::babble) {
    if (spec.babble_id > 0x7FF) return "id: must be an 11-bit identifier";
    if (spec.babble_frames_per_cycle == 0 || spec.babble_frames_per_cycle > kMaxBabbleFramesPerCycle) {
      return "rate: frames per SYNC must be 1..1000";
    }
  }
  if (spec.axis < -1 || spec.axis > 5) return "axis: must be -1 (all) or 0..5";
  if (spec.joint < 0 || spec.joint > 5) return "joint: must be 0..5";
  for (double v : spec.values) {
    if (!std::isfinite(v)) return "values: must be finite";
  }
  const bool sensor_kind = spec.kind == FaultKind::stuck || spec.kind == FaultKind::saturate ||
                           spec.kind == FaultKind::bias;
  if (sensor_kind && spec.device.kind == DeviceKind::joint_controller) {
    return "kind: stuck, saturate and bias apply to ft and tactile devices";
  }
  if (spec.kind == FaultKind::stop_following && spec.device.kind != DeviceKind::joint_controller) {
    return "kind: stop_following applies to joint devices";
  }
  return nullptr;
}

CommandParseResult parse_fault_command(std::string_view line, FaultCommand& out) noexcept {
  out = FaultCommand{};
  std::string_view rest = trim(line);
  if (rest.empty() || rest.front() == '#') return {.ok = true};
  const std::string_view verb = next_word(rest);
  if (verb == "clear") {
    const std::string_view target = next_word(rest);
    if (target == "all") {
      out.kind = CommandKind::clear_all;
    } else {
      if (!parse_device(target, out.spec.device)) return fail("unknown device (joint0..2, ft0..2, tactile0..2, all)", target);
      out.kind = CommandKind::clear_device;
      const std::string_view kind = next_word(rest);
      if (!kind.empty()) {
        if (!parse_fault_kind(kind, out.spec.kind)) return fail("unknown fault kind", kind);
        out.has_kind = true;
      }
    }
    const std::string_view extra = next_word(rest);
    if (!extra.empty()) return fail("unexpected word", extra);
    return {.ok = true};
  }
  if (verb != "fault") return fail("unknown command (fault, clear)", verb);
  FaultSpec& spec = out.spec;
  const std::string_view device = next_word(rest);
  if (!parse_device(device, spec.device)) return fail("unknown device (joint0..2, ft0..2, tactile0..2)", device);
  const std::string_view kind = next_word(rest);
  if (!parse_fault_kind(kind, spec.kind)) return fail("unknown fault kind", kind);
  out.has_kind = true;
  for (std::string_view word = next_word(rest); !word.empty(); word = next_word(rest)) {
    const std::size_t eq = word.find('=');
    if (eq == std::string_view::npos) return fail("expected key=value", word);
    const std::string_view key = word.substr(0, eq);
    const std::string_view value = word.substr(eq + 1);
    std::uint64_t u = 0;
    double d = 0.0;
    if (key == "for") {
      if (!parse_u64(value, spec.duration_cycles)) return fail("for: expected a number of cycles", word);
    } else if (key == "at") {
      if (!parse_u64(value, spec.start_cycle)) return fail("at: expected a cycle number", word);
    } else if (key == "cycles") {
      if (!parse_u64(value, u) || u == 0 || u > 1000) return fail("cycles: expected 1..1000", word);
      spec.late_cycles = static_cast<std::uint32_t>(u);
    } else if (key == "fraction") {
      if (!parse_double(value, spec.fraction)) return fail("fraction: expected a number in 0..1", word);
    } else if (key == "mode") {
      if (!parse_corrupt_mode(value, spec.corrupt_mode)) return fail("mode: expected length or payload", word);
    } else if (key == "id") {
      if (!parse_u64(value, u) || u > 0x7FF) return fail("id: expected an 11-bit identifier", word);
      spec.babble_id = static_cast<std::uint32_t>(u);
    } else if (key == "rate") {
      if (!parse_u64(value, u) || u == 0 || u > kMaxBabbleFramesPerCycle) return fail("rate: expected 1..1000", word);
      spec.babble_frames_per_cycle = static_cast<std::uint32_t>(u);
    } else if (key == "code") {
      if (!parse_u64(value, u) || u > 0xFFFF) return fail("code: expected a 16-bit EMCY code", word);
      spec.emcy_code = static_cast<std::uint16_t>(u);
    } else if (key == "axis") {
      if (!parse_u64(value, u) || u > 5) return fail("axis: expected 0..5", word);
      spec.axis = static_cast<int>(u);
    } else if (key == "joint") {
      if (!parse_u64(value, u) || u > 5) return fail("joint: expected 0..5", word);
      spec.joint = static_cast<int>(u);
    } else {
      constexpr std::array<std::string_view, 7> kValueKeys{"fx", "fy", "fz", "tx", "ty", "tz", "value"};
      std::size_t index = kValueKeys.size();
      for (std::size_t i = 0; i < kValueKeys.size(); ++i) {
        if (kValueKeys[i] == key) index = i;
      }
      if (index == kValueKeys.size()) return fail("unknown key", word);
      if (!parse_double(value, d)) return fail("expected a number", word);
      spec.values[index == 6 ? 0 : index] = d;
      spec.values_given = true;
    }
  }
  if (const char* error = validate(spec)) return fail(error, device);
  out.kind = CommandKind::fault;
  return {.ok = true};
}

}  // namespace handrig::emulator
