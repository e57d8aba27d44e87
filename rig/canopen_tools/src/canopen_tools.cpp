#include "handrig/rig_canopen_tools/canopen_tools.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <charconv>
#include <cstdio>
#include <limits>

#include "handrig/canopen/sdo_client.hpp"
#include "handrig/nodes/sdo_requester.hpp"

namespace handrig::rig_canopen_tools {
namespace {

using Clock = std::chrono::steady_clock;

std::string quoted(std::string_view text) { return "'" + std::string{text} + "'"; }

// A non-negative number in decimal or, with 0x, hex; nullopt if the text is not one (or does
// not fit 64 bits).
std::optional<std::uint64_t> parse_number(std::string_view text) {
  int base = 10;
  if (text.size() > 2 && text[0] == '0' && (text[1] == 'x' || text[1] == 'X')) {
    text.remove_prefix(2);
    base = 16;
  }
  if (text.empty()) return std::nullopt;
  std::uint64_t value = 0;
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value, base);
  if (error != std::errc{} || end != text.data() + text.size()) return std::nullopt;
  return value;
}

std::string hex(std::uint64_t value, int digits) {
  char text[24];
  std::snprintf(text, sizeof text, "0x%0*llX", digits, static_cast<unsigned long long>(value));
  return text;
}

std::uint32_t little_endian(std::span<const std::uint8_t> bytes) {
  std::uint32_t value = 0;
  for (std::size_t i = 0; i < bytes.size() && i < 4; ++i) value |= std::uint32_t{bytes[i]} << (8U * i);
  return value;
}

std::uint32_t size_of(ValueType type) {
  switch (type) {
    case ValueType::u8:
    case ValueType::i8: return 1;
    case ValueType::u16:
    case ValueType::i16: return 2;
    case ValueType::u32:
    case ValueType::i32: return 4;
    case ValueType::string:
    case ValueType::bytes: return 0;
  }
  return 0;
}
bool is_signed(ValueType type) {
  return type == ValueType::i8 || type == ValueType::i16 || type == ValueType::i32;
}

std::string drop_nul_padding(std::span<const std::uint8_t> value) {
  std::string text(value.begin(), value.end());
  while (!text.empty() && text.back() == '\0') text.pop_back();
  return text;
}

const char* to_string(NmtAction action) {
  switch (action) {
    case NmtAction::start: return "start";
    case NmtAction::stop: return "stop";
    case NmtAction::pre_operational: return "pre-operational";
    case NmtAction::reset: return "reset";
    case NmtAction::reset_communication: return "reset-communication";
  }
  return "?";
}

std::string channel_failure(const can::Channel& channel, const std::error_code& error) {
  return "CAN channel " + std::string{channel.name()} + ": " + error.message();
}

/// Receives until `deadline`, handing each frame or bus event to `on_received`, which returns
/// true to stop. A timeout is the normal end ({}); a channel error is returned.
template <typename OnReceived>
std::error_code receive_until(can::Channel& channel, Clock::time_point deadline, OnReceived&& on_received) {
  for (;;) {
    const auto remaining = std::chrono::nanoseconds{deadline - Clock::now()};
    if (remaining <= std::chrono::nanoseconds::zero()) return {};
    can::Received received{};
    const std::error_code error = channel.receive(received, remaining);
    if (error == std::errc::timed_out) return {};
    if (error) return error;
    if (on_received(received)) return {};
  }
}

}  // namespace

// ---- Arguments ---------------------------------------------------------------------------

std::uint8_t parse_node(std::string_view text, bool allow_all) {
  const std::optional<std::uint64_t> value = parse_number(text);
  const std::uint64_t low = allow_all ? 0 : 1;
  if (!value || *value < low || *value > canopen::kMaxNodeId) {
    throw ArgumentError("NODE: " + quoted(text) + " is not a node id (" +
                        (allow_all ? "0..127, decimal or 0x hex, 0 = all nodes"
                                   : "1..127, decimal or 0x hex") +
                        ")");
  }
  return static_cast<std::uint8_t>(*value);
}

