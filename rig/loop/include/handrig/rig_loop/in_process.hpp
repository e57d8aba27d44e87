#pragma once
// An experiment without the bus: the controller of controllers/grasp_controller and the plant of
// plant_models/hand stepped alternately in one process, with the same timing the bus gives them
// (SYNC k: the plant advances one step with the commands of cycle k-1, then it is sampled, then
// the controller computes cycle k). It answers "is the control law right" apart from "is the bus
// right", and it is how the issue's in-process checks run; the bus version runs the same
// controller against the emulators (`rig run`).
//
// The readings are what the devices would send: joint positions, the F/T sample in the sensor
// frame, and a tactile scan every `tactile_period_cycles` cycles, in the plant's tactile codes
// (rig_resolve::in_process_config makes them the bus's 8-bit codes).
//
// The configuration is taken as given: the controller's model of the hand and the object (its
// geometry, the object's radius, mass and start, the fingertip's radius, gravity, the cycle, the
// tactile codes' scale) must be the plant's, and the constructor refuses one that is not, naming
// the field; rig_resolve::in_process_config is the one place that sets both from an experiment.

#include "handrig/grasp_controller/grasp_controller.hpp"
#include "handrig/plant/hand_plant.hpp"
#include "handrig/rig_loop/run_end.hpp"

#include <array>
#include <memory>

namespace handrig::rig_loop {

/// Where the fingers touch the object at the start (paper's alpha_o = (u_o, v_o), u_o = 0 the
/// equator), one per finger.
struct InitialGrasp {
  /// 0.40 m: at the documented 0.56 m the grasp puts each wrist at a singularity (joints 4 and
  /// 6 coaxial), and a 100 mm lift from 0.40 m stays clear of it (docs/manipulation.md).
  kin::Vec3 object_center_w_m{0.0, 0.0, 0.40};
  /// (u_o, v_o) [rad] per finger (fingers in the hand description's order).
  std::array<manip::Vec2, hand::kFingers> alpha_o{};
  /// The fingertips start this far inside the sphere [m], so the first grasp holds.
  double squeeze_depth_m{0.5e-3};
};

/// Contacts (u_o, v_o) [rad] given in any order, each given to the finger whose base is nearest
/// in longitude (greedily, in the fingers' order); the other fields keep their defaults.
InitialGrasp nearest_finger_grasp(const hand::HandGeometry& geometry,
                                  const std::array<manip::Vec2, hand::kFingers>& contacts_rad);

/// The paper's first experiment's contacts, each given to the finger whose base is nearest in
/// longitude (the paper lists them in its own order).
InitialGrasp paper_initial_grasp(const hand::HandGeometry& geometry);

struct InProcessConfig {
  plant::HandPlantConfig plant{};
  control::GraspControllerConfig controller{};
  InitialGrasp grasp{};
  int tactile_period_cycles{10};
  /// Stop after this much time [s] even if the controller has not finished (EndRule).
  double max_duration_s{30.0};
  /// In fault, keep running this long [s] to show the reaction, then stop (EndRule).
  double run_on_after_fault_s{1.0};
};

/// One cycle's view for a recorder: the controller's record and the plant's truth.
struct InProcessSample {
  const control::CycleRecord* controller{nullptr};
  const plant::HandState* plant{nullptr};
};

class InProcessRun {
 public:
  /// Builds plant and controller and places the grasp. Throws std::invalid_argument /
  /// std::runtime_error (an unreachable grasp) with a message naming what is wrong.
  explicit InProcessRun(const InProcessConfig& config);
  ~InProcessRun();
  InProcessRun(const InProcessRun&) = delete;
  InProcessRun& operator=(const InProcessRun&) = delete;

  /// One cycle. Returns false once the run is over by the end rule (end_rule(): releasing
  /// reached, the fault shown for run_on_after_fault_s, or max_duration_s) or the plant failed
  /// (then the rule is stopped with that reason, and the cycle has no new record).
  bool step() noexcept;
  [[nodiscard]] const EndRule& end_rule() const noexcept { return end_; }
  [[nodiscard]] InProcessSample sample() const noexcept;
  [[nodiscard]] const control::GraspController& controller() const noexcept;
  [[nodiscard]] const plant::HandPlant& plant() const noexcept;
  /// Fault injection for the in-process checks: the finger's F/T sensor stops answering (its
  /// readings arrive stale) and, if `lost`, its devices are reported lost.
  void set_force_sensor_silent(std::size_t finger, bool silent, bool lost) noexcept;
  [[nodiscard]] bool plant_failed() const noexcept { return plant_failed_; }
  [[nodiscard]] long cycles() const noexcept { return cycle_; }
  /// Wall time of the last cycle's controller step (GraspController::step only, not the plant)
  /// [us]: the in-process counterpart of a cycle's computation from receive to send.
  [[nodiscard]] double last_controller_compute_us() const noexcept { return controller_compute_us_; }

 private:
  InProcessConfig config_{};
  std::unique_ptr<plant::HandPlant> plant_;
  std::unique_ptr<control::GraspController> controller_;
  control::ControllerInputs inputs_{};
  plant::HandCommand command_{};
  const control::CycleRecord* record_{nullptr};
  std::array<bool, hand::kFingers> ft_silent_{};
  std::array<bool, hand::kFingers> ft_lost_{};
  EndRule end_;
  long cycle_{0};
  double controller_compute_us_{0.0};
  bool plant_failed_{false};
};

}  // namespace handrig::rig_loop
