// `rig sdo IFACE NODE read INDEX[:SUB] [--type T]`, `rig sdo IFACE NODE write INDEX[:SUB] VALUE
// --type T`, `rig nmt IFACE start|stop|pre-operational|reset|reset-communication NODE` and
// `rig scan IFACE`: the CANopen tools for people (docs/protocol.md "Tools"). The parsing, the
// formatting and the tools are rig/canopen_tools (tested without a bus); this file is the
// command line and the SocketCAN channel. Every argument is checked before the socket opens, so
// a bad one (exit 2) sends nothing.
#include <cstdio>
#include <exception>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include "commands.hpp"
#include "handrig/can/socketcan_channel.hpp"
#include "handrig/rig_canopen_tools/canopen_tools.hpp"

namespace handrig::rig_cli {
namespace {

namespace tools = rig_canopen_tools;

struct CanopenArguments {
  std::string iface{};
  std::string node{};
  std::string action{};
  std::string address{};
  std::string value{};
  std::string type{};
  std::string timeout_ms{"1000"};
};

// The tools wait on the channel themselves; SDO and NMT are classic frames.
can::SocketCanOptions tool_channel_options() {
  can::SocketCanOptions options{};
  // `rig scan` sends 127 requests at once: let a full transmit queue drain rather than give up.
  options.send_retry_budget = std::chrono::milliseconds{200};
  return options;
}

// Runs `body` and maps its errors to exit statuses: a bad argument 2, a channel that cannot be
// opened (or anything else) 1.
template <typename Body>
int guarded(const char* command, Body&& body) {
  try {
    return body();
  } catch (const tools::ArgumentError& error) {
    std::fprintf(stderr, "rig %s: %s\n", command, error.what());
    return tools::kExitUsage;
  } catch (const std::exception& error) {
    std::fprintf(stderr, "rig %s: %s\n", command, error.what());
    return tools::kExitFailed;
  }
}

void add_sdo(CLI::App& app, int& exit_status) {
  CLI::App* command = app.add_subcommand(
      "sdo", "read or write a node's object dictionary entry by SDO (docs/protocol.md \"Tools\")");
  auto args = std::make_shared<CanopenArguments>();
  command->add_option("iface", args->iface, "SocketCAN interface (vcan0, can0)")->required();
  command->add_option("node", args->node, "node id 1..127, decimal or 0x hex")->required();
  command->add_option("action", args->action, "read | write")->required();
  command->add_option("address", args->address, "INDEX[:SUB]: index hex (0x1018 or 1018), sub-index decimal or 0x hex, default 0")
      ->required();
  command->add_option("value", args->value, "write: the value (integers decimal or 0x hex; bytes as hex, e.g. \"01 02 ff\")");
  command->add_option("--type", args->type, "u8|u16|u32|i8|i16|i32|string|bytes (required for write; read: how to print)");
  command->add_option("--timeout-ms", args->timeout_ms, "how long to wait for each response, ms")->capture_default_str();
  command->callback([args, &exit_status] {
    exit_status = guarded("sdo", [&]() -> int {
      const std::uint8_t node = tools::parse_node(args->node);
      if (args->action != "read" && args->action != "write") {
        throw tools::ArgumentError("ACTION: '" + args->action + "' is not read or write");
      }
      const canopen::SdoMultiplexer multiplexer = tools::parse_multiplexer(args->address);
      const std::chrono::milliseconds timeout = tools::parse_timeout_ms(args->timeout_ms);
      std::optional<tools::ValueType> type;
      if (!args->type.empty()) type = tools::parse_value_type(args->type);
      if (args->action == "read") {
        if (!args->value.empty()) throw tools::ArgumentError("VALUE: read takes no value");
        can::SocketCanChannel channel{args->iface, tool_channel_options()};
        return tools::sdo_read(channel, node, multiplexer, type, timeout, std::cout, std::cerr);
      }
      if (!type) throw tools::ArgumentError("--type: write needs the value's type (u8|u16|u32|i8|i16|i32|string|bytes)");
      if (args->value.empty()) throw tools::ArgumentError("VALUE: write needs a value");
      // Refused here, before anything is sent: a value out of its type's range.
      const std::vector<std::uint8_t> bytes = tools::encode_value(*type, args->value);
      if (bytes.size() > tools::kMaxToolValue) {
        throw tools::ArgumentError("VALUE: " + std::to_string(bytes.size()) + " bytes, more than the tool's " +
                                   std::to_string(tools::kMaxToolValue));
      }
      can::SocketCanChannel channel{args->iface, tool_channel_options()};
      return tools::sdo_write(channel, node, multiplexer, bytes, timeout, std::cout, std::cerr);
    });
  });
}

void add_nmt(CLI::App& app, int& exit_status) {
  CLI::App* command = app.add_subcommand(
      "nmt", "send an NMT command and wait for the node's heartbeat showing its new state");
  auto args = std::make_shared<CanopenArguments>();
  command->add_option("iface", args->iface, "SocketCAN interface")->required();
  command->add_option("command", args->action, "start | stop | pre-operational | reset | reset-communication")->required();
  command->add_option("node", args->node, "node id 1..127 (decimal or 0x hex); 0 = all nodes (then only sent)")->required();
  command->add_option("--timeout-ms", args->timeout_ms, "how long to wait for the heartbeat, ms")->capture_default_str();
  command->callback([args, &exit_status] {
    exit_status = guarded("nmt", [&]() -> int {
      const tools::NmtAction action = tools::parse_nmt_action(args->action);
      const std::uint8_t node = tools::parse_node(args->node, true);
      const std::chrono::milliseconds timeout = tools::parse_timeout_ms(args->timeout_ms);
      can::SocketCanChannel channel{args->iface, tool_channel_options()};
      return tools::nmt(channel, action, node, timeout, std::cout, std::cerr);
    });
  });
}

void add_scan(CLI::App& app, int& exit_status) {
  CLI::App* command = app.add_subcommand(
      "scan", "list the nodes that answer SDO, with their device type, identity and name");
  auto args = std::make_shared<CanopenArguments>();
  command->add_option("iface", args->iface, "SocketCAN interface")->required();
  command->add_option("--timeout-ms", args->timeout_ms, "how long to collect answers, and to wait for each identity read, ms")
      ->capture_default_str();
  command->callback([args, &exit_status] {
    exit_status = guarded("scan", [&]() -> int {
      const std::chrono::milliseconds timeout = tools::parse_timeout_ms(args->timeout_ms);
      can::SocketCanChannel channel{args->iface, tool_channel_options()};
      return tools::scan(channel, timeout, std::cout, std::cerr);
    });
  });
}

}  // namespace

void add_canopen_commands(CLI::App& app, int& exit_status) {
  add_sdo(app, exit_status);
  add_nmt(app, exit_status);
  add_scan(app, exit_status);
}

bool is_canopen_command(std::string_view name) noexcept {
  return name == "sdo" || name == "nmt" || name == "scan";
}

}  // namespace handrig::rig_cli