canopen::SdoMultiplexer parse_multiplexer(std::string_view text) {
  const std::size_t colon = text.find(':');
  std::string_view index = text.substr(0, colon);
  const std::string_view whole_index = index;
  if (index.size() > 2 && index[0] == '0' && (index[1] == 'x' || index[1] == 'X')) index.remove_prefix(2);
  std::uint32_t index_value = 0;
  const auto [end, error] =
      std::from_chars(index.data(), index.data() + index.size(), index_value, 16);
  if (index.empty() || index.size() > 4 || error != std::errc{} ||
      end != index.data() + index.size()) {
    throw ArgumentError("INDEX: " + quoted(whole_index) +
                        " is not an object index (hexadecimal 0..FFFF, e.g. 0x1018 or 1018)");
  }
  canopen::SdoMultiplexer multiplexer{static_cast<std::uint16_t>(index_value), 0};
  if (colon != std::string_view::npos) {
    const std::string_view sub = text.substr(colon + 1);
    const std::optional<std::uint64_t> sub_value = parse_number(sub);
    if (!sub_value || *sub_value > 255) {
      throw ArgumentError("SUB: " + quoted(sub) + " is not a sub-index (0..255, decimal or 0x hex)");
    }
    multiplexer.sub_index = static_cast<std::uint8_t>(*sub_value);
  }
  return multiplexer;
}

ValueType parse_value_type(std::string_view text) {
  static constexpr std::array<std::pair<std::string_view, ValueType>, 8> kTypes{{
      {"u8", ValueType::u8},   {"u16", ValueType::u16}, {"u32", ValueType::u32},
      {"i8", ValueType::i8},   {"i16", ValueType::i16}, {"i32", ValueType::i32},
      {"string", ValueType::string}, {"bytes", ValueType::bytes},
  }};
  for (const auto& [name, type] : kTypes) {
    if (text == name) return type;
  }
  throw ArgumentError("--type: " + quoted(text) + " is not one of u8, u16, u32, i8, i16, i32, string, bytes");
}

const char* to_string(ValueType type) noexcept {
  switch (type) {
    case ValueType::u8: return "u8";
    case ValueType::u16: return "u16";
    case ValueType::u32: return "u32";
    case ValueType::i8: return "i8";
    case ValueType::i16: return "i16";
    case ValueType::i32: return "i32";
    case ValueType::string: return "string";
    case ValueType::bytes: return "bytes";
  }
  return "?";
}

std::vector<std::uint8_t> encode_value(ValueType type, std::string_view text) {
  if (type == ValueType::string) {
    if (text.empty()) throw ArgumentError("VALUE: an empty string cannot be written (SDO writes 1 byte at least)");
    return std::vector<std::uint8_t>(text.begin(), text.end());
  }
  if (type == ValueType::bytes) {
    std::vector<std::uint8_t> bytes;
    std::string_view rest = text;
    if (rest.size() > 2 && rest[0] == '0' && (rest[1] == 'x' || rest[1] == 'X')) rest.remove_prefix(2);
    std::string digits;
    for (const char c : rest) {
      if (c == ' ' || c == ':' || c == '-') continue;
      if (std::isxdigit(static_cast<unsigned char>(c)) == 0) {
        throw ArgumentError("VALUE: " + quoted(text) + " is not hex bytes (e.g. \"01 02 ff\" or 0102ff)");
      }
      digits.push_back(c);
    }
    if (digits.empty() || digits.size() % 2 != 0) {
      throw ArgumentError("VALUE: " + quoted(text) + " is not a whole number of hex bytes (two digits each, 1 byte at least)");
    }
    for (std::size_t i = 0; i < digits.size(); i += 2) {
      bytes.push_back(static_cast<std::uint8_t>(std::stoul(digits.substr(i, 2), nullptr, 16)));
    }
    return bytes;
  }
  const std::uint32_t size = size_of(type);
  const unsigned bits = 8U * size;
  std::int64_t min = 0;
  std::int64_t max = static_cast<std::int64_t>((std::uint64_t{1} << bits) - 1U);
  if (is_signed(type)) {
    min = -(std::int64_t{1} << (bits - 1U));
    max = (std::int64_t{1} << (bits - 1U)) - 1;
  }
  const std::string range = std::string{"the range of "} + to_string(type) + " (" +
                            std::to_string(min) + ".." + std::to_string(max) + ")";
  std::string_view digits = text;
  bool negative = false;
  if (is_signed(type) && !digits.empty() && (digits[0] == '-' || digits[0] == '+')) {
    negative = digits[0] == '-';
    digits.remove_prefix(1);
  }
  const std::optional<std::uint64_t> magnitude = parse_number(digits);
  if (!magnitude) {
    throw ArgumentError("VALUE: " + quoted(text) + " is not a" + (is_signed(type) ? "n integer" : " non-negative integer") +
                        " (decimal or 0x hex) for " + to_string(type));
  }
  // Every type here has at most 32 bits, so a magnitude within 2^32 fits in int64 with its sign.
  if (*magnitude > (std::uint64_t{1} << 32U)) throw ArgumentError("VALUE: " + quoted(text) + " is out of " + range);
  const std::int64_t number = negative ? -static_cast<std::int64_t>(*magnitude) : static_cast<std::int64_t>(*magnitude);
  if (number < min || number > max) throw ArgumentError("VALUE: " + quoted(text) + " is out of " + range);
  const auto raw = static_cast<std::uint64_t>(number);  // two's complement for the negative ones
  std::vector<std::uint8_t> bytes(size);
  for (std::uint32_t i = 0; i < size; ++i) bytes[i] = static_cast<std::uint8_t>(raw >> (8U * i));
  return bytes;
}

