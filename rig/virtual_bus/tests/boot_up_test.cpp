// The master's boot-up of the emulated devices by SDO (bus_hand::BusHand::configure_devices,
// CiA 302's "boot slave"), on the in-process bus: what it writes is what the devices then do,
// and a device that is not the one the configuration names is refused before the first SYNC,
// with the node, what was expected and what was found. Expected values: the protocol's
// identities (docs/protocol.md "Object dictionaries") and the values the test itself asks for.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <stdexcept>
#include <string>

#include "handrig/canopen/busload.hpp"
#include "handrig/rig_virtual_bus/virtual_bus_run.hpp"

#include <cstdio>

namespace handrig::rig_virtual_bus {
namespace {

using namespace std::chrono_literals;

VirtualBusRunConfig lift_config() {
  const std::string path = std::string{HANDRIG_EXPERIMENTS_DIR} + "/paper-lift.yaml";
  rig_experiment::ManipulationExperiment e = rig_experiment::parse_manipulation(YAML::LoadFile(path), path);
  e.bus_layout = "bus_per_finger";
  e.max_duration_s = 0.05;
  return virtual_bus_config(e);
}

std::string refusal(const VirtualBusRunConfig& config) {
  try {
    VirtualBusRun run{config};
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(BootUp, WritesTheHeartbeatsAndScanPeriodTheControllerUses) {
  VirtualBusRunConfig config = lift_config();
  config.control.hand.device_heartbeat_period = 50ms;
  config.control.hand.master_heartbeat_consumer_time = 250ms;
  config.control.hand.tactile_period_sync_cycles = 20;
  // The emulator powers on with the protocol's 100 ms, 150 ms and 10 SYNCs.
  ASSERT_EQ(config.emulator.nodes.heartbeat_period, 100ms);
  VirtualBusRun run{config};
  for (std::size_t f = 0; f < 3; ++f) {
    const emulator::HandEmulator& emu = run.emulator();
    EXPECT_EQ(emu.joint_node(f).heartbeat_period(), 50ms);
    EXPECT_EQ(emu.ft_node(f).heartbeat_period(), 50ms);
    EXPECT_EQ(emu.tactile_node(f).heartbeat_period(), 50ms);
    EXPECT_EQ(emu.joint_node(f).master_heartbeat_timeout(), 250ms);
    EXPECT_EQ(emu.tactile_node(f).scan_period_sync_cycles(), 20);
  }
  // And the run goes on as usual: the devices come up.
  while (run.cycle()) {
  }
  run.finish();
  EXPECT_GT(run.timings().size(), 40U);
}

TEST(BootUp, RefusesADeviceThatIsNotTheOneConfigured_NamingNodeExpectedFound) {
  VirtualBusRunConfig config = lift_config();
  // The F/T sensor of finger 1 (node 0x21) says it is a tactile array (product code 3).
  config.emulator.nodes.identities.push_back(
      {emulator::DeviceRef{emulator::DeviceKind::force_torque, 1},
       canopen::DeviceIdentity{.vendor_id = 0x48524947, .product_code = 3, .revision_number = 0x00010000}});
  EXPECT_EQ(refusal(config),
            "BusHand: node 0x21 (finger 1 force/torque sensor) is not the device the configuration names: expected "
            "device type 0x00000194, vendor 0x48524947, product code 0x00000002, revision 0x00010000; found device "
            "type 0x00000194, vendor 0x48524947, product code 0x00000003, revision 0x00010000");
}

TEST(BootUp, ChecksTheSerialNumberWhenTheConfigurationNamesOne) {
  VirtualBusRunConfig config = lift_config();
  // Device 0 is finger 0's joint controller, node 0x10; the emulator's serial is its node id.
  config.control.hand.identities[0] =
      canopen::DeviceIdentity{.vendor_id = 0x48524947, .product_code = 1, .revision_number = 0x00010000,
                              .serial_number = 0x99};
  EXPECT_EQ(refusal(config),
            "BusHand: node 0x10 (finger 0 joint controller) is not the device the configuration names: expected "
            "device type 0x00020192, vendor 0x48524947, product code 0x00000001, revision 0x00010000, serial "
            "0x00000099; found device type 0x00020192, vendor 0x48524947, product code 0x00000001, revision "
            "0x00010000, serial 0x00000010");
  config.control.hand.identities[0]->serial_number = 0x10;
  EXPECT_EQ(refusal(config), "(no error)");
}

// The bus-load budget of the boot-up (docs/protocol.md "Bus load"): it happens before the
// first SYNC, so it takes nothing from the cycle; its wire time, counted by the in-process
// bus's wire with real stuff bits, stays within the worst case handrig-busload's frame formula
// gives for its expedited transfers (two classic 8-byte frames each) and the 3 boot-up
// messages, and the cycle's bus time starts after it.
TEST(BootUp, WireTimeWithinTheWorstCaseOfItsFrames_BeforeTheFirstSync) {
  VirtualBusRunConfig config = lift_config();
  config.wire = can::WireBitrates{.nominal_bit_per_s = 1'000'000, .data_bit_per_s = 5'000'000};
  VirtualBusRun run{config};
  // Per finger bus: joint controller and F/T sensor 4 reads + 2 writes, tactile array one more.
  constexpr std::uint64_t kTransfersPerBus = 6 + 6 + 7;
  const canopen::busload::Bitrates rates{.nominal_bit_per_s = 1'000'000, .data_bit_per_s = 5'000'000};
  const double sdo_frame_us = canopen::busload::frame_time_us(
      canopen::busload::worst_case_frame_bits({.payload_bytes = 8}), rates);
  const double boot_message_us =
      canopen::busload::frame_time_us(canopen::busload::worst_case_frame_bits({.payload_bytes = 1}), rates);
  const double worst_us = 2.0 * kTransfersPerBus * sdo_frame_us + 3.0 * boot_message_us;
  for (std::size_t b = 0; b < 3; ++b) {
    const can::WireCounters& w = run.bus(b).wire_counters();
    const double busy_us = static_cast<double>(w.busy_ns) * 1e-3;
    std::printf("boot-up on bus %zu: %llu frames, %.1f us of wire (worst case of its frames %.1f us)\n", b,
                static_cast<unsigned long long>(w.frames), busy_us, worst_us);
    // The 3 devices' boot-up messages and two frames per transfer.
    EXPECT_EQ(w.frames, 2 * kTransfersPerBus + 3) << "bus " << b;
    EXPECT_LE(busy_us, worst_us) << "bus " << b;
    EXPECT_GT(busy_us, 0.5 * worst_us) << "bus " << b;
  }
  // The cycles' time starts after the boot-up.
  EXPECT_EQ(run.start_ns(), run.now_ns());
}

}  // namespace
}  // namespace handrig::rig_virtual_bus
