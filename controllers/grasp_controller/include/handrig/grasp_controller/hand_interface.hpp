#pragma once
// How the grasp controller meets a hand, knowing no CAN and no plant: in the manner of
// ros2_control's hardware interface (read the cycle's state, write its commands) and of Drake's
// hardware station beside its simulated twin. One cycle of every loop of the rig (rig_loop's
// ControlLoop) is
//
//   hand.read(now, inputs)       cycle k's readings: on the bus SYNC k goes out and its TPDOs
//                                are waited for; in process the plant steps under cycle k-1's
//                                commands and is sampled
//   controller.step(inputs)      GraspController::step, when read() says the hand is ready
//   hand.write(now, record)      cycle k's commands: RPDOs for SYNC k+1, or the plant's command
//
// Two implementations: the hand on the bus (bus_hand::BusHand: bus masters and device
// proxies) and the plant in process (rig_loop::PlantHand). Both allocate nothing and throw
// nothing after construction; what goes wrong in the cycle is returned (HandRead) or counted.

#include "handrig/grasp_controller/grasp_controller.hpp"

#include <chrono>
#include <cstdint>

namespace handrig::grasp_controller {

/// What one read() found.
struct HandRead {
  /// Every finger's joints have been measured at least once: the controller may step (its
  /// first cycle starts the set-points at the measured joints). False: the controller does not
  /// run this cycle and write() gets no record.
  bool ready{false};
  /// Every reading owed to this cycle came (on the bus: each expected TPDO before the wait ran
  /// out; in process: always).
  bool complete{true};
  /// Non-null: the hand cannot go on (the plant's integration failed), and why (a literal).
  const char* failure{nullptr};
  /// The plant step whose state these readings show: signals.csv's and plant.csv's `sync`, the
  /// key that joins the controller's record with the plant's truth.
  std::uint64_t sync{0};
};

class HandInterface {
 public:
  HandInterface() = default;
  HandInterface(const HandInterface&) = delete;
  HandInterface& operator=(const HandInterface&) = delete;
  virtual ~HandInterface() = default;

  /// Bring-up wanted (the devices started, the drives enabled). `now` [us] on the loop's time
  /// base is the controller clock's zero: inputs.time_s counts from it.
  virtual void start(std::chrono::microseconds now) noexcept = 0;
  /// Cycle k at `now` [us]: fills `inputs` (time_s, every finger's readings with their
  /// freshness and the devices' health).
  virtual HandRead read(std::chrono::microseconds now, ControllerInputs& inputs) noexcept = 0;
  /// Cycle k's commands from the controller's record; `record` null where the controller did
  /// not step (the hand holds what it has).
  virtual void write(std::chrono::microseconds now, const CycleRecord* record) noexcept = 0;
  /// The end of a run (on the bus: NMT stop and reset to every device).
  virtual void stop() noexcept = 0;
};

}  // namespace handrig::grasp_controller
