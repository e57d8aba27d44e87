#pragma once
// The object dictionary of each device type of the hand (CiA 301 communication profile, CiA 402
// drive objects for the joint controllers, manufacturer objects for the F/T sensor and the
// tactile array): one description from which the device nodes serve SDO, the EDS files are
// written (`handrig-eds`, docs/eds/) and against which the PDO codecs are checked (the mapping
// records 0x1600/0x1A00 say where each object sits in the frames the codecs encode;
// canopen_test_device_dictionary decodes the codecs' frames by the mapping).
//
// What lives here is the fixed description: index, sub-index, name, type, access, range, PDO
// mappability and the value at power-on. The current values are the node's (drivers/nodes
// DeviceNode serves them). Built once, on first use, and never changed after.

#include <cstdint>
#include <span>
#include <string_view>
#include <vector>

#include "handrig/canopen/ids.hpp"
#include "handrig/canopen/object_dictionary.hpp"

namespace handrig::canopen {

/// CiA 301 object codes, as an EDS names them (ObjectType).
enum class ObjectCode : std::uint8_t { variable = 0x7, array = 0x8, record = 0x9 };

/// Object 0x1018. The vendor id is this project's own mark: CiA has assigned it to nobody we
/// know of, and a lab's real devices carry their own (a master configured for them names them).
struct DeviceIdentity {
  std::uint32_t vendor_id{0};
  std::uint32_t product_code{0};
  std::uint32_t revision_number{0};
  std::uint32_t serial_number{0};
  friend constexpr bool operator==(const DeviceIdentity&, const DeviceIdentity&) = default;
};

inline constexpr std::uint32_t kHandrigVendorId = 0x48524947;  ///< "HRIG" in ASCII
/// Major revision 1, minor 0 (CiA 301: the upper 16 bits are the major revision, which changes
/// when the protocol does; the lower the minor, which does not change it).
inline constexpr std::uint32_t kHandrigRevision = 0x00010000;

/// The identity a device of `profile` reports by default (serial number 0: set per device).
[[nodiscard]] DeviceIdentity default_identity(DeviceProfile profile) noexcept;
/// Object 0x1000 of `profile`: the device profile number in the low 16 bits (402 for the
/// drives, with "servo drive" 0x02 in bits 16..23; 404 measuring device for the F/T sensor;
/// 0, no standard profile, for the tactile array).
[[nodiscard]] std::uint32_t device_type(DeviceProfile profile) noexcept;
/// "joint controller", "force/torque sensor", "tactile array".
[[nodiscard]] const char* to_string(DeviceProfile profile) noexcept;

// ---- The objects the node code refers to by name ----------------------------------------
namespace object {
inline constexpr std::uint16_t device_type = 0x1000;
inline constexpr std::uint16_t error_register = 0x1001;
inline constexpr std::uint16_t pre_defined_error_field = 0x1003;
inline constexpr std::uint16_t cob_id_sync = 0x1005;
inline constexpr std::uint16_t device_name = 0x1008;
inline constexpr std::uint16_t hardware_version = 0x1009;
inline constexpr std::uint16_t software_version = 0x100A;
inline constexpr std::uint16_t cob_id_emcy = 0x1014;
inline constexpr std::uint16_t consumer_heartbeat_time = 0x1016;
inline constexpr std::uint16_t producer_heartbeat_time = 0x1017;
inline constexpr std::uint16_t identity = 0x1018;
inline constexpr std::uint16_t sync_counter_overflow = 0x1019;
inline constexpr std::uint16_t rpdo1_communication = 0x1400;
inline constexpr std::uint16_t rpdo1_mapping = 0x1600;
inline constexpr std::uint16_t tpdo1_communication = 0x1800;
inline constexpr std::uint16_t tpdo1_mapping = 0x1A00;

/// Every device: the SYNC counter its last TPDO echoed (0: none yet, or that SYNC had none).
inline constexpr std::uint16_t sync_counter_echo = 0x2003;

// Joint controller, manufacturer objects.
/// sub 1..6: the RPDO's target of joint sub-1 in the mode of the RPDO (CSP: 1 urad, CSV: 1
/// urad/s per count): the one field the PDO carries for 0x607A or 0x60FF, whichever the mode uses.
inline constexpr std::uint16_t cyclic_target = 0x2001;
/// sub 1..6: following error of joint sub-1 as the TPDO carries it (i16, 10 urad per count).
inline constexpr std::uint16_t following_error_short = 0x2004;
/// u8: SYNCs without an RPDO, in operation enabled, before the drive quick-stops (1..255).
inline constexpr std::uint16_t rpdo_timeout_cycles = 0x2005;

// Joint controller, CiA 402 objects of axis 0; axis n (joint n, 0..5) at index + 0x800 n.
inline constexpr std::uint16_t axis_offset = 0x800;
inline constexpr std::uint16_t controlword = 0x6040;
inline constexpr std::uint16_t statusword = 0x6041;
inline constexpr std::uint16_t quick_stop_option_code = 0x605A;
inline constexpr std::uint16_t modes_of_operation = 0x6060;
inline constexpr std::uint16_t modes_of_operation_display = 0x6061;
inline constexpr std::uint16_t position_actual_value = 0x6064;
inline constexpr std::uint16_t following_error_window = 0x6065;
inline constexpr std::uint16_t following_error_time_out = 0x6066;
inline constexpr std::uint16_t velocity_actual_value = 0x606C;
inline constexpr std::uint16_t target_position = 0x607A;
inline constexpr std::uint16_t target_velocity = 0x60FF;
inline constexpr std::uint16_t supported_drive_modes = 0x6502;

// Force/torque sensor.
inline constexpr std::uint16_t wrench = 0x2100;          ///< sub 1..6: Fx Fy Fz (1 mN) Tx Ty Tz (1e-5 N*m)
inline constexpr std::uint16_t sample_counter = 0x2101;  ///< u16
inline constexpr std::uint16_t ft_status = 0x2102;       ///< u16, the TPDO's status bits
inline constexpr std::uint16_t tare_command = 0x2110;    ///< u8, write only: 1 tare, 2 clear tare
inline constexpr std::uint16_t tare_offset = 0x2111;     ///< sub 1..6, in the wrench's counts
inline constexpr std::uint16_t filter_length = 0x2112;   ///< u8: moving average over 1..16 samples
inline constexpr std::uint16_t calibration_gain = 0x2113;  ///< sub 1..6: gain per axis [1e-6]

// Tactile array.
inline constexpr std::uint16_t scan_period = 0x2200;      ///< u16: SYNCs per scan, 5..1000
inline constexpr std::uint16_t taxel_threshold = 0x2201;  ///< u8: taxels below read 0 [counts]
inline constexpr std::uint16_t frame_index = 0x2202;      ///< u8: the last frame sent (0..4)
inline constexpr std::uint16_t scan_counter = 0x2203;     ///< u8: its scan counter
/// sub 1..62: the taxel bytes of the last frame sent (frames 0..3: taxels 62 i + sub - 1).
inline constexpr std::uint16_t frame_taxels = 0x2204;
}  // namespace object

/// Data not transferable because of the device's state (CiA 301 abort 0x08000022): e.g. a
/// parameter that may change only in NMT pre-operational.
inline constexpr std::uint32_t kSdoAbortDeviceState = 0x08000022;

/// One sub-entry of the dictionary.
struct DictionaryEntry {
  SdoMultiplexer multiplexer{};
  ObjectCode object_code{ObjectCode::variable};
  /// The object's name (EDS ParameterName of [index]); for a variable also the entry's.
  std::string_view object_name{};
  /// This sub-entry's name (EDS ParameterName of [indexsubN]).
  std::string_view name{};
  SdoEntry entry{};
  bool pdo_mappable{false};
  /// Integers: the value at power-on (the EDS DefaultValue), plus the node id if
  /// `plus_node_id` (a COB-ID: "$NODEID+0x180" in the EDS).
  std::int64_t default_value{0};
  bool plus_node_id{false};
  /// Strings: the value (constant).
  std::string_view default_text{};
  /// For people: the unit or meaning of one count ("ms", "urad", ...), empty if none.
  std::string_view unit{};
};

/// A PDO's fixed layout: the mapping record's entries (index << 16 | sub << 8 | bit length),
/// in frame order. Dummy entries (CiA 301 "dummy mapping", index 0x0005 UNSIGNED8, 0x0007
/// UNSIGNED32) stand for the reserved bytes.
struct PdoLayout {
  std::uint16_t communication_index{0};
  std::uint16_t mapping_index{0};
  std::uint32_t cob_id_base{0};  ///< plus the node id
  std::uint8_t length{0};        ///< the frame's data length [bytes]
  std::vector<std::uint32_t> mapping{};
};

[[nodiscard]] constexpr std::uint32_t mapping_entry(SdoMultiplexer multiplexer,
                                                    std::uint8_t bits) noexcept {
  return (std::uint32_t{multiplexer.index} << 16) | (std::uint32_t{multiplexer.sub_index} << 8) | bits;
}
[[nodiscard]] constexpr SdoMultiplexer mapped_object(std::uint32_t entry) noexcept {
  return {static_cast<std::uint16_t>(entry >> 16), static_cast<std::uint8_t>((entry >> 8) & 0xFFU)};
}
[[nodiscard]] constexpr std::uint8_t mapped_bits(std::uint32_t entry) noexcept {
  return static_cast<std::uint8_t>(entry & 0xFFU);
}
/// CiA 301 dummy entries: data type indices 0x0001..0x0007 map reserved bits.
[[nodiscard]] constexpr bool is_dummy_mapping(std::uint32_t entry) noexcept {
  return (entry >> 16) >= 0x0001 && (entry >> 16) <= 0x0007;
}

class DeviceDictionary {
 public:
  DeviceDictionary(DeviceProfile profile, std::vector<DictionaryEntry> entries,
                   std::vector<PdoLayout> receive_pdos, std::vector<PdoLayout> transmit_pdos);

  [[nodiscard]] DeviceProfile profile() const noexcept { return profile_; }
  /// Sorted by index, then sub-index.
  [[nodiscard]] std::span<const DictionaryEntry> entries() const noexcept { return entries_; }
  [[nodiscard]] std::span<const PdoLayout> receive_pdos() const noexcept { return receive_pdos_; }
  [[nodiscard]] std::span<const PdoLayout> transmit_pdos() const noexcept { return transmit_pdos_; }
  /// The entry, or null. No allocation (binary search): the SDO server calls it.
  [[nodiscard]] const DictionaryEntry* find(SdoMultiplexer multiplexer) const noexcept;
  [[nodiscard]] bool has_index(std::uint16_t index) const noexcept;

 private:
  DeviceProfile profile_;
  std::vector<DictionaryEntry> entries_;
  std::vector<PdoLayout> receive_pdos_;
  std::vector<PdoLayout> transmit_pdos_;
};

/// The dictionary of a device type (built on the first call, thread-safe, then constant).
[[nodiscard]] const DeviceDictionary& device_dictionary(DeviceProfile profile);

}  // namespace handrig::canopen
