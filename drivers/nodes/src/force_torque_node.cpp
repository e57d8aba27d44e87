#include "handrig/nodes/force_torque_node.hpp"

#include <cmath>

namespace handrig::nodes {

namespace {
constexpr double kForceLimitN = canopen::kWrenchLimitCounts / canopen::kForceCountsPerNewton;
constexpr double kTorqueLimitNm = canopen::kWrenchLimitCounts / canopen::kTorqueCountsPerNewtonMetre;
}  // namespace

ForceTorqueNode::ForceTorqueNode(const ForceTorqueNodeConfig& config, ForceTorqueHardware& hardware)
    : DeviceNode{config.node, canopen::DeviceProfile::force_torque_sensor}, hardware_{&hardware} {}

void ForceTorqueNode::on_reset_application() noexcept {
  offset_ = {};
  tare_active_ = false;
  pending_ = PendingTare::none;
  sample_counter_ = 0;
  active_hardware_fault_ = 0;
}

void ForceTorqueNode::on_receive_pdo(const can::Frame& frame, canopen::MessageKind /*kind*/,
                                     std::chrono::microseconds /*now*/, can::Channel& channel) noexcept {
  canopen::ForceTorqueCommand command{};
  const canopen::CodecStatus status = canopen::decode_force_torque_command(frame, node_id(), command);
  if (status != canopen::CodecStatus::ok) {
    count_malformed();
    if (status == canopen::CodecStatus::wrong_length || status == canopen::CodecStatus::wrong_format) {
      signal_event(canopen::emcy_code::pdo_length_error, {canopen::kEmcyWholeDevice, 0, 0, 0, 0}, channel);
    }
    return;
  }
  pending_ = command == canopen::ForceTorqueCommand::tare ? PendingTare::tare : PendingTare::clear;
}

void ForceTorqueNode::on_sync(const SyncContext& sync, can::Channel& channel) noexcept {
  WrenchReading raw{};
  const HardwareFault fault = hardware_->read(raw);
  if (fault.emcy_code != active_hardware_fault_) {
    if (active_hardware_fault_ != 0) clear_fault(active_hardware_fault_, channel);
    raise_fault(fault, channel);
    active_hardware_fault_ = fault.emcy_code;
  }

  std::array<double, 6> raw_axes{raw.force_n[0],    raw.force_n[1],    raw.force_n[2],
                                 raw.torque_n_m[0], raw.torque_n_m[1], raw.torque_n_m[2]};
  bool any_saturated = false;
  std::uint8_t first_saturated = 0;
  for (std::size_t axis = 0; axis < 6; ++axis) {
    if (raw.saturated[axis] && !any_saturated) {
      any_saturated = true;
      first_saturated = static_cast<std::uint8_t>(axis);
    }
  }
  if (pending_ == PendingTare::tare) {
    if (any_saturated) {
      signal_event(canopen::emcy_code::force_torque_tare_failed, {first_saturated, 0, 0, 0, 0}, channel);
    } else {
      offset_ = raw_axes;
      tare_active_ = true;
    }
  } else if (pending_ == PendingTare::clear) {
    offset_ = {};
    tare_active_ = false;
  }
  pending_ = PendingTare::none;

  canopen::ForceTorqueSample sample{};
  sample.sample_counter = sample_counter_++;
  sample.sync_counter = sync.counter;
  sample.status.tare_active = tare_active_;
  sample.status.sensor_fault = fault.active();
  for (std::size_t axis = 0; axis < 6; ++axis) {
    const double limit = axis < 3 ? kForceLimitN : kTorqueLimitNm;
    double value = raw_axes[axis] - offset_[axis];
    bool saturated = raw.saturated[axis];
    if (!std::isfinite(value)) {
      // Not a reading: report it as a faulty sensor with the axis at zero, never as a number.
      value = 0.0;
      sample.status.sensor_fault = true;
    } else if (saturated || std::fabs(value) > limit) {
      // The device clamps a saturated axis to the range limit and says so (docs/protocol.md).
      value = std::copysign(limit, raw_axes[axis]);
      saturated = true;
    }
    sample.status.saturated[axis] = saturated;
    (axis < 3 ? sample.force_n[axis] : sample.torque_n_m[axis - 3]) = value;
  }
  can::Frame frame{};
  if (canopen::encode_force_torque_sample(node_id(), sample, frame) == canopen::CodecStatus::ok) {
    send(frame, channel);
  }
}

}  // namespace handrig::nodes
