#pragma once
// The plant in process as the grasp controller meets a hand (grasp_controller::HandInterface), with the
// timing the bus gives it: read() of cycle k steps the plant once under cycle k-1's commands
// (none before cycle 0) and samples it; write() turns the cycle's commands into the plant's. The
// readings are what the devices would send: joint positions, the F/T sample in the sensor frame,
// and a tactile scan every `tactile_period_cycles` cycles, in the plant's tactile codes
// (rig_resolve::in_process_config makes them the bus's 8-bit codes).
//
// It is also the loop's TruthSource: the plant's state as plant.csv's row. Set-up throws; the
// cycle allocates nothing and throws nothing.

#include "handrig/grasp_controller/hand_interface.hpp"
#include "handrig/hand_plant/hand_plant.hpp"
#include "handrig/rig_loop/control_loop.hpp"
#include "handrig/rig_loop/signals.hpp"

#include <array>
#include <memory>

namespace handrig::rig_loop {

/// Where the fingers touch the object at the start (paper's alpha_o = (u_o, v_o), u_o = 0 the
/// equator), one per finger.
struct InitialGrasp {
  /// 0.40 m: at the documented 0.56 m the grasp puts each wrist at a singularity (joints 4 and
  /// 6 coaxial), and a 100 mm lift from 0.40 m stays clear of it (docs/manipulation.md).
  kinematics::Vec3 object_center_w_m{0.0, 0.0, 0.40};
  /// (u_o, v_o) [rad] per finger (fingers in the hand description's order).
  std::array<manipulation::Vec2, hand_description::kFingers> alpha_o{};
  /// The fingertips start this far inside the sphere [m], so the first grasp holds.
  double squeeze_depth_m{0.5e-3};
};

class PlantHand final : public grasp_controller::HandInterface, public TruthSource {
 public:
  /// Builds the plant and places the grasp. Throws std::invalid_argument / std::runtime_error (an
  /// unreachable grasp) with a message naming what is wrong.
  PlantHand(const hand_plant::HandPlantConfig& plant, const InitialGrasp& grasp, int tactile_period_cycles);
  ~PlantHand() override;

  void start(std::chrono::microseconds now) noexcept override;
  /// The controller's time is the plant's: steps x sync_period_s (`now` is not needed).
  grasp_controller::HandRead read(std::chrono::microseconds now, grasp_controller::ControllerInputs& inputs) noexcept override;
  /// No command for a finger: a CSP drive holds its last set-point; a CSV drive's RPDO watchdog
  /// stops it. CSP carries positions only (no velocity feed-forward), as on the bus.
  void write(std::chrono::microseconds now, const grasp_controller::CycleRecord* record) noexcept override;
  void stop() noexcept override {}
  const rig_record::PlantTruthSample* truth(std::uint64_t sync) noexcept override;

  /// Fault injection for the in-process checks: the finger's F/T sensor stops answering (its
  /// readings arrive stale) and, if `lost`, its devices are reported lost.
  void set_force_sensor_silent(std::size_t finger, bool silent, bool lost) noexcept;
  [[nodiscard]] const hand_plant::HandPlant& plant() const noexcept { return *plant_; }
  /// Plant steps so far: one per read after the first.
  [[nodiscard]] std::uint64_t steps() const noexcept { return reads_ > 0 ? reads_ - 1 : 0; }

 private:
  std::unique_ptr<hand_plant::HandPlant> plant_;
  TruthCharts charts_;
  int tactile_period_cycles_{10};
  hand_plant::HandCommand command_{};
  std::array<bool, hand_description::kFingers> ft_silent_{};
  std::array<bool, hand_description::kFingers> ft_lost_{};
  rig_record::PlantTruthSample truth_{};
  std::uint64_t reads_{0};
};

}  // namespace handrig::rig_loop
