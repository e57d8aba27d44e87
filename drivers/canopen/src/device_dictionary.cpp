#include "handrig/canopen/device_dictionary.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

#include "handrig/canopen/force_torque.hpp"
#include "handrig/canopen/joint_controller.hpp"
#include "handrig/canopen/tactile.hpp"

namespace handrig::canopen {
namespace {

using T = SdoDataType;
using A = SdoAccess;

constexpr std::int64_t kU8Max = 0xFF;
constexpr std::int64_t kU16Max = 0xFFFF;
constexpr std::int64_t kU32Max = 0xFFFFFFFF;

/// The power-on values the nodes start from (docs/protocol.md).
constexpr std::int64_t kHeartbeatProducerMs = 100;
constexpr std::int64_t kMasterHeartbeatConsumerMs = 150;

// The sub-index names of the records, as CiA 301 and CiA 306 spell them.
constexpr std::string_view kHighestSubIndex = "Highest sub-index supported";

/// Collects the entries of one dictionary, object by object.
class Builder {
 public:
  /// A variable (sub-index 0).
  Builder& variable(std::uint16_t index, std::string_view name, T type, A access, std::int64_t value,
                    std::string_view unit = {}, bool mappable = false, std::int64_t min = INT64_MIN,
                    std::int64_t max = INT64_MAX) {
    add({.multiplexer = {index, 0}, .object_code = ObjectCode::variable, .object_name = name, .name = name,
         .entry = integer(type, access, min, max), .pdo_mappable = mappable, .default_value = value, .unit = unit});
    return *this;
  }
  Builder& text(std::uint16_t index, std::string_view name, std::string_view value) {
    add({.multiplexer = {index, 0}, .object_code = ObjectCode::variable, .object_name = name, .name = name,
         .entry = {.type = T::visible_string, .access = A::constant,
                   .max_size = static_cast<std::uint32_t>(value.size())},
         .default_text = value});
    return *this;
  }
  /// An array or record: sub-index 0 ("highest sub-index supported", constant) and its subs.
  Builder& open(std::uint16_t index, std::string_view name, ObjectCode code, std::uint8_t highest,
                A sub0_access = A::constant) {
    object_ = {index, name, code};
    add({.multiplexer = {index, 0}, .object_code = code, .object_name = name, .name = kHighestSubIndex,
         .entry = integer(T::unsigned8, sub0_access, 0, highest), .default_value = highest});
    return *this;
  }
  Builder& sub(std::uint8_t sub_index, std::string_view name, T type, A access, std::int64_t value,
               std::string_view unit = {}, bool mappable = false, std::int64_t min = INT64_MIN,
               std::int64_t max = INT64_MAX, bool plus_node_id = false) {
    add({.multiplexer = {object_.index, sub_index}, .object_code = object_.code, .object_name = object_.name,
         .name = name, .entry = integer(type, access, min, max), .pdo_mappable = mappable,
         .default_value = value, .plus_node_id = plus_node_id, .unit = unit});
    return *this;
  }
  /// The PDO communication record (CiA 301 0x1400 / 0x1800): COB-ID and transmission type,
  /// plus inhibit time and event timer for a TPDO. Read-only, as the mappings are.
  Builder& pdo_communication(const PdoLayout& pdo, bool transmit, std::string_view name) {
    open(pdo.communication_index, name, ObjectCode::record, transmit ? 5 : 2);
    sub(1, "COB-ID used by PDO", T::unsigned32, A::read_only, pdo.cob_id_base, {}, false, 0, kU32Max, true);
    // Transmission type: 1 = synchronous, after every SYNC (TPDO; the tactile array's frames
    // too, one per SYNC on its schedule); 1 for the RPDO as well: applied at the next SYNC.
    sub(2, "Transmission type", T::unsigned8, A::read_only, 1, {}, false, 0, kU8Max);
    if (transmit) {
      sub(3, "Inhibit time", T::unsigned16, A::read_only, 0, "100 us", false, 0, kU16Max);
      // Sub 4 is reserved (CiA 301): not present; the highest sub-index is 5.
      sub(5, "Event timer", T::unsigned16, A::read_only, 0, "ms", false, 0, kU16Max);
    }
    return *this;
  }
  /// The PDO mapping record (0x1600 / 0x1A00): fixed, read-only (docs/protocol.md "Object
  /// dictionaries": the codecs' layouts are fixed, a master reads the mapping, it cannot change it).
  Builder& pdo_mapping(const PdoLayout& pdo, std::string_view name) {
    const auto count = static_cast<std::uint8_t>(pdo.mapping.size());
    open(pdo.mapping_index, name, ObjectCode::record, count);
    for (std::uint8_t i = 0; i < count; ++i) {
      sub(static_cast<std::uint8_t>(i + 1), mapping_names()[i], T::unsigned32, A::read_only, pdo.mapping[i],
          {}, false, 0, kU32Max);
    }
    return *this;
  }