std::chrono::milliseconds parse_timeout_ms(std::string_view text) {
  const std::optional<std::uint64_t> value = parse_number(text);
  if (!value || *value < 1 || *value > 600000) {
    throw ArgumentError("--timeout-ms: " + quoted(text) + " is not a time in milliseconds (1..600000)");
  }
  return std::chrono::milliseconds{static_cast<std::int64_t>(*value)};
}

NmtAction parse_nmt_action(std::string_view text) {
  for (const NmtAction action : {NmtAction::start, NmtAction::stop, NmtAction::pre_operational,
                                 NmtAction::reset, NmtAction::reset_communication}) {
    if (text == to_string(action)) return action;
  }
  throw ArgumentError("COMMAND: " + quoted(text) +
                      " is not one of start, stop, pre-operational, reset, reset-communication");
}

canopen::NmtCommand nmt_command(NmtAction action) noexcept {
  switch (action) {
    case NmtAction::start: return canopen::NmtCommand::start_remote_node;
    case NmtAction::stop: return canopen::NmtCommand::stop_remote_node;
    case NmtAction::pre_operational: return canopen::NmtCommand::enter_pre_operational;
    case NmtAction::reset: return canopen::NmtCommand::reset_node;
    case NmtAction::reset_communication: return canopen::NmtCommand::reset_communication;
  }
  return canopen::NmtCommand::enter_pre_operational;
}

canopen::NmtState expected_state(NmtAction action) noexcept {
  return canopen::next_nmt_state(canopen::NmtState::pre_operational, nmt_command(action));
}

// ---- Formatting --------------------------------------------------------------------------

std::string format_node(std::uint8_t node) { return hex(node, 2); }

std::string format_multiplexer(canopen::SdoMultiplexer multiplexer) {
  return hex(multiplexer.index, 4) + ":" + std::to_string(multiplexer.sub_index);
}

std::string format_nmt_state(canopen::NmtState state) {
  switch (state) {
    case canopen::NmtState::boot_up: return "boot-up";
    case canopen::NmtState::stopped: return "stopped";
    case canopen::NmtState::operational: return "operational";
    case canopen::NmtState::pre_operational: return "pre-operational";
  }
  return "state " + hex(static_cast<std::uint8_t>(state), 2);
}

std::string format_hex(std::span<const std::uint8_t> bytes) {
  if (bytes.empty()) return "(0 bytes)";
  std::string text;
  char byte[4];
  for (const std::uint8_t b : bytes) {
    std::snprintf(byte, sizeof byte, "%02x", b);
    if (!text.empty()) text += ' ';
    text += byte;
  }
  return text;
}

std::string format_value(std::optional<ValueType> type, std::span<const std::uint8_t> value) {
  if (!type) {
    std::string text = format_hex(value);
    if (value.size() == 1 || value.size() == 2 || value.size() == 4) {
      const std::uint32_t number = little_endian(value);
      text += " = " + hex(number, static_cast<int>(2 * value.size())) + " = " + std::to_string(number);
    }
    return text;
  }
  if (*type == ValueType::string) return drop_nul_padding(value);
  if (*type == ValueType::bytes) return format_hex(value);
  const std::uint32_t size = size_of(*type);
  if (value.size() != size) {
    throw std::runtime_error("the value has " + std::to_string(value.size()) + " bytes, a " +
                             to_string(*type) + " has " + std::to_string(size) + " (" +
                             format_hex(value) + ")");
  }
  const std::uint32_t raw = little_endian(value);
  if (is_signed(*type)) {
    const unsigned bits = 8U * size;
    const std::uint64_t sign = std::uint64_t{1} << (bits - 1U);
    const auto number = static_cast<std::int64_t>((std::uint64_t{raw} ^ sign) - sign);
    return std::to_string(number);
  }
  return std::to_string(raw) + " (" + hex(raw, static_cast<int>(2 * size)) + ")";
}

