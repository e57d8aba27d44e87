#pragma once
// An experiment without the bus: the controller of controllers/grasp_controller against the plant
// of plant_models/hand_plant (PlantHand) in the rig's one control loop (ControlLoop), with the timing
// the bus gives them (SYNC k: the plant advances one step with the commands of cycle k-1, then
// it is sampled, then the controller computes cycle k). It answers "is the control law right"
// apart from "is the bus right"; the bus version runs the same loop against the emulators
// (`rig control`, bus_hand::BusHand).
//
// The configuration is taken as given: the controller's model of the hand and the object (its
// geometry, the object's radius and start, the fingertip's radius, gravity, the cycle, the
// tactile codes' scale) must be the plant's, and the constructor refuses one that is not, naming
// the field; rig_resolve::in_process_config is the one place that sets both from an experiment.
// What the controller believes of the object's mass and friction may differ from the truth: an
// experiment sets them apart (controller.object_mass_kg, controller.mu) to test a misjudgement.

#include "handrig/grasp_controller/grasp_controller.hpp"
#include "handrig/hand_plant/hand_plant.hpp"
#include "handrig/rig_loop/control_loop.hpp"
#include "handrig/rig_loop/plant_hand.hpp"
#include "handrig/rig_loop/run_end.hpp"

#include <array>
#include <memory>

namespace handrig::rig_loop {

/// Contacts (u_o, v_o) [rad] given in any order, each given to the finger whose base is nearest
/// in longitude (greedily, in the fingers' order); the other fields keep their defaults.
InitialGrasp nearest_finger_grasp(const hand_description::HandGeometry& geometry,
                                  const std::array<manipulation::Vec2, hand_description::kFingers>& contacts_rad);

/// The paper's first experiment's contacts, each given to the finger whose base is nearest in
/// longitude (the paper lists them in its own order).
InitialGrasp paper_initial_grasp(const hand_description::HandGeometry& geometry);

struct InProcessConfig {
  hand_plant::HandPlantConfig plant{};
  grasp_controller::GraspControllerConfig controller{};
  InitialGrasp grasp{};
  int tactile_period_cycles{10};
  /// Stop after this much time [s] even if the controller has not finished (EndRule).
  double max_duration_s{30.0};
  /// In fault, keep running this long [s] to show the reaction, then stop (EndRule).
  double run_on_after_fault_s{1.0};
};

/// One cycle's view for a recorder: the controller's record and the plant's truth.
struct InProcessSample {
  const grasp_controller::CycleRecord* controller{nullptr};
  const hand_plant::HandState* plant{nullptr};
};

class InProcessRun {
 public:
  /// Builds plant and controller and places the grasp. Throws std::invalid_argument /
  /// std::runtime_error (an unreachable grasp) with a message naming what is wrong.
  explicit InProcessRun(const InProcessConfig& config);
  ~InProcessRun();
  InProcessRun(const InProcessRun&) = delete;
  InProcessRun& operator=(const InProcessRun&) = delete;

  /// One cycle of the loop. Returns false once the run is over by the end rule (end_rule():
  /// releasing reached, the fault shown for run_on_after_fault_s, or max_duration_s) or the
  /// plant failed (then the rule is stopped with that reason, and the cycle has no new record).
  bool step() noexcept;
  [[nodiscard]] const EndRule& end_rule() const noexcept { return loop_->end_rule(); }
  [[nodiscard]] InProcessSample sample() const noexcept;
  [[nodiscard]] const grasp_controller::GraspController& controller() const noexcept { return *controller_; }
  [[nodiscard]] const hand_plant::HandPlant& plant() const noexcept { return hand_->plant(); }
  [[nodiscard]] PlantHand& hand() noexcept { return *hand_; }
  [[nodiscard]] ControlLoop& loop() noexcept { return *loop_; }
  [[nodiscard]] const ControlLoop& loop() const noexcept { return *loop_; }
  /// Fault injection for the in-process checks (PlantHand::set_force_sensor_silent).
  void set_force_sensor_silent(std::size_t finger, bool silent, bool lost) noexcept {
    hand_->set_force_sensor_silent(finger, silent, lost);
  }
  [[nodiscard]] bool plant_failed() const noexcept { return loop_->last_read().failure != nullptr; }
  [[nodiscard]] long cycles() const noexcept { return static_cast<long>(loop_->cycles()); }
  /// Wall time of the last cycle's controller step and write [us] (not the plant's step): the
  /// in-process counterpart of a cycle's computation from receive to send.
  [[nodiscard]] double last_controller_compute_us() const noexcept { return loop_->last_compute_us(); }

 private:
  InProcessConfig config_{};
  std::unique_ptr<PlantHand> hand_;
  std::unique_ptr<grasp_controller::GraspController> controller_;
  std::unique_ptr<ControlLoop> loop_;
};

}  // namespace handrig::rig_loop