  /// Sub-index 0 of the object just opened is a count, not its highest sub-index (0x1003: the
  /// number of errors recorded, CiA 301): its name, and its value at power-on.
  Builder& counted_sub0(std::string_view name, std::int64_t value) {
    entries_.back().name = name;
    entries_.back().default_value = value;
    return *this;
  }

  /// The last entry's default is a COB-ID base: the node id is added ("$NODEID+..." in an EDS).
  Builder& plus_node_id() {
    entries_.back().plus_node_id = true;
    return *this;
  }

  std::vector<DictionaryEntry> take() { return std::move(entries_); }

 private:
  struct Object {
    std::uint16_t index{0};
    std::string_view name{};
    ObjectCode code{ObjectCode::variable};
  };

  static SdoEntry integer(T type, A access, std::int64_t min, std::int64_t max) {
    // The type's own range unless the object has a narrower one.
    std::int64_t lo = 0;
    std::int64_t hi = 0;
    switch (type) {
      case T::unsigned8: hi = kU8Max; break;
      case T::unsigned16: hi = kU16Max; break;
      case T::unsigned32: hi = kU32Max; break;
      case T::integer8: lo = INT8_MIN; hi = INT8_MAX; break;
      case T::integer16: lo = INT16_MIN; hi = INT16_MAX; break;
      case T::integer32: lo = INT32_MIN; hi = INT32_MAX; break;
      default: throw std::logic_error{"device dictionary: integer() of a non-integer type"};
    }
    return {.type = type, .access = access, .min_value = std::max(lo, min), .max_value = std::min(hi, max)};
  }

  /// "Application object 1" .. "Application object 64" (CiA 306 names of mapping entries).
  static const std::vector<std::string>& mapping_names() {
    static const std::vector<std::string> names = [] {
      std::vector<std::string> n;
      for (int i = 1; i <= 64; ++i) n.push_back("Application object " + std::to_string(i));
      return n;
    }();
    return names;
  }

  void add(const DictionaryEntry& entry) { entries_.push_back(entry); }

