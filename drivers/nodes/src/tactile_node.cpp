#include "handrig/nodes/tactile_node.hpp"

#include <stdexcept>

namespace handrig::nodes {

namespace {
/// Object 0x2200's upper limit [SYNCs]: 1 s at the 1 kHz cycle.
constexpr std::uint32_t kMaxScanPeriod = 1000;

const TactileNodeConfig& validated(const TactileNodeConfig& config) {
  if (config.schedule.period_sync_cycles < canopen::kTactileFramesPerScan) {
    throw std::invalid_argument{"TactileNode: schedule.period_sync_cycles must be at least 5"};
  }
  return config;
}
}  // namespace

TactileNode::TactileNode(const TactileNodeConfig& config, TactileHardware& hardware)
    : DeviceNode{validated(config).node, canopen::DeviceProfile::tactile_array},
      hardware_{&hardware},
      initial_schedule_{config.schedule},
      schedule_{config.schedule} {
  if (config.schedule.period_sync_cycles > kMaxScanPeriod) {
    throw std::invalid_argument{"TactileNode: schedule.period_sync_cycles must be at most 1000"};
  }
}

void TactileNode::on_reset_application() noexcept {
  next_scan_counter_ = 0;
  active_hardware_fault_ = 0;
  schedule_ = initial_schedule_;
  threshold_ = 0;
  frame_sent_ = false;
  last_frame_index_ = 0;
}

void TactileNode::on_nmt_state_changed(canopen::NmtState /*from*/, canopen::NmtState to,
                                       can::Channel& /*channel*/) noexcept {
  // Every period of operation starts with a scan at its first SYNC.
  if (to == canopen::NmtState::operational) {
    cycle_in_period_ = 0;
    scan_started_ = false;
  }
}

void TactileNode::on_receive_pdo(const can::Frame& /*frame*/, canopen::MessageKind /*kind*/,
                                 std::chrono::microseconds /*now*/, can::Channel& /*channel*/) noexcept {
  // The tactile profile defines no receive PDO; identify_message never names one for it.
}

void TactileNode::on_sync(const SyncContext& sync, can::Channel& channel) noexcept {
  if (cycle_in_period_ == 0) {
    TactileImage image{};
    const HardwareFault fault = hardware_->read(image);
    if (fault.emcy_code != active_hardware_fault_) {
      if (active_hardware_fault_ != 0) clear_fault(active_hardware_fault_, channel);
      raise_fault(fault, channel);
      active_hardware_fault_ = fault.emcy_code;
    }
    if (image.scan_overrun) {
      signal_event(canopen::emcy_code::tactile_scan_overrun, {canopen::kEmcyWholeDevice, 0, 0, 0, 0}, channel);
    }
    scan_.scan_counter = next_scan_counter_++;
    // Frame 4 carries it 4 SYNCs later: the master learns the scan's age from it.
    scan_.sync_counter = sync.counter;
    scan_.taxels = image.taxels;
    if (threshold_ != 0) {
      for (std::uint8_t& taxel : scan_.taxels) {
        if (taxel < threshold_) taxel = 0;
      }
    }
    scan_.status = {.taxel_fault = fault.emcy_code == canopen::emcy_code::tactile_taxel_fault,
                    .scan_overrun = image.scan_overrun};
    scan_started_ = true;
  }
  if (scan_started_ && cycle_in_period_ < canopen::kTactileFramesPerScan) {
    can::Frame frame{};
    if (canopen::encode_tactile_frame(node_id(), scan_, cycle_in_period_, frame) == canopen::CodecStatus::ok) {
      send(frame, channel);
      last_frame_index_ = static_cast<std::uint8_t>(cycle_in_period_);
      frame_sent_ = true;
    }
  }
  if (++cycle_in_period_ == schedule_.period_sync_cycles) cycle_in_period_ = 0;
}

bool TactileNode::read_profile_object(canopen::SdoMultiplexer m, std::int64_t& value) const noexcept {
  namespace o = canopen::object;
  switch (m.index) {
    case o::scan_period: value = schedule_.period_sync_cycles; return true;
    case o::taxel_threshold: value = threshold_; return true;
    case o::frame_index: value = last_frame_index_; return true;
    case o::scan_counter: value = frame_sent_ ? scan_.scan_counter : 0; return true;
    case o::frame_taxels: {
      if (m.sub_index == 0) return false;
      // Frame i carries taxels 62 i ..; frame 4 has 8 of them, its other bytes read 0.
      const std::size_t taxel = canopen::kTaxelsPerFullFrame * last_frame_index_ + m.sub_index - 1U;
      value = frame_sent_ && taxel < canopen::kTaxelsPerScan &&
                      m.sub_index <= (last_frame_index_ < 4 ? canopen::kTaxelsPerFullFrame : canopen::kTaxelsInLastFrame)
                  ? scan_.taxels[taxel]
                  : 0;
      return true;
    }
    default: return DeviceNode::read_profile_object(m, value);
  }
}

std::uint32_t TactileNode::write_profile_object(canopen::SdoMultiplexer m, std::int64_t value,
                                                can::Channel& channel) noexcept {
  namespace o = canopen::object;
  switch (m.index) {
    case o::scan_period:
      // A schedule does not change under a running scan: set it before NMT start.
      if (nmt_state() == canopen::NmtState::operational) return canopen::kSdoAbortDeviceState;
      schedule_.period_sync_cycles = static_cast<std::uint16_t>(value);
      return 0;
    case o::taxel_threshold: threshold_ = static_cast<std::uint8_t>(value); return 0;
    default: return DeviceNode::write_profile_object(m, value, channel);
  }
}

}  // namespace handrig::nodes