std::string format_scan_line(const ScanEntry& entry) {
  const auto field = [](const char* name, const std::optional<std::uint32_t>& value) {
    return std::string{name} + " " + (value ? hex(*value, 8) : std::string{"-"});
  };
  std::string line = "node " + format_node(entry.node) + ": " + field("device type", entry.device_type) +
                     ", " + field("vendor", entry.vendor_id) + ", " + field("product", entry.product_code) +
                     ", " + field("revision", entry.revision) + ", " + field("serial", entry.serial);
  if (entry.device_name) line += ", name \"" + *entry.device_name + "\"";
  return line;
}

// ---- The tools ---------------------------------------------------------------------------

int sdo_read(can::Channel& channel, std::uint8_t node, canopen::SdoMultiplexer multiplexer,
             std::optional<ValueType> type, std::chrono::milliseconds timeout, std::ostream& out,
             std::ostream& err) {
  nodes::SdoRequester requester{channel, timeout, kMaxToolValue};
  std::vector<std::uint8_t> value(kMaxToolValue);
  const nodes::SdoResult result = requester.upload(canopen::NodeId{node}, multiplexer, value);
  const std::string where = "rig sdo: node " + format_node(node) + ": " + format_multiplexer(multiplexer) + ": ";
  if (!result.ok()) {
    err << where
        << (result.timed_out ? "no response within " + std::to_string(timeout.count()) + " ms"
                             : result.describe())
        << "\n";
    return kExitFailed;
  }
  try {
    out << format_value(type, std::span<const std::uint8_t>{value.data(), result.length}) << "\n";
  } catch (const std::runtime_error& error) {
    err << where << error.what() << "\n";
    return kExitFailed;
  }
  return kExitOk;
}

int sdo_write(can::Channel& channel, std::uint8_t node, canopen::SdoMultiplexer multiplexer,
              std::span<const std::uint8_t> value, std::chrono::milliseconds timeout,
              std::ostream& out, std::ostream& err) {
  nodes::SdoRequester requester{channel, timeout, kMaxToolValue};
  const std::string where = "node " + format_node(node) + ": " + format_multiplexer(multiplexer) + ": ";
  const nodes::SdoResult result = requester.download(canopen::NodeId{node}, multiplexer, value);
  if (!result.ok()) {
    err << "rig sdo: " << where
        << (result.timed_out ? "no response within " + std::to_string(timeout.count()) + " ms"
                             : result.describe())
        << "\n";
    return kExitFailed;
  }
  out << where << "written, " << value.size() << (value.size() == 1 ? " byte" : " bytes") << "\n";
  return kExitOk;
}

int nmt(can::Channel& channel, NmtAction action, std::uint8_t node, std::chrono::milliseconds timeout,
        std::ostream& out, std::ostream& err) {
  can::Frame frame{};
  if (canopen::encode_nmt({nmt_command(action), node}, frame) != canopen::CodecStatus::ok) {
    err << "rig nmt: cannot encode the NMT command for node " << format_node(node) << "\n";
    return kExitFailed;
  }
  if (const std::error_code error = channel.send(frame)) {
    err << "rig nmt: " << channel_failure(channel, error) << "\n";
    return kExitFailed;
  }
  if (node == canopen::kNmtAllNodes) {
    out << "sent " << to_string(action) << " to all nodes\n";
    return kExitOk;
  }
  const canopen::NmtState expected = expected_state(action);
  std::optional<canopen::NmtState> last_seen;
  bool confirmed = false;
  const std::error_code error = receive_until(channel, Clock::now() + timeout, [&](const can::Received& received) {
    canopen::HeartbeatMessage heartbeat{};
    if (received.kind != can::Received::Kind::frame ||
        canopen::decode_heartbeat(received.frame, heartbeat) != canopen::CodecStatus::ok ||
        heartbeat.producer.value != node) {
      return false;
    }
    last_seen = heartbeat.state;
    // A heartbeat sent before the node acted still shows the old state: wait on.
    confirmed = heartbeat.state == expected;
    return confirmed;
  });
  if (error) {
    err << "rig nmt: " << channel_failure(channel, error) << "\n";
    return kExitFailed;
  }
  if (confirmed) {
    out << "node " << format_node(node) << ": " << format_nmt_state(expected) << "\n";
    return kExitOk;
  }
  err << "rig nmt: node " << format_node(node) << ": no "
      << (expected == canopen::NmtState::boot_up ? "boot-up message"
                                                 : "heartbeat showing " + format_nmt_state(expected))
      << " within " << timeout.count() << " ms";
  if (last_seen) err << " (last heartbeat: " << format_nmt_state(*last_seen) << ")";
  err << "\n";
  return kExitFailed;
}

