#include "handrig/canopen/eds.hpp"

#include <cinttypes>
#include <cstdio>
#include <stdexcept>
#include <vector>

namespace handrig::canopen {
namespace {

std::string hex(std::uint64_t value) {
  char text[24];
  std::snprintf(text, sizeof text, "0x%" PRIX64, value);
  return text;
}

/// Hex with the digits of a `bytes`-byte value: 0x0A, 0x0064, 0x60410010.
std::string hex(std::uint64_t value, std::uint32_t bytes) {
  char text[24];
  std::snprintf(text, sizeof text, "0x%0*" PRIX64, static_cast<int>(2 * bytes), value);
  return text;
}

/// A value of an integer entry: non-negative in hex with the type's digits, negative in decimal
/// (CiA 306 admits both notations).
std::string number(std::int64_t value, SdoDataType type) {
  if (value >= 0) return hex(static_cast<std::uint64_t>(value), fixed_size(type));
  char text[24];
  std::snprintf(text, sizeof text, "%" PRId64, value);
  return text;
}

std::string index_name(std::uint16_t index) {
  char text[8];
  std::snprintf(text, sizeof text, "%04X", static_cast<unsigned>(index));
  return text;
}

std::string sub_name(SdoMultiplexer m) {
  char text[16];
  std::snprintf(text, sizeof text, "%04Xsub%X", static_cast<unsigned>(m.index), static_cast<unsigned>(m.sub_index));
  return text;
}

/// The type's own range (what an EDS without LowLimit/HighLimit means).
void type_range(SdoDataType type, std::int64_t& low, std::int64_t& high) {
  switch (type) {
    case SdoDataType::unsigned8: low = 0; high = UINT8_MAX; return;
    case SdoDataType::unsigned16: low = 0; high = UINT16_MAX; return;
    case SdoDataType::unsigned32: low = 0; high = UINT32_MAX; return;
    case SdoDataType::integer8: low = INT8_MIN; high = INT8_MAX; return;
    case SdoDataType::integer16: low = INT16_MIN; high = INT16_MAX; return;
    case SdoDataType::integer32: low = INT32_MIN; high = INT32_MAX; return;
    default: low = 0; high = 0; return;
  }
}

class Text {
 public:
  void line(std::string_view l) {
    out_.append(l);
    out_.push_back('\n');
  }
  void key(std::string_view name, std::string_view value) {
    out_.append(name);
    out_.push_back('=');
    out_.append(value);
    out_.push_back('\n');
  }
  void section(std::string_view name) {
    if (!out_.empty()) out_.push_back('\n');
    out_.push_back('[');
    out_.append(name);
    out_.append("]\n");
  }
  std::string take() { return std::move(out_); }

