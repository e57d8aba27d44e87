#pragma once
// The people's CANopen tools behind `rig sdo`, `rig nmt` and `rig scan` (docs/protocol.md
// "Tools"), apart from the command line and the socket: the argument parsers and the value
// formatting are plain functions, and each tool runs over any can::Channel, so tests drive them
// without a bus. rig/cli/canopen_command.cpp adds CLI11 and a SocketCanChannel.
//
// Errors: a bad argument throws ArgumentError naming the argument (the command exits 2);
// a tool returns its exit status (0 done, 1 the bus or the node said no or said nothing) and
// writes its result to `out`, its complaint to `err`, each line prefixed "rig sdo: " etc.

#include <chrono>
#include <cstdint>
#include <optional>
#include <ostream>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "handrig/can/channel.hpp"
#include "handrig/canopen/ids.hpp"
#include "handrig/canopen/nmt.hpp"
#include "handrig/canopen/sdo.hpp"

namespace handrig::rig_canopen_tools {

/// A command-line argument that cannot be used; what() names it ("NODE: ...").
class ArgumentError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

/// The exit statuses of the tools (as every rig command: 0, 1 failed, 2 bad usage).
inline constexpr int kExitOk = 0;
inline constexpr int kExitFailed = 1;
inline constexpr int kExitUsage = 2;

// ---- Arguments ---------------------------------------------------------------------------

/// NODE: decimal ("16") or 0x hex ("0x10"), 1..127; with `allow_all`, 0 too (NMT: all nodes).
/// Returns the node id as a byte (0 only with allow_all).
[[nodiscard]] std::uint8_t parse_node(std::string_view text, bool allow_all = false);
/// INDEX[:SUB]: INDEX is hexadecimal with or without 0x ("0x1018", "1018"), 0..0xFFFF; SUB
/// decimal or 0x hex, 0..255, default 0.
[[nodiscard]] canopen::SdoMultiplexer parse_multiplexer(std::string_view text);

/// --type: how a value's bytes are read and written. Integers are little endian (CiA 301).
enum class ValueType : std::uint8_t { u8, u16, u32, i8, i16, i32, string, bytes };
[[nodiscard]] ValueType parse_value_type(std::string_view text);
[[nodiscard]] const char* to_string(ValueType type) noexcept;

/// VALUE as the bytes to write: integers in decimal or 0x hex (signed types take a sign),
/// refused outside the type's range; `string` the text's bytes (no terminating NUL);
/// `bytes` hex digit pairs, optionally separated by spaces, ':' or '-' ("01 02 ff",
/// "0102FF"). Empty values are refused: SDO writes at least 1 byte.
[[nodiscard]] std::vector<std::uint8_t> encode_value(ValueType type, std::string_view text);

/// --timeout-ms: 1..600000 ms.
[[nodiscard]] std::chrono::milliseconds parse_timeout_ms(std::string_view text);

enum class NmtAction : std::uint8_t { start, stop, pre_operational, reset, reset_communication };
/// start | stop | pre-operational | reset | reset-communication.
[[nodiscard]] NmtAction parse_nmt_action(std::string_view text);
[[nodiscard]] canopen::NmtCommand nmt_command(NmtAction action) noexcept;
/// The state the node's next heartbeat must show: operational, stopped, pre-operational, or
/// for the resets its boot-up message (state boot_up).
[[nodiscard]] canopen::NmtState expected_state(NmtAction action) noexcept;

// ---- Formatting --------------------------------------------------------------------------

/// "0x10".
[[nodiscard]] std::string format_node(std::uint8_t node);
/// "0x1018:7" (index 4 hex digits, sub-index decimal).
[[nodiscard]] std::string format_multiplexer(canopen::SdoMultiplexer multiplexer);
/// "boot-up", "stopped", "operational", "pre-operational", or "state 0x.." for another byte.
[[nodiscard]] std::string format_nmt_state(canopen::NmtState state);
/// The bytes in hex, "92 01 02 00"; "(0 bytes)" for none.
[[nodiscard]] std::string format_hex(std::span<const std::uint8_t> bytes);
/// A value read by `rig sdo read`. Without a type: the hex bytes and, for 1, 2 or 4 bytes, the
/// unsigned little-endian integer in hex and decimal ("92 01 02 00 = 0x00020192 = 131474").
/// u8..u32: "131474 (0x00020192)"; i8..i32: the signed decimal; string: the text (trailing NUL
/// padding dropped); bytes: the hex bytes. Throws std::runtime_error if the length does not
/// fit the type ("the value has 4 bytes, a u16 has 2").
[[nodiscard]] std::string format_value(std::optional<ValueType> type,
                                       std::span<const std::uint8_t> value);

/// What `rig scan` learnt of one node; an entry the node did not give is empty.
struct ScanEntry {
  std::uint8_t node{0};
  std::optional<std::uint32_t> device_type{};  ///< 0x1000
  std::optional<std::uint32_t> vendor_id{};    ///< 0x1018:1
  std::optional<std::uint32_t> product_code{}; ///< 0x1018:2
  std::optional<std::uint32_t> revision{};     ///< 0x1018:3
  std::optional<std::uint32_t> serial{};       ///< 0x1018:4
  std::optional<std::string> device_name{};    ///< 0x1008
};
/// One line: "node 0x10: device type 0x00020192, vendor 0x00000A5A, product 0x00000010,
/// revision 0x00010000, serial 0x00000001, name \"...\"" with "-" for what is missing and the
/// name left out if the node has none.
[[nodiscard]] std::string format_scan_line(const ScanEntry& entry);

// ---- The tools, over any channel -----------------------------------------------------------

/// The largest value `rig sdo` and `rig scan` transfer, in bytes.
inline constexpr std::uint32_t kMaxToolValue = 4096;

/// `rig sdo ... read`: prints the value (format_value) to `out`.
[[nodiscard]] int sdo_read(can::Channel& channel, std::uint8_t node,
                           canopen::SdoMultiplexer multiplexer, std::optional<ValueType> type,
                           std::chrono::milliseconds timeout, std::ostream& out, std::ostream& err);
/// `rig sdo ... write`: writes `value` (encode_value's bytes); prints
/// "node 0x10: 0x2000:0: written, 4 bytes".
[[nodiscard]] int sdo_write(can::Channel& channel, std::uint8_t node,
                            canopen::SdoMultiplexer multiplexer, std::span<const std::uint8_t> value,
                            std::chrono::milliseconds timeout, std::ostream& out, std::ostream& err);
/// `rig nmt`: sends the command; for one node, waits up to `timeout` for its heartbeat (or
/// boot-up message) showing expected_state(action) and prints "node 0x10: operational".
/// Node 0 (all): only sends, prints "sent start to all nodes".
[[nodiscard]] int nmt(can::Channel& channel, NmtAction action, std::uint8_t node,
                      std::chrono::milliseconds timeout, std::ostream& out, std::ostream& err);
/// `rig scan`: an upload of 0x1000 to every node 1..127 at once, the answers collected for
/// `timeout`; then 0x1018:1..4 and 0x1008 of each node that answered (each read waiting up to
/// `timeout`). Prints one format_scan_line per node, in node order; "no node answered" and 1
/// if none did. Returns the entries through `found` if given.
[[nodiscard]] int scan(can::Channel& channel, std::chrono::milliseconds timeout, std::ostream& out,
                       std::ostream& err, std::vector<ScanEntry>* found = nullptr);

}  // namespace handrig::rig_canopen_tools