int scan(can::Channel& channel, std::chrono::milliseconds timeout, std::ostream& out,
         std::ostream& err, std::vector<ScanEntry>* found) {
  constexpr canopen::SdoMultiplexer kDeviceType{0x1000, 0};
  // One client per node: the 127 uploads run at once, each on its own COB-IDs.
  std::vector<canopen::SdoClient> clients;
  clients.reserve(canopen::kMaxNodeId);
  for (std::uint8_t node = 1; node <= canopen::kMaxNodeId; ++node) {
    clients.emplace_back(4);  // 0x1000 is an unsigned32
    can::Frame request{};
    (void)clients.back().start_upload(canopen::NodeId{node}, kDeviceType, request);
    if (const std::error_code error = channel.send(request)) {
      err << "rig scan: " << channel_failure(channel, error) << "\n";
      return kExitFailed;
    }
  }
  std::array<std::optional<ScanEntry>, canopen::kMaxNodeId + 1> answered{};
  const std::error_code error = receive_until(channel, Clock::now() + timeout, [&](const can::Received& received) {
    if (received.kind != can::Received::Kind::frame || received.frame.extended) return false;
    const std::uint32_t id = received.frame.id;
    if ((id & canopen::kFunctionCodeMask) != static_cast<std::uint32_t>(canopen::FunctionCode::sdo_tx)) return false;
    const auto node = static_cast<std::uint8_t>(id & canopen::kNodeIdMask);
    if (node == 0) return false;
    canopen::SdoClient& client = clients[node - 1U];
    can::Frame request{};
    const canopen::SdoClientStep step = client.on_response(received.frame, request);
    if (step.outcome == canopen::SdoClientOutcome::ignored) return false;
    // Any answer, an abort included, says a node is there.
    ScanEntry entry{};
    entry.node = node;
    if (step.outcome == canopen::SdoClientOutcome::completed) entry.device_type = little_endian(client.value());
    if (step.has_request()) (void)channel.send(request);  // the client's abort
    answered[node] = entry;
    return false;  // every answer within the timeout counts
  });
  if (error) {
    err << "rig scan: " << channel_failure(channel, error) << "\n";
    return kExitFailed;
  }
  for (canopen::SdoClient& client : clients) client.reset();  // nodes that are not there

  nodes::SdoRequester requester{channel, timeout, kMaxToolValue};
  const auto read_u32 = [&requester](std::uint8_t node, canopen::SdoMultiplexer multiplexer) -> std::optional<std::uint32_t> {
    std::array<std::uint8_t, 4> bytes{};
    const nodes::SdoResult result = requester.upload(canopen::NodeId{node}, multiplexer, bytes);
    if (!result.ok() || result.length == 0) return std::nullopt;
    return little_endian(std::span<const std::uint8_t>{bytes.data(), result.length});
  };
  std::vector<std::uint8_t> name(kMaxToolValue);
  int count = 0;
  for (std::uint8_t node = 1; node <= canopen::kMaxNodeId; ++node) {
    if (!answered[node]) continue;
    ScanEntry& entry = *answered[node];
    entry.vendor_id = read_u32(node, {0x1018, 1});
    entry.product_code = read_u32(node, {0x1018, 2});
    entry.revision = read_u32(node, {0x1018, 3});
    entry.serial = read_u32(node, {0x1018, 4});
    const nodes::SdoResult result = requester.upload(canopen::NodeId{node}, {0x1008, 0}, name);
    if (result.ok()) entry.device_name = drop_nul_padding(std::span<const std::uint8_t>{name.data(), result.length});
    out << format_scan_line(entry) << "\n";
    if (found != nullptr) found->push_back(entry);
    ++count;
  }
  if (count == 0) {
    err << "rig scan: no node answered within " << timeout.count() << " ms\n";
    return kExitFailed;
  }
  return kExitOk;
}

}  // namespace handrig::rig_canopen_tools
