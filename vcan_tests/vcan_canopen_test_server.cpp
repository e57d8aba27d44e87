// vcan_canopen_test_server IFACE NODE...: SDO servers (canopen::SdoServer over a
// BufferObjectDictionary) for the given node ids on one SocketCAN interface, answering NMT with
// the heartbeat of the new state (a boot-up message after a reset), for
// vcan_canopen_tools_test.py. It does not depend on the emulator's device nodes.
//
// Prints "ready" once its socket is bound (so the test sends nothing before it listens) and one
// line per value a download stored: "wrote 0x10 0x2000:0: e8 03 00 00", so the test sees what
// arrived independently of the tool's own report. Runs until SIGTERM or SIGINT.
//
// Each node's dictionary (node n):
//   0x1000:0 u32 const 0x00020192        0x1008:0 string const "handrig canopen test server node 0xNN"
//   0x1017:0 u16 rw 100                  0x1018:0 u8 const 4
//   0x1018:1 u32 ro 0x00000A5A (vendor)  0x1018:2 u32 ro n (product)
//   0x1018:3 u32 ro 0x00010002 (rev.)    0x1018:4 u32 ro 0x1000 + n (serial)
//   0x2000:0 u32 rw 0x12345678           0x2001:0 string rw, up to 64 bytes, "initial text"
//   0x2002:0 u16 ro 0xBEEF               0x2003:0 u8 write-only
#include <array>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <memory>
#include <string>
#include <vector>

#include "handrig/can/socketcan_channel.hpp"
#include "handrig/canopen/nmt.hpp"
#include "handrig/canopen/object_dictionary.hpp"
#include "handrig/canopen/sdo_server.hpp"

namespace {

using namespace handrig;
using Clock = std::chrono::steady_clock;

volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }

void put_u32(std::array<std::uint8_t, 4>& bytes, std::uint32_t value) {
  for (std::size_t i = 0; i < 4; ++i) bytes[i] = static_cast<std::uint8_t>(value >> (8U * i));
}

// Logs every stored value, then stores it.
class LoggingDictionary : public canopen::BufferObjectDictionary {
 public:
  LoggingDictionary(std::uint8_t node, std::span<const canopen::BufferEntry> entries)
      : BufferObjectDictionary{entries}, node_{node} {}
  std::uint32_t write(canopen::SdoMultiplexer multiplexer,
                      std::span<const std::uint8_t> value) noexcept override {
    const std::uint32_t code = BufferObjectDictionary::write(multiplexer, value);
    if (code == 0) {
      std::printf("wrote 0x%02X 0x%04X:%u:", node_, multiplexer.index, multiplexer.sub_index);
      for (const std::uint8_t byte : value) std::printf(" %02x", byte);
      std::printf("\n");
      std::fflush(stdout);
    }
    return code;
  }

 private:
  std::uint8_t node_{0};
};

struct TestNode {
  std::uint8_t id{0};
  std::array<std::uint8_t, 4> device_type{};
  std::array<std::uint8_t, 64> name{};
  std::uint32_t name_length{0};
  std::array<std::uint8_t, 2> heartbeat_time{100, 0};
  std::array<std::uint8_t, 1> identity_count{4};
  std::array<std::uint8_t, 4> vendor{};
  std::array<std::uint8_t, 4> product{};
  std::array<std::uint8_t, 4> revision{};
  std::array<std::uint8_t, 4> serial{};
  std::array<std::uint8_t, 4> number{};
  std::array<std::uint8_t, 64> text{};
  std::uint32_t text_length{0};
  std::array<std::uint8_t, 2> read_only{0xEF, 0xBE};
  std::array<std::uint8_t, 1> write_only{0};
  std::vector<canopen::BufferEntry> table{};
  std::unique_ptr<LoggingDictionary> dictionary{};
  std::unique_ptr<canopen::SdoServer> server{};
  Clock::time_point last_request{};

