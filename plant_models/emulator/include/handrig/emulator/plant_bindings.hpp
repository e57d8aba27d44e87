#pragma once
// The hardware interfaces of drivers/nodes (JointHardware, ForceTorqueHardware, TactileHardware)
// implemented over the shared HandPlant: each binding reads one finger's part of a HandState
// snapshot (taken by the emulator at each SYNC, after the plant's step) and writes its
// finger's part of the HandCommand the plant steps with next. Hardware-level faults live here,
// so the device node reacts to them as to real electronics.
//
// Conversions (docs/emulator.md "Bindings"):
//  * joints: positions and velocities as the plant has them [rad, rad/s]; following error =
//    position demand in force - actual position (0 in velocity mode). A CSP set-point becomes a
//    position command with no velocity feed-forward; CSV a velocity command. The servo model has
//    no torque-free mode: at power-on the joints hold the configured grasp (as if commanded);
//    de-energising or a quick stop holds each joint where it is (the brake); energising keeps the
//    demand, so bring-up does not move a joint.
//  * F/T: the plant's measured wrench (sensor frame, force first) and its saturation mask, as is.
//  * tactile: plant code c (bits-bit, full scale P) -> pressure c * P / (2^bits - 1) [Pa] ->
//    bus count round(p / 400 Pa), at most 255 (canopen::kTactilePressureKpaPerCount).
// Everything here runs in the node's SYNC handler: noexcept, no allocation.

#include <array>
#include <cstdint>

#include "handrig/nodes/hardware.hpp"
#include "handrig/hand_plant/hand_plant.hpp"

namespace handrig::emulator {

/// Hardware faults of one joint controller (set by the emulator's fault schedule).
struct JointBindingFaults {
  std::uint16_t emcy_code{0};  ///< 0: none
  std::array<bool, canopen::kJointsPerFinger> frozen{};  ///< stop_following per joint
  nodes::JointArray frozen_at_rad{};                     ///< where a frozen joint is held
};

class PlantJointBinding final : public nodes::JointHardware {
 public:
  /// `snapshot` and `command` (the finger's part of the emulator's HandCommand) must outlive this.
  PlantJointBinding(std::size_t finger, const hand_plant::HandState& snapshot, hand_plant::FingerCommand& command,
                    const hand_description::FingerJoints& initial_position_rad);

  nodes::HardwareFault read(nodes::JointSample& sample) noexcept override;
  void command_position(const nodes::JointArray& position_rad) noexcept override;
  void command_velocity(const nodes::JointArray& velocity_rad_per_s) noexcept override;
  void set_power_stage(bool energised) noexcept override;
  void quick_stop() noexcept override;

  void set_faults(const JointBindingFaults& faults) noexcept;
  /// The plant failed to step: report internal_software (0x6100) from now on.
  void set_plant_failed(bool failed) noexcept { plant_failed_ = failed; }
  [[nodiscard]] const nodes::JointArray& position_demand_rad() const noexcept { return demand_rad_; }
  [[nodiscard]] bool energised() const noexcept { return energised_; }
  [[nodiscard]] bool velocity_mode() const noexcept { return velocity_mode_; }

 private:
  void hold_actual() noexcept;
  void update_command() noexcept;

  std::size_t finger_{0};
  const hand_plant::HandState* snapshot_{nullptr};
  hand_plant::FingerCommand* command_{nullptr};
  nodes::JointArray demand_rad_{};
  nodes::JointArray velocity_rad_per_s_{};
  bool velocity_mode_{false};
  bool energised_{false};
  bool plant_failed_{false};
  JointBindingFaults faults_{};
};

/// Hardware faults of one F/T sensor.
struct ForceTorqueBindingFaults {
  std::uint16_t emcy_code{0};
  std::array<bool, 6> stuck{};        ///< per axis Fx..Tz: read stuck_value instead
  std::array<double, 6> stuck_value{};
  std::array<bool, 6> saturated{};    ///< per axis: the converter reports clipping
  std::array<double, 6> bias{};       ///< added [N, N*m]
};

class PlantForceTorqueBinding final : public nodes::ForceTorqueHardware {
 public:
  PlantForceTorqueBinding(std::size_t finger, const hand_plant::HandState& snapshot);
  nodes::HardwareFault read(nodes::WrenchReading& reading) noexcept override;
  void set_faults(const ForceTorqueBindingFaults& faults) noexcept { faults_ = faults; }
  /// The plant's reading now, before faults: Fx..Tz [N, N*m] (what a stuck fault freezes).
  [[nodiscard]] std::array<double, 6> plant_reading() const noexcept;

 private:
  std::size_t finger_{0};
  const hand_plant::HandState* snapshot_{nullptr};
  ForceTorqueBindingFaults faults_{};
};

/// Hardware faults of one tactile array.
struct TactileBindingFaults {
  std::uint16_t emcy_code{0};
  bool stuck{false};
  std::array<std::uint8_t, canopen::kTaxelsPerScan> stuck_image{};
  bool saturated{false};  ///< every taxel reads full scale (255)
  int bias_counts{0};     ///< added to every taxel, result kept within 0..255
};

class PlantTactileBinding final : public nodes::TactileHardware {
 public:
  /// `pascal_per_plant_code`: the plant's tactile scaling, full scale / (2^bits - 1) [Pa].
  PlantTactileBinding(std::size_t finger, const hand_plant::HandState& snapshot, double pascal_per_plant_code);
  nodes::HardwareFault read(nodes::TactileImage& image) noexcept override;
  void set_faults(const TactileBindingFaults& faults) noexcept { faults_ = faults; }
  /// The plant's image now in bus counts, before faults.
  void plant_image(std::array<std::uint8_t, canopen::kTaxelsPerScan>& out) const noexcept;

 private:
  std::size_t finger_{0};
  const hand_plant::HandState* snapshot_{nullptr};
  double pascal_per_code_{0.0};
  TactileBindingFaults faults_{};
};

/// The EMCY error register bits that go with an EMCY code (CiA 301 by the code's first digit).
[[nodiscard]] std::uint8_t error_register_for(std::uint16_t emcy_code) noexcept;

}  // namespace handrig::emulator
