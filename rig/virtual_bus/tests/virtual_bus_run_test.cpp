// The controller against the emulated hand on the in-process bus, lockstep on the bus's clock,
// with and without a wire. Expected values: the paper's limits for the lift (graded against the
// emulator's plant, the truth the controller does not see), and for the timing the bus-load
// calculator's worst-case figures (drivers/canopen, an independent count of the same frames)
// and the SYNC period.
#include "handrig/rig_virtual_bus/virtual_bus_run.hpp"
#include "handrig/rig_virtual_bus/real_time_run.hpp"
#include "handrig/can/wire_timing.hpp"
#include "handrig/canopen/busload.hpp"

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cstdio>
#include <span>
#include <cmath>
#include <string>
#include <vector>

namespace handrig::rig_virtual_bus {
namespace {

rig_experiment::ManipulationExperiment lift(const std::string& layout, double max_duration_s) {
  const std::string path = std::string{HANDRIG_EXPERIMENTS_DIR} + "/paper-lift.yaml";
  rig_experiment::ManipulationExperiment e = rig_experiment::parse_manipulation(YAML::LoadFile(path), path);
  e.bus_layout = layout;
  e.max_duration_s = max_duration_s;
  return e;
}

struct Outcome {
  std::uint64_t cycles{0};
  std::uint64_t stepped{0};
  std::uint64_t late_commands{0};  ///< commands delivered after the next SYNC was due
  std::int64_t max_feedback_ns{0};
  std::int64_t max_command_ns{0};
  std::int64_t max_sync_late_ns{0};
  double worst_truth_error_mm{0.0};
};

Outcome run(VirtualBusRun& r) {
  Outcome o;
  const std::int64_t period_ns = r.period().count() * 1000;
  while (r.cycle()) {
  }
  r.finish();
  for (const CycleTiming& t : r.timings()) {
    ++o.cycles;
    if (!t.stepped) continue;
    ++o.stepped;
    o.max_feedback_ns = std::max(o.max_feedback_ns, t.feedback_in_ns - t.sync_sent_ns);
    if (t.commands_delivered_ns > 0) {
      o.max_command_ns = std::max(o.max_command_ns, t.commands_delivered_ns - t.sync_sent_ns);
      if (t.commands_delivered_ns > t.sync_due_ns + period_ns) ++o.late_commands;
    }
    o.max_sync_late_ns = std::max(o.max_sync_late_ns, t.sync_sent_ns - t.sync_due_ns);
  }
  return o;
}

double worst_average_load_per_finger() {
  const std::string path = std::string{HANDRIG_BUSLOAD_CONFIG_DIR} + "/busload_per_finger.yaml";
  std::FILE* f = std::fopen(path.c_str(), "rb");
  std::string text;
  char buffer[4096];
  for (std::size_t n; f != nullptr && (n = std::fread(buffer, 1, sizeof buffer, f)) > 0;) text.append(buffer, n);
  if (f != nullptr) std::fclose(f);
  return canopen::busload::compute_bus_load(canopen::busload::parse_schedules_yaml(text).at(0)).average_load;
}

/// Over the cycles' time, without the boot-up before the first SYNC.
double utilization(const VirtualBusRun& r, std::size_t b) {
  return static_cast<double>(r.bus(b).wire_counters().busy_ns - r.wire_before_cycles(b).busy_ns) /
         static_cast<double>(r.now_ns() - r.start_ns());
}

// Bus per finger at 1 kHz: handrig-busload puts each bus at 49.9 % (worst-case stuffing) and
// its busiest cycle at 65.6 %: every cycle's SYNC, feedback and commands fit in the period.
TEST(VirtualBusRun, BusPerFingerAtOneKilohertzIsOnTime) {
  VirtualBusRun r{virtual_bus_config(lift("bus_per_finger", 1.0))};
  const Outcome o = run(r);
  EXPECT_EQ(o.cycles, 1000U);
  EXPECT_EQ(o.late_commands, 0U);
  EXPECT_LT(o.max_command_ns, 1'000'000);
  // A SYNC waits only in the first cycle, behind the bring-up's frames (NMT, the drives'
  // enable sequence); after it every SYNC goes out when due.
  for (const CycleTiming& t : r.timings()) {
    if (t.cycle > 0) {
      ASSERT_EQ(t.sync_sent_ns, t.sync_due_ns) << t.cycle;
    }
  }
  // The wire's occupation, counted from each frame's own stuff bits, lies below the worst case
  // and above it less the stuff bits that the worst case adds (at most a fifth: 0.8 x).
  const double worst = worst_average_load_per_finger();
  for (std::size_t b = 0; b < r.bus_count(); ++b) {
    EXPECT_LE(utilization(r, b), worst) << b;
    EXPECT_GE(utilization(r, b), 0.8 * worst) << b;
  }
}

// One bus at 1 kHz: handrig-busload refuses it (136.7 % average). On the wire the cycle cannot
// be kept: every cycle's commands arrive after the next SYNC was due, and the SYNCs fall ever
// further behind their due times.
TEST(VirtualBusRun, OneBusAtOneKilohertzMissesEveryCycle) {
  VirtualBusRun r{virtual_bus_config(lift("one_bus", 1.0))};
  const Outcome o = run(r);
  EXPECT_EQ(o.cycles, 1000U);
  EXPECT_EQ(o.late_commands, o.stepped);
  EXPECT_GT(utilization(r, 0), 0.99);
  const std::span<const CycleTiming> t = r.timings();
  ASSERT_GT(t.size(), 500U);
  const auto late = [](const CycleTiming& c) { return c.sync_sent_ns - c.sync_due_ns; };
  EXPECT_GT(late(t[500]), late(t[100]));
  EXPECT_GT(late(t[t.size() - 1]), late(t[500]));
  // Each cycle takes more than a period of wire time: 500 cycles fall behind by more than
  // 500 x 0.2 ms (the average load is at least 1.2 x the period: 136.7 % worst case, 0.8 x of
  // it at the least).
  EXPECT_GT(late(t[t.size() - 1]) - late(t[t.size() - 501]), 500 * 200'000);
}

// The wire changes when frames arrive, not what is in them or in which order each device's
// frames come: where nothing is late (bus per finger) the lift is the lift without a wire, to
// the last bit, and it meets the paper's limits against the emulator's plant.
TEST(VirtualBusRun, LiftOnTheWireIsTheLiftWithoutIt) {
  rig_experiment::ManipulationExperiment with_wire = lift("bus_per_finger", 0.0);
  with_wire.max_duration_s = 11.6;
  rig_experiment::ManipulationExperiment without = with_wire;
  without.bus_wire.reset();
  VirtualBusRun a{virtual_bus_config(with_wire)};
  VirtualBusRun b{virtual_bus_config(without)};
  const Outcome oa = run(a);
  (void)run(b);
  EXPECT_EQ(oa.late_commands, 0U);
  const nlohmann::json sa = a.loop().summary_json("newton-recursive", {});
  const nlohmann::json sb = b.loop().summary_json("newton-recursive", {});
  EXPECT_EQ(sa["status"], "completed");
  EXPECT_LT(sa["force_tracking_error_n"]["max"].get<double>(), 1.0);
  EXPECT_LT(sa["object_position_error_mm"]["max"].get<double>(), 1.0);
  EXPECT_EQ(sa["truth"]["cycles_without"], 0);
  EXPECT_EQ(sa["force_tracking_error_n"], sb["force_tracking_error_n"]);
  EXPECT_EQ(sa["object_position_error_mm"], sb["object_position_error_mm"]);
  EXPECT_EQ(sa["cycles"], sb["cycles"]);
  EXPECT_EQ(b.bus(0).wire_counters().frames, 0U);
}

/// The shortest a frame can take from its first bit to its delivery whatever its bits: its
/// time on the wire without any stuff bit (each counted at the nominal rate, the slower) and
/// without the intermission.
std::int64_t shortest_delivery_ns(const can::Frame& f, const can::WireBitrates& rates) {
  const can::WireBits bits = can::wire_bits(f);
  return can::wire_time_ns(bits, rates) -
         static_cast<std::int64_t>((bits.stuff_bits + can::kIntermissionBits) * 1e9 / rates.nominal_bit_per_s);
}

can::Frame shaped(std::uint32_t id, std::uint8_t len, bool fd) {
  can::Frame f{};
  f.id = id;
  f.len = len;
  f.fd = fd;
  f.bitrate_switch = fd;
  return f;
}

// Real time, one second of the lift on this machine as it is (no assertion on how late the
// scheduler made anything: that is the benchmark's and docs/'s). What the wire makes true
// whatever the scheduler does: no cycle's feedback arrives sooner than a SYNC and a joint
// feedback frame take on the wire, no cycle's commands sooner than a SYNC and a joint command.
TEST(RealTimeRun, NoCycleIsFasterThanItsFramesOnTheWire) {
  RealTimeRunConfig config{.sides = virtual_bus_config(lift("bus_per_finger", 1.0)), .lock_memory = false};
  RealTimeRun r{config};
  r.run(nullptr);
  const can::WireBitrates rates = *config.sides.wire;
  const std::int64_t sync = shortest_delivery_ns(shaped(0x080, 1, false), rates);
  const std::int64_t feedback = sync + shortest_delivery_ns(shaped(0x190, 64, true), rates);
  const std::int64_t command = sync + shortest_delivery_ns(shaped(0x210, 32, true), rates);
  ASSERT_GT(sync, 40'000);  // 55 bits at 1 Mbit/s, less stuff and the intermission
  EXPECT_EQ(r.timings().size(), r.loop().cycles());
  std::uint64_t checked = 0;
  for (const CycleTiming& t : r.timings()) {
    if (!t.stepped) continue;
    if (t.complete) {
      EXPECT_GE(t.feedback_in_ns - t.sync_sent_ns, feedback) << t.cycle;
    }
    if (t.commands_delivered_ns > 0) {
      EXPECT_GE(t.commands_delivered_ns - t.sync_sent_ns, command) << t.cycle;
      ++checked;
    }
  }
  EXPECT_GT(checked, 100U);
  EXPECT_EQ(r.emulator().real_time_wake_lateness().count, r.emulator().counters().real_time_steps);
  EXPECT_GT(r.emulator().counters().real_time_steps, 100U);
}

}  // namespace
}  // namespace handrig::rig_virtual_bus
