// The CANopen tools without a bus: the argument parsers and the value formatting against
// hand-worked values (little-endian bytes, two's complement, CiA 301 abort texts), and the
// tools over a scripted channel that plays two SDO servers answering NMT with heartbeats.
#include "handrig/rig_canopen_tools/canopen_tools.hpp"

#include <gtest/gtest.h>

#include <array>
#include <deque>
#include <map>
#include <memory>
#include <sstream>

#include "handrig/canopen/sdo_server.hpp"

namespace handrig::rig_canopen_tools {
namespace {

using namespace std::chrono_literals;
using Bytes = std::vector<std::uint8_t>;

template <typename F>
std::string error_of(F&& call) {
  try {
    call();
  } catch (const ArgumentError& error) {
    return error.what();
  }
  return "(no error)";
}

TEST(RigCanopenTools, ParseNode_DecimalOrHex_1To127) {
  EXPECT_EQ(parse_node("16"), 16);
  EXPECT_EQ(parse_node("0x10"), 16);
  EXPECT_EQ(parse_node("127"), 127);
  EXPECT_EQ(parse_node("0", true), 0);
  EXPECT_EQ(error_of([] { (void)parse_node("0"); }), "NODE: '0' is not a node id (1..127, decimal or 0x hex)");
  EXPECT_EQ(error_of([] { (void)parse_node("128"); }).rfind("NODE: '128'", 0), 0U);
  EXPECT_EQ(error_of([] { (void)parse_node("ten"); }).rfind("NODE: 'ten'", 0), 0U);
  EXPECT_EQ(error_of([] { (void)parse_node("0x"); }).rfind("NODE:", 0), 0U);
}

TEST(RigCanopenTools, ParseMultiplexer_HexIndex_DecimalOrHexSub) {
  EXPECT_EQ(parse_multiplexer("0x1018"), (canopen::SdoMultiplexer{0x1018, 0}));
  EXPECT_EQ(parse_multiplexer("1018:1"), (canopen::SdoMultiplexer{0x1018, 1}));
  EXPECT_EQ(parse_multiplexer("0x1A00:0x02"), (canopen::SdoMultiplexer{0x1A00, 2}));
  EXPECT_EQ(parse_multiplexer("6040:255"), (canopen::SdoMultiplexer{0x6040, 255}));
  EXPECT_EQ(parse_multiplexer("0"), (canopen::SdoMultiplexer{0, 0}));
  EXPECT_EQ(error_of([] { (void)parse_multiplexer("10180"); }).rfind("INDEX: '10180'", 0), 0U);
  EXPECT_EQ(error_of([] { (void)parse_multiplexer("0x1G18"); }).rfind("INDEX:", 0), 0U);
  EXPECT_EQ(error_of([] { (void)parse_multiplexer(":1"); }).rfind("INDEX:", 0), 0U);
  EXPECT_EQ(error_of([] { (void)parse_multiplexer("1018:256"); }).rfind("SUB: '256'", 0), 0U);
  EXPECT_EQ(error_of([] { (void)parse_multiplexer("1018:"); }).rfind("SUB: ''", 0), 0U);
}

TEST(RigCanopenTools, EncodeValue_IntegersLittleEndian_RangeChecked) {
  EXPECT_EQ(encode_value(ValueType::u8, "255"), (Bytes{0xFF}));
  EXPECT_EQ(encode_value(ValueType::u16, "0x1234"), (Bytes{0x34, 0x12}));
  EXPECT_EQ(encode_value(ValueType::u16, "1000"), (Bytes{0xE8, 0x03}));
  EXPECT_EQ(encode_value(ValueType::u32, "4294967295"), (Bytes{0xFF, 0xFF, 0xFF, 0xFF}));
  EXPECT_EQ(encode_value(ValueType::i8, "-128"), (Bytes{0x80}));
  EXPECT_EQ(encode_value(ValueType::i16, "-100"), (Bytes{0x9C, 0xFF}));
  EXPECT_EQ(encode_value(ValueType::i32, "-1"), (Bytes{0xFF, 0xFF, 0xFF, 0xFF}));
  EXPECT_EQ(encode_value(ValueType::i32, "0x7FFFFFFF"), (Bytes{0xFF, 0xFF, 0xFF, 0x7F}));
  EXPECT_EQ(encode_value(ValueType::i32, "-2147483648"), (Bytes{0x00, 0x00, 0x00, 0x80}));
  EXPECT_EQ(error_of([] { (void)encode_value(ValueType::u8, "256"); }),
            "VALUE: '256' is out of the range of u8 (0..255)");
  EXPECT_EQ(error_of([] { (void)encode_value(ValueType::i8, "-129"); }),
            "VALUE: '-129' is out of the range of i8 (-128..127)");
  EXPECT_EQ(error_of([] { (void)encode_value(ValueType::u16, "65536"); }).rfind("VALUE: '65536' is out", 0), 0U);
  EXPECT_EQ(error_of([] { (void)encode_value(ValueType::u32, "4294967296"); }).rfind("VALUE:", 0), 0U);
  EXPECT_EQ(error_of([] { (void)encode_value(ValueType::i32, "2147483648"); }).rfind("VALUE:", 0), 0U);
  EXPECT_EQ(error_of([] { (void)encode_value(ValueType::u8, "-1"); }).rfind("VALUE: '-1' is not", 0), 0U);
  EXPECT_EQ(error_of([] { (void)encode_value(ValueType::u16, "12abc"); }).rfind("VALUE:", 0), 0U);
  EXPECT_EQ(error_of([] { (void)encode_value(ValueType::u32, "99999999999999999999999"); }).rfind("VALUE:", 0), 0U);
}

TEST(RigCanopenTools, EncodeValue_StringAndBytes) {
  EXPECT_EQ(encode_value(ValueType::string, "hand"), (Bytes{'h', 'a', 'n', 'd'}));
  EXPECT_EQ(encode_value(ValueType::bytes, "01 02 ff"), (Bytes{0x01, 0x02, 0xFF}));
  EXPECT_EQ(encode_value(ValueType::bytes, "0x0102FF"), (Bytes{0x01, 0x02, 0xFF}));
  EXPECT_EQ(encode_value(ValueType::bytes, "de:ad:be:ef"), (Bytes{0xDE, 0xAD, 0xBE, 0xEF}));
  EXPECT_EQ(error_of([] { (void)encode_value(ValueType::bytes, "012"); }).rfind("VALUE: '012'", 0), 0U);
  EXPECT_EQ(error_of([] { (void)encode_value(ValueType::bytes, "zz"); }).rfind("VALUE: 'zz'", 0), 0U);
  EXPECT_EQ(error_of([] { (void)encode_value(ValueType::bytes, ""); }).rfind("VALUE:", 0), 0U);
  EXPECT_EQ(error_of([] { (void)encode_value(ValueType::string, ""); }).rfind("VALUE:", 0), 0U);
}

TEST(RigCanopenTools, ParseTypeTimeoutAndNmtAction) {
  EXPECT_EQ(parse_value_type("i16"), ValueType::i16);
  EXPECT_EQ(parse_value_type("string"), ValueType::string);
  EXPECT_EQ(error_of([] { (void)parse_value_type("float"); }).rfind("--type: 'float'", 0), 0U);
  EXPECT_EQ(parse_timeout_ms("250"), 250ms);
  EXPECT_EQ(error_of([] { (void)parse_timeout_ms("0"); }).rfind("--timeout-ms: '0'", 0), 0U);
  EXPECT_EQ(parse_nmt_action("pre-operational"), NmtAction::pre_operational);
  EXPECT_EQ(parse_nmt_action("reset-communication"), NmtAction::reset_communication);
  EXPECT_EQ(error_of([] { (void)parse_nmt_action("go"); }).rfind("COMMAND: 'go'", 0), 0U);
  // CiA 301: start -> operational, stop -> stopped, the resets -> a boot-up message.
  EXPECT_EQ(expected_state(NmtAction::start), canopen::NmtState::operational);
  EXPECT_EQ(expected_state(NmtAction::stop), canopen::NmtState::stopped);
  EXPECT_EQ(expected_state(NmtAction::pre_operational), canopen::NmtState::pre_operational);
  EXPECT_EQ(expected_state(NmtAction::reset), canopen::NmtState::boot_up);
  EXPECT_EQ(expected_state(NmtAction::reset_communication), canopen::NmtState::boot_up);
  EXPECT_EQ(static_cast<int>(nmt_command(NmtAction::reset)), 0x81);
}

TEST(RigCanopenTools, FormatValue_HandWorked) {
  // 0x00020192 = 2 * 65536 + 0x192 = 131474.
  EXPECT_EQ(format_value(std::nullopt, Bytes{0x92, 0x01, 0x02, 0x00}), "92 01 02 00 = 0x00020192 = 131474");
  EXPECT_EQ(format_value(std::nullopt, Bytes{0x64, 0x00}), "64 00 = 0x0064 = 100");
  EXPECT_EQ(format_value(std::nullopt, Bytes{0x7F}), "7f = 0x7F = 127");
  EXPECT_EQ(format_value(std::nullopt, Bytes{1, 2, 3}), "01 02 03");
  EXPECT_EQ(format_value(std::nullopt, Bytes{}), "(0 bytes)");
  EXPECT_EQ(format_value(ValueType::u16, Bytes{0xE8, 0x03}), "1000 (0x03E8)");
  EXPECT_EQ(format_value(ValueType::i16, Bytes{0x9C, 0xFF}), "-100");
  EXPECT_EQ(format_value(ValueType::i8, Bytes{0x80}), "-128");
  EXPECT_EQ(format_value(ValueType::i32, Bytes{0xFE, 0xFF, 0xFF, 0xFF}), "-2");
  EXPECT_EQ(format_value(ValueType::string, Bytes{'a', 'b', 'c', 0, 0}), "abc");
  EXPECT_EQ(format_value(ValueType::bytes, Bytes{0xDE, 0xAD}), "de ad");
  EXPECT_THROW((void)format_value(ValueType::u16, Bytes{1, 2, 3, 4}), std::runtime_error);
  EXPECT_EQ(format_multiplexer({0x1018, 7}), "0x1018:7");
  EXPECT_EQ(format_node(0x10), "0x10");
}

TEST(RigCanopenTools, FormatScanLine_MissingFieldsDashed) {
  ScanEntry entry{};
  entry.node = 0x11;
  entry.device_type = 0x00020192;
  entry.vendor_id = 0xA5A;
  entry.serial = 7;
  EXPECT_EQ(format_scan_line(entry),
            "node 0x11: device type 0x00020192, vendor 0x00000A5A, product -, revision -, serial 0x00000007");
  entry.device_name = "hand";
  EXPECT_EQ(format_scan_line(entry).substr(format_scan_line(entry).size() - 13), ", name \"hand\"");
}

// ---- The tools over a scripted bus ---------------------------------------------------------

// Two servers, each with 0x1000, 0x1018:1..4, 0x1008 and a u16 at 0x2000; NMT answered with the
// heartbeat of the new state (a boot-up message after a reset).
struct Node {
  std::array<std::uint8_t, 4> device_type{0x92, 0x01, 0x02, 0x00};
  std::array<std::uint8_t, 4> vendor{0x5A, 0x0A, 0, 0};
  std::array<std::uint8_t, 4> product{};
  std::array<std::uint8_t, 4> revision{0, 0, 1, 0};
  std::array<std::uint8_t, 4> serial{1, 0, 0, 0};
  std::array<std::uint8_t, 32> name{};
  std::uint32_t name_length{0};
  std::array<std::uint8_t, 2> value{0, 0};
  std::array<canopen::BufferEntry, 7> table{};
  std::unique_ptr<canopen::BufferObjectDictionary> dictionary;
  std::unique_ptr<canopen::SdoServer> server;