  Object object_{};
  std::vector<DictionaryEntry> entries_{};
};

constexpr SdoMultiplexer kDummyU8{0x0005, 0};
constexpr SdoMultiplexer kDummyU32{0x0007, 0};

/// The objects every device has: CiA 301's communication profile.
void communication_profile(Builder& b, DeviceProfile profile, std::string_view device_name,
                           const std::vector<PdoLayout>& receive, const std::vector<PdoLayout>& transmit) {
  b.variable(object::device_type, "Device type", T::unsigned32, A::constant, device_type(profile));
  b.variable(object::error_register, "Error register", T::unsigned8, A::read_only, 0);
  // The newest error first (CiA 301); writing 0 to sub-index 0 clears the history.
  // Sub-index 0 is the number of errors recorded (0 at power-on), at most 8.
  b.open(object::pre_defined_error_field, "Pre-defined error field", ObjectCode::array, 8, A::read_write)
      .counted_sub0("Number of errors", 0);
  static constexpr std::string_view kErrorNames[] = {"Standard error field 1", "Standard error field 2",
                                                     "Standard error field 3", "Standard error field 4",
                                                     "Standard error field 5", "Standard error field 6",
                                                     "Standard error field 7", "Standard error field 8"};
  for (std::uint8_t i = 1; i <= 8; ++i) b.sub(i, kErrorNames[i - 1], T::unsigned32, A::read_only, 0);
  // The rig's SYNC producer is the master, on the predefined COB-ID; a device cannot produce
  // SYNC nor move it (any other value is refused).
  b.variable(object::cob_id_sync, "COB-ID SYNC", T::unsigned32, A::read_write, kSyncCobId, {}, false,
             kSyncCobId, kSyncCobId);
  b.text(object::device_name, "Manufacturer device name", device_name);
  b.text(object::hardware_version, "Manufacturer hardware version", "emulated");
  b.text(object::software_version, "Manufacturer software version", "handrig 1.0");
  b.variable(object::cob_id_emcy, "COB-ID EMCY", T::unsigned32, A::read_only, 0x80).plus_node_id();
  // Consumer heartbeat time: bits 16..23 the producer's node id, bits 0..15 the time [ms]
  // (0: not consumed). One entry: the master's heartbeat.
  b.open(object::consumer_heartbeat_time, "Consumer heartbeat time", ObjectCode::array, 1);
  b.sub(1, "Consumer heartbeat time 1", T::unsigned32, A::read_write,
        (std::int64_t{kMasterNode.value} << 16) | kMasterHeartbeatConsumerMs, "node << 16 | ms", false, 0,
        0x007FFFFF);
  // 0 (no heartbeat) is refused: the master supervises every device by its heartbeat.
  b.variable(object::producer_heartbeat_time, "Producer heartbeat time", T::unsigned16, A::read_write,
             kHeartbeatProducerMs, "ms", false, 1, kU16Max);
  b.open(object::identity, "Identity object", ObjectCode::record, 4);
  const DeviceIdentity identity = default_identity(profile);
  b.sub(1, "Vendor-ID", T::unsigned32, A::read_only, identity.vendor_id);
  b.sub(2, "Product code", T::unsigned32, A::read_only, identity.product_code);
  b.sub(3, "Revision number", T::unsigned32, A::read_only, identity.revision_number);
  b.sub(4, "Serial number", T::unsigned32, A::read_only, identity.serial_number);
  // 2..240 (CiA 301); 0 (no counter) is not offered: the rig's protocol needs the counter.
  // Writable in NMT pre-operational only.
  b.variable(object::sync_counter_overflow, "Synchronous counter overflow value", T::unsigned8,
             A::read_write, kMaxSyncCounterOverflow, {}, false, 2, kMaxSyncCounterOverflow);
  static constexpr std::string_view kReceiveComm[] = {"RPDO1 communication parameter"};
  static constexpr std::string_view kReceiveMap[] = {"RPDO1 mapping parameter"};
  static constexpr std::string_view kTransmitComm[] = {"TPDO1 communication parameter"};
  static constexpr std::string_view kTransmitMap[] = {"TPDO1 mapping parameter"};
  for (std::size_t i = 0; i < receive.size(); ++i) b.pdo_communication(receive[i], false, kReceiveComm[i]);
  for (std::size_t i = 0; i < transmit.size(); ++i) b.pdo_communication(transmit[i], true, kTransmitComm[i]);
  for (std::size_t i = 0; i < receive.size(); ++i) b.pdo_mapping(receive[i], kReceiveMap[i]);
  for (std::size_t i = 0; i < transmit.size(); ++i) b.pdo_mapping(transmit[i], kTransmitMap[i]);
  b.variable(object::sync_counter_echo, "SYNC counter echo", T::unsigned8, A::read_only, 0, {}, true, 0,
             kMaxSyncCounterOverflow);
}

PdoLayout layout(std::uint16_t communication, std::uint16_t mapping, std::uint32_t cob_id_base,
                 std::uint8_t length, std::vector<std::uint32_t> entries) {
  return {communication, mapping, cob_id_base, length, std::move(entries)};
}

DeviceDictionary joint_controller() {
  constexpr auto joints = static_cast<std::uint8_t>(kJointsPerFinger);
  std::vector<std::uint32_t> command{mapping_entry({object::controlword, 0}, 16),
                                     mapping_entry({object::modes_of_operation, 0}, 8),
                                     mapping_entry(kDummyU8, 8)};
  for (std::uint8_t j = 1; j <= joints; ++j) command.push_back(mapping_entry({object::cyclic_target, j}, 32));
  command.push_back(mapping_entry(kDummyU32, 32));
  std::vector<std::uint32_t> feedback{mapping_entry({object::statusword, 0}, 16),
                                      mapping_entry({object::modes_of_operation_display, 0}, 8),
                                      mapping_entry({object::sync_counter_echo, 0}, 8)};
  for (std::uint16_t j = 0; j < joints; ++j) {
    feedback.push_back(mapping_entry({static_cast<std::uint16_t>(object::position_actual_value + j * object::axis_offset), 0}, 32));
  }
  for (std::uint16_t j = 0; j < joints; ++j) {
    feedback.push_back(mapping_entry({static_cast<std::uint16_t>(object::velocity_actual_value + j * object::axis_offset), 0}, 32));
  }
  for (std::uint8_t j = 1; j <= joints; ++j) feedback.push_back(mapping_entry({object::following_error_short, j}, 16));
  std::vector<PdoLayout> receive{layout(object::rpdo1_communication, object::rpdo1_mapping,
                                        static_cast<std::uint32_t>(FunctionCode::rpdo1), kJointCommandLength,
                                        std::move(command))};
  std::vector<PdoLayout> transmit{layout(object::tpdo1_communication, object::tpdo1_mapping,
                                         static_cast<std::uint32_t>(FunctionCode::tpdo1), kJointFeedbackLength,
                                         std::move(feedback))};

  Builder b;
  communication_profile(b, DeviceProfile::joint_controller, "handrig joint controller", receive, transmit);
  static constexpr std::string_view kJoint[] = {"Joint 1", "Joint 2", "Joint 3", "Joint 4", "Joint 5", "Joint 6"};
  b.open(object::cyclic_target, "Cyclic target", ObjectCode::array, joints);
  for (std::uint8_t j = 1; j <= joints; ++j) {
    b.sub(j, kJoint[j - 1], T::integer32, A::read_only, 0, "CSP: urad, CSV: urad/s", true);
  }
  b.open(object::following_error_short, "Following error (TPDO)", ObjectCode::array, joints);
  for (std::uint8_t j = 1; j <= joints; ++j) {
    b.sub(j, kJoint[j - 1], T::integer16, A::read_only, 0, "10 urad", true, -kFollowingErrorLimitCounts,
          kFollowingErrorLimitCounts);
  }
  b.variable(object::rpdo_timeout_cycles, "RPDO timeout", T::unsigned8, A::read_write, 3, "SYNC cycles", false, 1,
             kU8Max);
  // CiA 402 per axis. The six axes are one drive with one power stage and one state machine:
  // the controlword, statusword and modes of every axis are the same object seen at six
  // offsets (docs/protocol.md "Object dictionaries").
  for (std::uint16_t j = 0; j < joints; ++j) {
    const auto at = [&](std::uint16_t index) { return static_cast<std::uint16_t>(index + j * object::axis_offset); };
    b.variable(at(object::controlword), "Controlword", T::unsigned16, A::read_write, 0, {}, true);
    b.variable(at(object::statusword), "Statusword", T::unsigned16, A::read_only, 0, {}, true);
    b.variable(at(object::quick_stop_option_code), "Quick stop option code", T::integer16, A::constant, 2);
    b.variable(at(object::modes_of_operation), "Modes of operation", T::integer8, A::read_write, 8, {}, true, 8, 9);
    b.variable(at(object::modes_of_operation_display), "Modes of operation display", T::integer8, A::read_only, 0,
               {}, true);
    b.variable(at(object::position_actual_value), "Position actual value", T::integer32, A::read_only, 0, "urad", true);
    // At most 0.32767 rad: the TPDO's following error field must be able to show it.
    b.variable(at(object::following_error_window), "Following error window", T::unsigned32, A::read_write, 50000,
               "urad", false, 1, 10 * kFollowingErrorLimitCounts);
    b.variable(at(object::following_error_time_out), "Following error time out", T::unsigned16, A::read_write, 0,
               "ms", false, 0, kU16Max);
    b.variable(at(object::velocity_actual_value), "Velocity actual value", T::integer32, A::read_only, 0, "urad/s", true);
    b.variable(at(object::target_position), "Target position", T::integer32, A::read_write, 0, "urad", true,
               -kPositionLimitCounts, kPositionLimitCounts);
    b.variable(at(object::target_velocity), "Target velocity", T::integer32, A::read_write, 0, "urad/s", true,
               -kVelocityLimitCounts, kVelocityLimitCounts);
    // Bit 7 cyclic synchronous position, bit 8 cyclic synchronous velocity (CiA 402).
    b.variable(at(object::supported_drive_modes), "Supported drive modes", T::unsigned32, A::constant, 0x180);
  }
  return {DeviceProfile::joint_controller, b.take(), std::move(receive), std::move(transmit)};
}

DeviceDictionary force_torque_sensor() {
  std::vector<std::uint32_t> sample;
  for (std::uint8_t axis = 1; axis <= 6; ++axis) sample.push_back(mapping_entry({object::wrench, axis}, 16));
  sample.push_back(mapping_entry({object::sample_counter, 0}, 16));
  sample.push_back(mapping_entry({object::ft_status, 0}, 16));
  sample.push_back(mapping_entry({object::sync_counter_echo, 0}, 8));
  for (int i = 0; i < 3; ++i) sample.push_back(mapping_entry(kDummyU8, 8));
  std::vector<PdoLayout> receive{layout(object::rpdo1_communication, object::rpdo1_mapping,
                                        static_cast<std::uint32_t>(FunctionCode::rpdo1), kForceTorqueCommandLength,
                                        {mapping_entry({object::tare_command, 0}, 8)})};
  std::vector<PdoLayout> transmit{layout(object::tpdo1_communication, object::tpdo1_mapping,
                                         static_cast<std::uint32_t>(FunctionCode::tpdo1), kForceTorqueSampleLength,
                                         std::move(sample))};
  Builder b;
  communication_profile(b, DeviceProfile::force_torque_sensor, "handrig force/torque sensor", receive, transmit);
  static constexpr std::string_view kAxis[] = {"Fx", "Fy", "Fz", "Tx", "Ty", "Tz"};
  static constexpr std::string_view kUnit[] = {"mN", "mN", "mN", "1e-5 N*m", "1e-5 N*m", "1e-5 N*m"};
  b.open(object::wrench, "Wrench", ObjectCode::array, 6);
  for (std::uint8_t a = 1; a <= 6; ++a) {
    b.sub(a, kAxis[a - 1], T::integer16, A::read_only, 0, kUnit[a - 1], true, -kWrenchLimitCounts, kWrenchLimitCounts);
  }
  b.variable(object::sample_counter, "Sample counter", T::unsigned16, A::read_only, 0, {}, true);
  b.variable(object::ft_status, "Sensor status", T::unsigned16, A::read_only, 0,
             "bits 0..5 saturated, 8 tare active, 15 fault", true);
  b.variable(object::tare_command, "Tare command", T::unsigned8, A::write_only, 0, "1 tare, 2 clear", true, 1, 2);
  b.open(object::tare_offset, "Tare offset", ObjectCode::array, 6);
  for (std::uint8_t a = 1; a <= 6; ++a) {
    b.sub(a, kAxis[a - 1], T::integer32, A::read_only, 0, kUnit[a - 1]);
  }
  b.variable(object::filter_length, "Filter length", T::unsigned8, A::read_write, 1, "samples averaged", false, 1, 16);
  b.open(object::calibration_gain, "Calibration gain", ObjectCode::array, 6);
  for (std::uint8_t a = 1; a <= 6; ++a) {
    b.sub(a, kAxis[a - 1], T::integer32, A::read_write, 1'000'000, "1e-6", false, 500'000, 2'000'000);
  }
  return {DeviceProfile::force_torque_sensor, b.take(), std::move(receive), std::move(transmit)};
}

DeviceDictionary tactile_array() {
  // Frames 0..3 of a scan; frame 4 (16 bytes: frame index 4, scan counter, taxels 248..255,
  // status, SYNC counter echo) is the other layout of this multiplexed TPDO (docs/protocol.md).
  std::vector<std::uint32_t> frame{mapping_entry({object::frame_index, 0}, 8),
                                   mapping_entry({object::scan_counter, 0}, 8)};
  for (std::uint8_t t = 1; t <= kTaxelsPerFullFrame; ++t) frame.push_back(mapping_entry({object::frame_taxels, t}, 8));
  std::vector<PdoLayout> transmit{layout(object::tpdo1_communication, object::tpdo1_mapping,
                                         static_cast<std::uint32_t>(FunctionCode::tpdo1), kTactileFullFrameLength,
                                         std::move(frame))};
  Builder b;
  communication_profile(b, DeviceProfile::tactile_array, "handrig tactile array 16x16", {}, transmit);
  // Writable in NMT pre-operational only: a scan schedule does not change under a running scan.
  b.variable(object::scan_period, "Scan period", T::unsigned16, A::read_write, 10, "SYNC cycles", false,
             static_cast<std::int64_t>(kTactileFramesPerScan), 1000);
  b.variable(object::taxel_threshold, "Taxel threshold", T::unsigned8, A::read_write, 0, "0.4 kPa");
  b.variable(object::frame_index, "Frame index", T::unsigned8, A::read_only, 0, {}, true, 0,
             static_cast<std::int64_t>(kTactileFramesPerScan - 1));
  b.variable(object::scan_counter, "Scan counter", T::unsigned8, A::read_only, 0, {}, true);
  b.open(object::frame_taxels, "Frame taxels", ObjectCode::array, static_cast<std::uint8_t>(kTaxelsPerFullFrame));
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    for (std::size_t t = 1; t <= kTaxelsPerFullFrame; ++t) n.push_back("Taxel byte " + std::to_string(t));
    return n;
  }();
  for (std::uint8_t t = 1; t <= kTaxelsPerFullFrame; ++t) {
    b.sub(t, names[t - 1], T::unsigned8, A::read_only, 0, "0.4 kPa", true);
  }
  return {DeviceProfile::tactile_array, b.take(), {}, std::move(transmit)};
}

}  // namespace

DeviceIdentity default_identity(DeviceProfile profile) noexcept {
  std::uint32_t product = 0;
  switch (profile) {
    case DeviceProfile::joint_controller: product = 1; break;
    case DeviceProfile::force_torque_sensor: product = 2; break;
    case DeviceProfile::tactile_array: product = 3; break;
  }
  return {.vendor_id = kHandrigVendorId, .product_code = product, .revision_number = kHandrigRevision,
          .serial_number = 0};
}

std::uint32_t device_type(DeviceProfile profile) noexcept {
  switch (profile) {
    case DeviceProfile::joint_controller: return 0x00020192;
    case DeviceProfile::force_torque_sensor: return 0x00000194;
    case DeviceProfile::tactile_array: return 0x00000000;
  }
  return 0;
}

const char* to_string(DeviceProfile profile) noexcept {
  switch (profile) {
    case DeviceProfile::joint_controller: return "joint controller";
    case DeviceProfile::force_torque_sensor: return "force/torque sensor";
    case DeviceProfile::tactile_array: return "tactile array";
  }
  return "invalid";
}

DeviceDictionary::DeviceDictionary(DeviceProfile profile, std::vector<DictionaryEntry> entries,
                                   std::vector<PdoLayout> receive_pdos, std::vector<PdoLayout> transmit_pdos)
    : profile_{profile},
      entries_{std::move(entries)},
      receive_pdos_{std::move(receive_pdos)},
      transmit_pdos_{std::move(transmit_pdos)} {
  const auto key = [](const DictionaryEntry& e) {
    return (std::uint32_t{e.multiplexer.index} << 8) | e.multiplexer.sub_index;
  };
  std::sort(entries_.begin(), entries_.end(),
            [&](const DictionaryEntry& a, const DictionaryEntry& b) { return key(a) < key(b); });
  for (std::size_t i = 1; i < entries_.size(); ++i) {
    if (key(entries_[i]) == key(entries_[i - 1])) {
      throw std::logic_error{"device dictionary: duplicate entry " + std::to_string(entries_[i].multiplexer.index) +
                             ":" + std::to_string(entries_[i].multiplexer.sub_index)};
    }
  }
  // Every mapped object exists, is mappable and has the mapped size; each PDO's mapping fills
  // its frame exactly.
  for (const auto* pdos : {&receive_pdos_, &transmit_pdos_}) {
    for (const PdoLayout& pdo : *pdos) {
      std::uint32_t bits = 0;
      for (const std::uint32_t m : pdo.mapping) {
        bits += mapped_bits(m);
        if (is_dummy_mapping(m)) continue;
        const DictionaryEntry* e = find(mapped_object(m));
        if (e == nullptr || !e->pdo_mappable || fixed_size(e->entry.type) * 8 != mapped_bits(m)) {
          throw std::logic_error{"device dictionary: bad mapping entry " + std::to_string(m)};
        }
      }
      if (bits != pdo.length * 8U) throw std::logic_error{"device dictionary: mapping does not fill the PDO"};
    }
  }
}

const DictionaryEntry* DeviceDictionary::find(SdoMultiplexer multiplexer) const noexcept {
  const auto it = std::lower_bound(entries_.begin(), entries_.end(), multiplexer,
                                   [](const DictionaryEntry& e, SdoMultiplexer m) {
                                     return e.multiplexer.index != m.index ? e.multiplexer.index < m.index
                                                                           : e.multiplexer.sub_index < m.sub_index;
                                   });
  return it != entries_.end() && it->multiplexer == multiplexer ? &*it : nullptr;
}

bool DeviceDictionary::has_index(std::uint16_t index) const noexcept {
  const auto it = std::lower_bound(entries_.begin(), entries_.end(), index,
                                   [](const DictionaryEntry& e, std::uint16_t i) { return e.multiplexer.index < i; });
  return it != entries_.end() && it->multiplexer.index == index;
}

const DeviceDictionary& device_dictionary(DeviceProfile profile) {
  static const DeviceDictionary joint = joint_controller();
  static const DeviceDictionary force_torque = force_torque_sensor();
  static const DeviceDictionary tactile = tactile_array();
  switch (profile) {
    case DeviceProfile::joint_controller: return joint;
    case DeviceProfile::force_torque_sensor: return force_torque;
    case DeviceProfile::tactile_array: return tactile;
  }
  throw std::invalid_argument{"device_dictionary: unknown profile"};
}

}  // namespace handrig::canopen
