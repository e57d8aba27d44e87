#include "handrig/emulator/plant_bindings.hpp"

#include <algorithm>
#include <cmath>

namespace handrig::emulator {

namespace {
constexpr std::size_t kJoints = canopen::kJointsPerFinger;
// The bus's taxel count (docs/protocol.md), from drivers/canopen, which defines it: this layer
// may not link rig/ (rig_resolve::bus_tactile_scale() gives the same constant to the in-process
// run). The plant's own codes are re-encoded in it.
constexpr double kPascalPerBusCount = canopen::kTactilePressureKpaPerCount * 1e3;
}  // namespace

std::uint8_t error_register_for(std::uint16_t emcy_code) noexcept {
  switch (emcy_code >> 12U) {
    case 0x2: return canopen::error_register::current;
    case 0x3: return canopen::error_register::voltage;
    case 0x4: return canopen::error_register::temperature;
    case 0x8: return canopen::error_register::communication;
    case 0xF: return canopen::error_register::manufacturer;
    default: return canopen::error_register::generic;
  }
}

// ---- joints ------------------------------------------------------------------------------------

PlantJointBinding::PlantJointBinding(std::size_t finger, const hand_plant::HandState& snapshot,
                                     hand_plant::FingerCommand& command, const hand_description::FingerJoints& initial_position_rad)
    : finger_{finger}, snapshot_{&snapshot}, command_{&command} {
  // Before the drive is enabled the brake holds the configured grasp.
  for (std::size_t j = 0; j < kJoints; ++j) demand_rad_[j] = initial_position_rad(static_cast<int>(j));
  update_command();
}

void PlantJointBinding::update_command() noexcept {
  for (std::size_t j = 0; j < kJoints; ++j) {
    joint_servo::JointCommand& c = command_->joints[j];
    if (faults_.frozen[j]) {
      c = {joint_servo::JointCommandMode::position, faults_.frozen_at_rad[j], 0.0};
    } else if (velocity_mode_) {
      c = {joint_servo::JointCommandMode::velocity, 0.0, velocity_rad_per_s_[j]};
    } else {
      c = {joint_servo::JointCommandMode::position, demand_rad_[j], 0.0};
    }
  }
}

void PlantJointBinding::hold_actual() noexcept {
  const hand_plant::FingerState& f = snapshot_->fingers[finger_];
  for (std::size_t j = 0; j < kJoints; ++j) demand_rad_[j] = f.position_rad(static_cast<int>(j));
}

nodes::HardwareFault PlantJointBinding::read(nodes::JointSample& sample) noexcept {
  const hand_plant::FingerState& f = snapshot_->fingers[finger_];
  for (std::size_t j = 0; j < kJoints; ++j) {
    const int jj = static_cast<int>(j);
    sample.position_rad[j] = f.position_rad(jj);
    sample.velocity_rad_per_s[j] = f.velocity_rad_per_s(jj);
    // The demand in force over the step just ended, which the servo's reference reached at its
    // end (first-order hold): a joint that follows shows ~0, one that does not, the gap.
    sample.following_error_rad[j] = velocity_mode_ ? 0.0 : demand_rad_[j] - f.position_rad(jj);
  }
  if (plant_failed_) return {.emcy_code = canopen::emcy_code::internal_software};
  if (faults_.emcy_code != 0) {
    return {.emcy_code = faults_.emcy_code,
            .error_register = error_register_for(faults_.emcy_code),
            .manufacturer = {canopen::kEmcyWholeDevice, 0, 0, 0, 0}};
  }
  return {};
}

void PlantJointBinding::command_position(const nodes::JointArray& position_rad) noexcept {
  velocity_mode_ = false;
  demand_rad_ = position_rad;
  update_command();
}

void PlantJointBinding::command_velocity(const nodes::JointArray& velocity_rad_per_s) noexcept {
  velocity_mode_ = true;
  velocity_rad_per_s_ = velocity_rad_per_s;
  update_command();
}

void PlantJointBinding::set_power_stage(bool energised) noexcept {
  // The servo model has no torque-free mode; a de-energised joint is held by its brake where it
  // is (the demand becomes the actual position), and on energising the drive takes over that
  // demand, so neither switching moves a joint.
  if (energised_ && !energised) {
    hold_actual();
    velocity_mode_ = false;
  }
  energised_ = energised;
  update_command();
}

void PlantJointBinding::quick_stop() noexcept {
  // The quick-stop ramp brings the joint to rest where it is.
  hold_actual();
  velocity_mode_ = false;
  update_command();
}

void PlantJointBinding::set_faults(const JointBindingFaults& faults) noexcept {
  faults_ = faults;
  update_command();
}

// ---- force/torque --------------------------------------------------------------------------------

PlantForceTorqueBinding::PlantForceTorqueBinding(std::size_t finger, const hand_plant::HandState& snapshot)
    : finger_{finger}, snapshot_{&snapshot} {}

std::array<double, 6> PlantForceTorqueBinding::plant_reading() const noexcept {
  const plant_sensors::FtSample& s = snapshot_->fingers[finger_].ft;
  std::array<double, 6> out{};
  for (std::size_t i = 0; i < 6; ++i) out[i] = s.wrench(static_cast<int>(i));
  return out;
}

nodes::HardwareFault PlantForceTorqueBinding::read(nodes::WrenchReading& reading) noexcept {
  const plant_sensors::FtSample& s = snapshot_->fingers[finger_].ft;
  for (std::size_t i = 0; i < 6; ++i) {
    double value = s.wrench(static_cast<int>(i)) + faults_.bias[i];
    bool saturated = (s.saturated_mask & (1U << i)) != 0;
    if (faults_.stuck[i]) {
      value = faults_.stuck_value[i];
      saturated = false;
    }
    if (faults_.saturated[i]) saturated = true;  // the node sends +-limit with the sign of value
    (i < 3 ? reading.force_n[i] : reading.torque_n_m[i - 3]) = value;
    reading.saturated[i] = saturated;
  }
  if (faults_.emcy_code != 0) {
    return {.emcy_code = faults_.emcy_code,
            .error_register = error_register_for(faults_.emcy_code),
            .manufacturer = {canopen::kEmcyWholeDevice, 0, 0, 0, 0}};
  }
  return {};
}

// ---- tactile -------------------------------------------------------------------------------------

PlantTactileBinding::PlantTactileBinding(std::size_t finger, const hand_plant::HandState& snapshot,
                                         double pascal_per_plant_code)
    : finger_{finger}, snapshot_{&snapshot}, pascal_per_code_{pascal_per_plant_code} {}

void PlantTactileBinding::plant_image(std::array<std::uint8_t, canopen::kTaxelsPerScan>& out) const noexcept {
  const hand_description::TactileImage& codes = snapshot_->fingers[finger_].tactile;
  for (std::size_t k = 0; k < out.size(); ++k) {
    const double counts = std::round(static_cast<double>(codes[k]) * pascal_per_code_ / kPascalPerBusCount);
    out[k] = static_cast<std::uint8_t>(std::min(counts, 255.0));
  }
}

nodes::HardwareFault PlantTactileBinding::read(nodes::TactileImage& image) noexcept {
  if (faults_.stuck) {
    image.taxels = faults_.stuck_image;
  } else {
    plant_image(image.taxels);
  }
  if (faults_.bias_counts != 0) {
    for (std::uint8_t& t : image.taxels) t = static_cast<std::uint8_t>(std::clamp(t + faults_.bias_counts, 0, 255));
  }
  if (faults_.saturated) image.taxels.fill(255);
  image.scan_overrun = false;
  if (faults_.emcy_code != 0) {
    // A taxel fault names the taxel in bytes 1, 2; the emulator's stands for the whole array.
    return {.emcy_code = faults_.emcy_code,
            .error_register = error_register_for(faults_.emcy_code),
            .manufacturer = {canopen::kEmcyWholeDevice, 0, 0, 0, 0}};
  }
  return {};
}

}  // namespace handrig::emulator