  explicit Node(std::uint8_t id) {
    product[0] = id;
    const std::string text = "test node " + format_node(id);
    std::copy(text.begin(), text.end(), name.begin());
    name_length = static_cast<std::uint32_t>(text.size());
    using canopen::SdoAccess;
    using canopen::SdoDataType;
    table = {{
        {{0x1000, 0}, {SdoDataType::unsigned32, SdoAccess::constant}, device_type},
        {{0x1018, 1}, {SdoDataType::unsigned32, SdoAccess::constant}, vendor},
        {{0x1018, 2}, {SdoDataType::unsigned32, SdoAccess::constant}, product},
        {{0x1018, 3}, {SdoDataType::unsigned32, SdoAccess::constant}, revision},
        {{0x1018, 4}, {SdoDataType::unsigned32, SdoAccess::constant}, serial},
        {{0x1008, 0}, {SdoDataType::visible_string, SdoAccess::constant, 32}, name, &name_length},
        {{0x2000, 0}, {SdoDataType::unsigned16, SdoAccess::read_write}, value},
    }};
    dictionary = std::make_unique<canopen::BufferObjectDictionary>(table);
    server = std::make_unique<canopen::SdoServer>(canopen::NodeId{id}, *dictionary);
  }
};

class ScriptedBus final : public can::Channel {
 public:
  std::map<std::uint8_t, std::unique_ptr<Node>> nodes{};
  std::deque<can::Received> pending{};
  bool answer_nmt{true};