  explicit TestNode(std::uint8_t node) : id{node} {
    using canopen::SdoAccess;
    using canopen::SdoDataType;
    put_u32(device_type, 0x00020192);
    put_u32(vendor, 0x00000A5A);
    put_u32(product, node);
    put_u32(revision, 0x00010002);
    put_u32(serial, 0x1000U + node);
    put_u32(number, 0x12345678);
    char label[64];
    std::snprintf(label, sizeof label, "handrig canopen test server node 0x%02X", node);
    name_length = static_cast<std::uint32_t>(std::strlen(label));
    std::memcpy(name.data(), label, name_length);
    const char* initial = "initial text";
    text_length = static_cast<std::uint32_t>(std::strlen(initial));
    std::memcpy(text.data(), initial, text_length);
    table = {
        {{0x1000, 0}, {SdoDataType::unsigned32, SdoAccess::constant}, device_type},
        {{0x1008, 0}, {SdoDataType::visible_string, SdoAccess::constant, 64}, name, &name_length},
        {{0x1017, 0}, {SdoDataType::unsigned16, SdoAccess::read_write}, heartbeat_time},
        {{0x1018, 0}, {SdoDataType::unsigned8, SdoAccess::constant}, identity_count},
        {{0x1018, 1}, {SdoDataType::unsigned32, SdoAccess::read_only}, vendor},
        {{0x1018, 2}, {SdoDataType::unsigned32, SdoAccess::read_only}, product},
        {{0x1018, 3}, {SdoDataType::unsigned32, SdoAccess::read_only}, revision},
        {{0x1018, 4}, {SdoDataType::unsigned32, SdoAccess::read_only}, serial},
        {{0x2000, 0}, {SdoDataType::unsigned32, SdoAccess::read_write}, number},
        {{0x2001, 0}, {SdoDataType::visible_string, SdoAccess::read_write, 64}, text, &text_length},
        {{0x2002, 0}, {SdoDataType::unsigned16, SdoAccess::read_only}, read_only},
        {{0x2003, 0}, {SdoDataType::unsigned8, SdoAccess::write_only}, write_only},
    };
    dictionary = std::make_unique<LoggingDictionary>(node, table);
    server = std::make_unique<canopen::SdoServer>(canopen::NodeId{node}, *dictionary);
  }
};

void send_state(can::Channel& channel, std::uint8_t node, canopen::NmtState state) {
  can::Frame frame{};
  if (canopen::encode_heartbeat({canopen::NodeId{node}, state}, frame) == canopen::CodecStatus::ok) {
    (void)channel.send(frame);
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: %s IFACE NODE...\n", argv[0]);
    return 2;
  }
  try {
    std::vector<std::unique_ptr<TestNode>> nodes;
    std::vector<canopen::NmtState> states;
    for (int i = 2; i < argc; ++i) {
      nodes.push_back(std::make_unique<TestNode>(static_cast<std::uint8_t>(std::strtoul(argv[i], nullptr, 0))));
      states.push_back(canopen::NmtState::pre_operational);
    }
    can::SocketCanChannel channel{argv[1]};
    std::signal(SIGTERM, on_signal);
    std::signal(SIGINT, on_signal);
    std::printf("ready\n");
    std::fflush(stdout);
    // A transfer the client left is aborted after this long without its next request.
    constexpr auto kServerTimeout = std::chrono::seconds{2};
    while (g_stop == 0) {
      can::Received received{};
      // The bounded wait only lets a stop signal be seen; frames are answered as they come.
      const std::error_code error = channel.receive(received, std::chrono::milliseconds{200});
      const Clock::time_point now = Clock::now();
      for (auto& node : nodes) {
        can::Frame abort{};
        if (node->server->state() != canopen::SdoServerState::idle && now - node->last_request > kServerTimeout &&
            node->server->on_timeout(abort).has_response()) {
          (void)channel.send(abort);
        }
      }
      if (error || received.kind != can::Received::Kind::frame) continue;
      canopen::NmtMessage nmt{};
      if (canopen::decode_nmt(received.frame, nmt) == canopen::CodecStatus::ok) {
        for (std::size_t i = 0; i < nodes.size(); ++i) {
          if (!canopen::addresses(nmt, canopen::NodeId{nodes[i]->id})) continue;
          states[i] = canopen::next_nmt_state(states[i], nmt.command);
          send_state(channel, nodes[i]->id, states[i]);  // the boot-up message after a reset
          states[i] = canopen::after_boot_up(states[i]);
        }
        continue;
      }
      for (auto& node : nodes) {
        can::Frame response{};
        const canopen::SdoServerStep step = node->server->on_request(received.frame, response);
        if (step.outcome != canopen::SdoOutcome::ignored) node->last_request = now;
        if (step.has_response()) (void)channel.send(response);
      }
    }
  } catch (const std::exception& error) {
    std::fprintf(stderr, "vcan_canopen_test_server: %s\n", error.what());
    return 1;
  }
  return 0;
}