 private:
  std::string out_;
};

/// One entry's value keys (the [XXXX] section of a variable, or a [XXXXsubN]).
void entry_keys(Text& t, const DictionaryEntry& e) {
  t.key("ParameterName", e.name);
  t.key("ObjectType", "0x7");
  t.key("DataType", hex(eds_data_type(e.entry.type), 2));
  t.key("AccessType", eds_access_type(e.entry.access));
  if (e.entry.access == SdoAccess::write_only) {
    // Nothing to read back, so no value at power-on: 0x2110's 0 means "no command", a value
    // outside the ones a write may send (a DefaultValue outside its limits would be wrong).
  } else if (!is_integer(e.entry.type)) {
    t.key("DefaultValue", e.default_text);
  } else if (e.plus_node_id) {
    t.key("DefaultValue", "$NODEID+" + hex(static_cast<std::uint64_t>(e.default_value)));
  } else {
    t.key("DefaultValue", number(e.default_value, e.entry.type));
  }
  if (is_integer(e.entry.type)) {
    std::int64_t low = 0;
    std::int64_t high = 0;
    type_range(e.entry.type, low, high);
    if (e.entry.min_value > low) t.key("LowLimit", number(e.entry.min_value, e.entry.type));
    if (e.entry.max_value < high) t.key("HighLimit", number(e.entry.max_value, e.entry.type));
  }
  t.key("PDOMapping", e.pdo_mappable ? "1" : "0");
  if (!e.unit.empty()) t.line(";Unit: " + std::string{e.unit});
}

enum class ObjectList { mandatory, optional, manufacturer };

ObjectList list_of(std::uint16_t index) {
  if (index == 0x1000 || index == 0x1001 || index == 0x1018) return ObjectList::mandatory;
  if (index >= 0x2000 && index <= 0x5FFF) return ObjectList::manufacturer;
  return ObjectList::optional;
}

void object_list(Text& t, std::string_view name, const std::vector<std::uint16_t>& indices) {
  t.section(name);
  t.key("SupportedObjects", std::to_string(indices.size()));
  for (std::size_t i = 0; i < indices.size(); ++i) t.key(std::to_string(i + 1), "0x" + index_name(indices[i]));
}

std::string pdo_note(const PdoLayout& pdo, std::string_view name) {
  const auto plural = [](std::size_t n, const char* what) {
    return std::to_string(n) + " " + what + (n == 1 ? "" : "s");
  };
  return std::string{name} + " (COB-ID " + hex(pdo.cob_id_base) + " + node id): " + plural(pdo.length, "byte") +
         (pdo.length > 8 ? ", a CAN FD frame with bit rate switch" : "") + ", " +
         plural(pdo.mapping.size(), "mapped object");
}

}  // namespace

std::uint16_t eds_data_type(SdoDataType type) noexcept {
  switch (type) {
    case SdoDataType::integer8: return 0x0002;
    case SdoDataType::integer16: return 0x0003;
    case SdoDataType::integer32: return 0x0004;
    case SdoDataType::unsigned8: return 0x0005;
    case SdoDataType::unsigned16: return 0x0006;
    case SdoDataType::unsigned32: return 0x0007;
    case SdoDataType::visible_string: return 0x0009;
    case SdoDataType::octet_string: return 0x000A;
    case SdoDataType::domain: return 0x000F;
  }
  return 0;
}

std::string_view eds_access_type(SdoAccess access) noexcept {
  switch (access) {
    case SdoAccess::read_only: return "ro";
    case SdoAccess::write_only: return "wo";
    case SdoAccess::read_write: return "rw";
    case SdoAccess::constant: return "const";
  }
  return "ro";
}

std::string eds_file_name(DeviceProfile profile) {
  switch (profile) {
    case DeviceProfile::joint_controller: return "joint_controller.eds";
    case DeviceProfile::force_torque_sensor: return "force_torque_sensor.eds";
    case DeviceProfile::tactile_array: return "tactile_array.eds";
  }
  throw std::invalid_argument{"eds_file_name: unknown profile"};
}

std::string write_eds(const DeviceDictionary& dictionary, const EdsFileInfo& info) {
  const DeviceProfile profile = dictionary.profile();
  const DictionaryEntry* name_entry = dictionary.find({object::device_name, 0});
  const std::string product{name_entry != nullptr ? name_entry->default_text : std::string_view{to_string(profile)}};
  const DeviceIdentity identity = default_identity(profile);

  // The objects in index order, each with its entries (entries() is sorted by index, sub-index).
  std::vector<std::vector<const DictionaryEntry*>> objects;
  for (const DictionaryEntry& e : dictionary.entries()) {
    if (objects.empty() || objects.back().front()->multiplexer.index != e.multiplexer.index) objects.emplace_back();
    objects.back().push_back(&e);
  }
  std::vector<std::uint16_t> lists[3];
  for (const auto& o : objects) {
    const std::uint16_t index = o.front()->multiplexer.index;
    lists[static_cast<int>(list_of(index))].push_back(index);
  }

  Text t;
  t.line("; CiA 306 electronic data sheet of the handrig " + std::string{to_string(profile)} + ".");
  t.line("; Generated by handrig-eds from drivers/canopen device_dictionary(): do not edit by hand.");
  t.section("FileInfo");
  t.key("FileName", info.file_name);
  t.key("FileVersion", std::to_string(info.file_version));
  t.key("FileRevision", std::to_string(info.file_revision));
  t.key("EDSVersion", "4.0");
  t.key("Description", product + " of the handrig robot hand test rig");
  t.key("CreationTime", info.creation_time);
  t.key("CreationDate", info.creation_date);
  t.key("CreatedBy", info.created_by);
  t.key("ModificationTime", info.modification_time);
  t.key("ModificationDate", info.modification_date);
  t.key("ModifiedBy", info.modified_by);

  t.section("DeviceInfo");
  t.key("VendorName", "handrig (vendor id \"HRIG\", not assigned by CiA)");
  t.key("VendorNumber", hex(identity.vendor_id, 4));
  t.key("ProductName", product);
  t.key("ProductNumber", hex(identity.product_code, 4));
  t.key("RevisionNumber", hex(identity.revision_number, 4));
  t.key("OrderCode", eds_file_name(profile).substr(0, eds_file_name(profile).size() - 4));
  t.line("; CAN FD: the PDOs longer than 8 bytes are CAN FD frames (1 Mbit/s arbitration, bit rate");
  t.line("; switch to the data phase); NMT, SYNC, heartbeat, EMCY and SDO are classic frames.");
  for (const char* rate : {"10", "20", "50", "125", "250", "500", "800"}) t.key(std::string{"BaudRate_"} + rate, "0");
  t.key("BaudRate_1000", "1");
  t.key("SimpleBootUpMaster", "0");
  t.key("SimpleBootUpSlave", "1");
  t.line("; The PDO mappings are fixed (read-only mapping records): no granularity.");
  t.key("Granularity", "0");
  t.key("DynamicChannelsSupported", "0");
  t.key("GroupMessaging", "0");
  t.key("NrOfRXPDO", std::to_string(dictionary.receive_pdos().size()));
  t.key("NrOfTXPDO", std::to_string(dictionary.transmit_pdos().size()));
  t.key("LSS_Supported", "0");

  t.section("DummyUsage");
  for (int d = 1; d <= 7; ++d) t.key("Dummy000" + std::to_string(d), d == 5 || d == 7 ? "1" : "0");

  std::vector<std::string> comments{
      "handrig " + std::string{to_string(profile)} + ", docs/protocol.md of the handrig project.",
      "Bit rates: 1 Mbit/s arbitration; PDOs of more than 8 bytes are CAN FD frames with bit rate switch."};
  for (const PdoLayout& p : dictionary.receive_pdos()) comments.push_back(pdo_note(p, "RPDO1"));
  for (const PdoLayout& p : dictionary.transmit_pdos()) comments.push_back(pdo_note(p, "TPDO1"));
  if (profile == DeviceProfile::tactile_array) {
    comments.emplace_back("TPDO1 is multiplexed by its first byte, the frame index: frames 0..3 of a scan follow "
                          "0x1A00, frame 4 (16 bytes) has its own layout (docs/protocol.md, tactile array).");
  }
  comments.emplace_back("PDO mappings and communication parameters are fixed: a master reads them, it cannot change them.");
  comments.emplace_back("Numbers are hexadecimal (0x...), negative ones decimal; a line ';Unit: ...' gives the unit of one count.");
  t.section("Comments");
  t.key("Lines", std::to_string(comments.size()));
  for (std::size_t i = 0; i < comments.size(); ++i) t.key("Line" + std::to_string(i + 1), comments[i]);

  object_list(t, "MandatoryObjects", lists[0]);
  object_list(t, "OptionalObjects", lists[1]);
  object_list(t, "ManufacturerObjects", lists[2]);

  for (const auto& o : objects) {
    const DictionaryEntry& first = *o.front();
    t.section(index_name(first.multiplexer.index));
    if (first.object_code == ObjectCode::variable) {
      entry_keys(t, first);
      continue;
    }
    t.key("ParameterName", first.object_name);
    t.key("ObjectType", first.object_code == ObjectCode::array ? "0x8" : "0x9");
    t.key("SubNumber", hex(o.size()));
    for (const DictionaryEntry* e : o) {
      t.section(sub_name(e->multiplexer));
      entry_keys(t, *e);
    }
  }
  return t.take();
}

}  // namespace handrig::canopen