  std::error_code send(const can::Frame& frame) noexcept override {
    canopen::NmtMessage nmt{};
    if (canopen::decode_nmt(frame, nmt) == canopen::CodecStatus::ok) {
      for (auto& [id, node] : nodes) {
        if (!answer_nmt || !canopen::addresses(nmt, canopen::NodeId{id})) continue;
        can::Received heartbeat{};
        (void)canopen::encode_heartbeat(
            {canopen::NodeId{id}, canopen::next_nmt_state(canopen::NmtState::pre_operational, nmt.command)},
            heartbeat.frame);
        pending.push_back(heartbeat);
      }
      return {};
    }
    for (auto& [id, node] : nodes) {
      can::Received response{};
      if (node->server->on_request(frame, response.frame).has_response()) pending.push_back(response);
    }
    return {};
  }
  std::error_code receive(can::Received& out, std::chrono::nanoseconds) noexcept override {
    if (pending.empty()) return std::make_error_code(std::errc::timed_out);
    out = pending.front();
    pending.pop_front();
    return {};
  }
  const can::ChannelCounters& counters() const noexcept override { return counters_; }
  std::string_view name() const noexcept override { return "scripted"; }

 private:
  can::ChannelCounters counters_{};
};

class RigCanopenToolsOnABus : public ::testing::Test {
 protected:
  ScriptedBus bus{};
  std::ostringstream out{};
  std::ostringstream err{};
  void SetUp() override {
    bus.nodes.emplace(0x10, std::make_unique<Node>(0x10));
    bus.nodes.emplace(0x11, std::make_unique<Node>(0x11));
  }
};

TEST_F(RigCanopenToolsOnABus, SdoRead_ValueAndAbortAndTimeout) {
  EXPECT_EQ(sdo_read(bus, 0x10, {0x1000, 0}, std::nullopt, 100ms, out, err), 0);
  EXPECT_EQ(out.str(), "92 01 02 00 = 0x00020192 = 131474\n");
  out.str("");
  EXPECT_EQ(sdo_read(bus, 0x11, {0x1008, 0}, ValueType::string, 100ms, out, err), 0);
  EXPECT_EQ(out.str(), "test node 0x11\n");
  EXPECT_EQ(sdo_read(bus, 0x10, {0x1018, 7}, std::nullopt, 100ms, out, err), 1);
  EXPECT_EQ(err.str(), "rig sdo: node 0x10: 0x1018:7: SDO abort 0x06090011 (sub-index does not exist)\n");
  err.str("");
  EXPECT_EQ(sdo_read(bus, 0x12, {0x1000, 0}, std::nullopt, 100ms, out, err), 1);
  EXPECT_EQ(err.str(), "rig sdo: node 0x12: 0x1000:0: no response within 100 ms\n");
  err.str("");
  EXPECT_EQ(sdo_read(bus, 0x10, {0x1000, 0}, ValueType::u16, 100ms, out, err), 1);
  EXPECT_EQ(err.str(), "rig sdo: node 0x10: 0x1000:0: the value has 4 bytes, a u16 has 2 (92 01 02 00)\n");
}

TEST_F(RigCanopenToolsOnABus, SdoWrite_WrittenAndRefused) {
  const Bytes value = encode_value(ValueType::u16, "1000");
  EXPECT_EQ(sdo_write(bus, 0x11, {0x2000, 0}, value, 100ms, out, err), 0);
  EXPECT_EQ(out.str(), "node 0x11: 0x2000:0: written, 2 bytes\n");
  EXPECT_EQ(bus.nodes.at(0x11)->value[0], 0xE8);
  EXPECT_EQ(sdo_write(bus, 0x11, {0x1000, 0}, Bytes{1, 2, 3, 4}, 100ms, out, err), 1);
  EXPECT_EQ(err.str(), "rig sdo: node 0x11: 0x1000:0: SDO abort 0x06010002 (attempt to write a read only object)\n");
}

TEST_F(RigCanopenToolsOnABus, Nmt_WaitsForTheStateOrSaysItDidNotCome) {
  EXPECT_EQ(nmt(bus, NmtAction::start, 0x10, 100ms, out, err), 0);
  EXPECT_EQ(out.str(), "node 0x10: operational\n");
  out.str("");
  EXPECT_EQ(nmt(bus, NmtAction::reset, 0x11, 100ms, out, err), 0);
  EXPECT_EQ(out.str(), "node 0x11: boot-up\n");
  out.str("");
  EXPECT_EQ(nmt(bus, NmtAction::stop, 0, 100ms, out, err), 0);
  EXPECT_EQ(out.str(), "sent stop to all nodes\n");
  bus.pending.clear();
  EXPECT_EQ(nmt(bus, NmtAction::start, 0x12, 100ms, out, err), 1);
  EXPECT_EQ(err.str(), "rig nmt: node 0x12: no heartbeat showing operational within 100 ms\n");
}

TEST_F(RigCanopenToolsOnABus, Scan_ListsTheNodesThatAnswer_WithIdentity) {
  std::vector<ScanEntry> found;
  EXPECT_EQ(scan(bus, 100ms, out, err, &found), 0);
  EXPECT_EQ(out.str(),
            "node 0x10: device type 0x00020192, vendor 0x00000A5A, product 0x00000010, revision 0x00010000, "
            "serial 0x00000001, name \"test node 0x10\"\n"
            "node 0x11: device type 0x00020192, vendor 0x00000A5A, product 0x00000011, revision 0x00010000, "
            "serial 0x00000001, name \"test node 0x11\"\n");
  ASSERT_EQ(found.size(), 2U);
  bus.nodes.clear();
  out.str("");
  EXPECT_EQ(scan(bus, 100ms, out, err), 1);
  EXPECT_EQ(out.str(), "");
  EXPECT_EQ(err.str(), "rig scan: no node answered within 100 ms\n");
}

}  // namespace
}  // namespace handrig::rig_canopen_tools
