#include "handrig/nodes/tactile_node.hpp"

#include <stdexcept>

namespace handrig::nodes {

namespace {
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
      schedule_{config.schedule} {}

void TactileNode::on_reset_application() noexcept {
  next_scan_counter_ = 0;
  active_hardware_fault_ = 0;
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
    scan_.status = {.taxel_fault = fault.emcy_code == canopen::emcy_code::tactile_taxel_fault,
                    .scan_overrun = image.scan_overrun};
    scan_started_ = true;
  }
  if (scan_started_ && cycle_in_period_ < canopen::kTactileFramesPerScan) {
    can::Frame frame{};
    if (canopen::encode_tactile_frame(node_id(), scan_, cycle_in_period_, frame) == canopen::CodecStatus::ok) {
      send(frame, channel);
    }
  }
  if (++cycle_in_period_ == schedule_.period_sync_cycles) cycle_in_period_ = 0;
}

}  // namespace handrig::nodes
