// The fault vocabulary: names, validation and the run-time command line (docs/emulator.md).

#include <gtest/gtest.h>

#include <array>
#include <string_view>

#include "handrig/emulator/event_log.hpp"
#include "handrig/emulator/faults.hpp"

namespace handrig::emulator {
namespace {

TEST(FaultCommand, FaultLine_ParsesDeviceKindAndParameters) {
  FaultCommand c{};
  const CommandParseResult r = parse_fault_command("fault ft1 bias fx=0.5 tz=-0.001 for=100 at=20", c);
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_EQ(c.kind, CommandKind::fault);
  EXPECT_EQ(c.spec.device, (DeviceRef{.kind = DeviceKind::force_torque, .finger = 1}));
  EXPECT_EQ(c.spec.kind, FaultKind::bias);
  EXPECT_DOUBLE_EQ(c.spec.values[0], 0.5);
  EXPECT_DOUBLE_EQ(c.spec.values[5], -0.001);
  EXPECT_EQ(c.spec.duration_cycles, 100U);
  EXPECT_EQ(c.spec.start_cycle, 20U);
}

TEST(FaultCommand, FrameFaults_ParseTheirParameters) {
  FaultCommand c{};
  ASSERT_TRUE(parse_fault_command("  fault joint2 babble id=0x040 rate=50", c).ok);
  EXPECT_EQ(c.spec.babble_id, 0x040U);
  EXPECT_EQ(c.spec.babble_frames_per_cycle, 50U);
  ASSERT_TRUE(parse_fault_command("fault tactile0 corrupt mode=payload fraction=0.1", c).ok);
  EXPECT_EQ(c.spec.corrupt_mode, CorruptMode::payload);
  EXPECT_DOUBLE_EQ(c.spec.fraction, 0.1);
  ASSERT_TRUE(parse_fault_command("fault joint0 late cycles=3", c).ok);
  EXPECT_EQ(c.spec.late_cycles, 3U);
  ASSERT_TRUE(parse_fault_command("fault joint0 emcy code=0x4210", c).ok);
  EXPECT_EQ(c.spec.emcy_code, 0x4210);
  ASSERT_TRUE(parse_fault_command("fault joint1 stop_following joint=4", c).ok);
  EXPECT_EQ(c.spec.joint, 4);
}

TEST(FaultCommand, Clear_DeviceKindOrAll) {
  FaultCommand c{};
  ASSERT_TRUE(parse_fault_command("clear ft0 stuck", c).ok);
  EXPECT_EQ(c.kind, CommandKind::clear_device);
  EXPECT_TRUE(c.has_kind);
  EXPECT_EQ(c.spec.kind, FaultKind::stuck);
  ASSERT_TRUE(parse_fault_command("clear all", c).ok);
  EXPECT_EQ(c.kind, CommandKind::clear_all);
  ASSERT_TRUE(parse_fault_command("# a comment", c).ok);
  EXPECT_EQ(c.kind, CommandKind::none);
}

TEST(FaultCommand, BadLines_NameTheOffendingWord) {
  FaultCommand c{};
  CommandParseResult r = parse_fault_command("fault ft7 bias", c);
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.word, "ft7");
  r = parse_fault_command("fault ft1 melt", c);
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.word, "melt");
  r = parse_fault_command("fault ft1 drop fraction=1.5", c);
  EXPECT_FALSE(r.ok);
  EXPECT_STREQ(r.error, "fraction: must be within 0..1");
  r = parse_fault_command("fault ft1 drop colour=red", c);
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.word, "colour=red");
  r = parse_fault_command("fault joint0 bias fx=1", c);  // a joint has no bias
  EXPECT_FALSE(r.ok);
  r = parse_fault_command("launch joint0", c);
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.word, "launch");
}

TEST(FaultNames, RoundTrip) {
  for (std::uint8_t f = 0; f < 3; ++f) {
    for (DeviceKind k : {DeviceKind::joint_controller, DeviceKind::force_torque, DeviceKind::tactile}) {
      DeviceRef d{};
      ASSERT_TRUE(parse_device(device_name({.kind = k, .finger = f}), d));
      EXPECT_EQ(d, (DeviceRef{.kind = k, .finger = f}));
    }
  }
  FaultKind k{};
  ASSERT_TRUE(parse_fault_kind(to_string(FaultKind::stop_following), k));
  EXPECT_EQ(k, FaultKind::stop_following);
}

TEST(EventLine, OverrunAndRejectedFault_AsDocumented) {
  std::array<char, 256> line{};
  const Event overrun{.kind = EventKind::overrun, .time_s = 0.431, .cycle = 431, .late_us = 212};
  std::size_t n = format_event_line(overrun, line.data(), line.size());
  EXPECT_EQ(std::string_view(line.data(), n), "{\"t_s\":0.431000,\"cycle\":431,\"event\":\"overrun\",\"late_us\":212}\n");
  const Event rejected{.kind = EventKind::fault_rejected, .time_s = 2.0, .cycle = 2000, .has_fault = true,
                       .device = {.kind = DeviceKind::tactile, .finger = 2}, .fault = FaultKind::babble,
                       .detail = "fault table full"};
  n = format_event_line(rejected, line.data(), line.size());
  EXPECT_EQ(std::string_view(line.data(), n),
            "{\"t_s\":2.000000,\"cycle\":2000,\"event\":\"fault_rejected\",\"device\":\"tactile2\",\"fault\":\"babble\","
            "\"detail\":\"fault table full\"}\n");
  EXPECT_EQ(format_event_line(rejected, line.data(), 20), 0U);  // too small: nothing
}

TEST(FaultSpec, Validate_NamesTheParameter) {
  FaultSpec late{.kind = FaultKind::late, .late_cycles = 0};
  EXPECT_STREQ(validate(late), "cycles: a late fault delays by 1..1000 cycles");
  FaultSpec babble{.kind = FaultKind::babble, .babble_frames_per_cycle = 5000};
  EXPECT_STREQ(validate(babble), "rate: frames per SYNC must be 1..1000");
  FaultSpec ok{.device = {.kind = DeviceKind::force_torque, .finger = 2}, .kind = FaultKind::stuck};
  EXPECT_EQ(validate(ok), nullptr);
}

}  // namespace
}  // namespace handrig::emulator
