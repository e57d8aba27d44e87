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
  last_sample_ = {};
  gain_ppm_.fill(1'000'000);
  filter_length_ = 1;
  filter_next_ = 0;
  filter_filled_ = 0;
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
  // Calibration, then the moving average (objects 0x2113, 0x2112). With the power-on values
  // (gain 1, one sample) the reading is the raw one, bit for bit.
  for (std::size_t axis = 0; axis < 6; ++axis) {
    if (gain_ppm_[axis] != 1'000'000) raw_axes[axis] *= static_cast<double>(gain_ppm_[axis]) * 1e-6;
  }
  if (filter_length_ > 1) {
    filter_ring_[filter_next_] = raw_axes;
    filter_next_ = (filter_next_ + 1) % filter_length_;
    if (filter_filled_ < filter_length_) ++filter_filled_;
    for (std::size_t axis = 0; axis < 6; ++axis) {
      double sum = 0.0;
      for (std::size_t i = 0; i < filter_filled_; ++i) sum += filter_ring_[i][axis];
      raw_axes[axis] = sum / static_cast<double>(filter_filled_);
    }
  }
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
  last_sample_ = sample;
}

bool ForceTorqueNode::read_profile_object(canopen::SdoMultiplexer m, std::int64_t& value) const noexcept {
  namespace o = canopen::object;
  const auto per_unit = [](std::size_t axis) {
    return axis < 3 ? canopen::kForceCountsPerNewton : canopen::kTorqueCountsPerNewtonMetre;
  };
  const std::size_t axis = m.sub_index == 0 ? 0 : m.sub_index - 1U;
  switch (m.index) {
    case o::wrench:
      if (m.sub_index == 0) return false;
      value = std::llround((axis < 3 ? last_sample_.force_n[axis] : last_sample_.torque_n_m[axis - 3]) * per_unit(axis));
      return true;
    case o::sample_counter: value = last_sample_.sample_counter; return true;
    case o::ft_status: {
      std::int64_t bits = 0;
      for (std::size_t a = 0; a < 6; ++a) bits |= last_sample_.status.saturated[a] ? (1 << a) : 0;
      if (last_sample_.status.tare_active) bits |= 1 << 8;
      if (last_sample_.status.sensor_fault) bits |= 1 << 15;
      value = bits;
      return true;
    }
    case o::tare_offset:
      if (m.sub_index == 0) return false;
      value = std::llround(offset_[axis] * per_unit(axis));
      return true;
    case o::filter_length: value = filter_length_; return true;
    case o::calibration_gain:
      if (m.sub_index == 0) return false;
      value = gain_ppm_[axis];
      return true;
    default: return DeviceNode::read_profile_object(m, value);
  }
}

std::uint32_t ForceTorqueNode::write_profile_object(canopen::SdoMultiplexer m, std::int64_t value,
                                                    can::Channel& channel) noexcept {
  namespace o = canopen::object;
  switch (m.index) {
    case o::tare_command:
      // As the RPDO's: applied at the next SYNC (1 tare, 2 clear; the entry's range).
      pending_ = value == 1 ? PendingTare::tare : PendingTare::clear;
      return 0;
    case o::filter_length:
      filter_length_ = static_cast<std::uint8_t>(value);
      filter_next_ = 0;
      filter_filled_ = 0;
      return 0;
    case o::calibration_gain:
      if (m.sub_index == 0) return canopen::sdo_abort::write_of_read_only;
      gain_ppm_[m.sub_index - 1U] = static_cast<std::int32_t>(value);
      return 0;
    default: return DeviceNode::write_profile_object(m, value, channel);
  }
}

}  // namespace handrig::nodes
