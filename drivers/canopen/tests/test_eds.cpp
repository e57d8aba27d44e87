// The committed EDS files (docs/eds/*.eds) read back with this test's own INI reader (not the
// writer's code) and compared, object by object and entry by entry, with device_dictionary():
// names, object codes, SubNumber, data types, access, defaults, limits, PDO mapping, and the
// three object lists. The EDS vocabulary is spelled out here from CiA 306 / CiA 301 (data type
// indices, access names, "$NODEID+", the object lists' ranges), and a few objects are checked
// against CiA 301/402 directly, not against the dictionary.

#include <gtest/gtest.h>

#include <cctype>
#include <fstream>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <string>

#include "handrig/canopen/device_dictionary.hpp"

namespace handrig::canopen {
namespace {

// ---- A small INI reader (CiA 306 syntax: [section], key=value, ';' comment lines) -----------
struct Ini {
  /// Section name (upper case: CiA 306 names are case-insensitive) -> key -> value.
  std::map<std::string, std::map<std::string, std::string>> sections;
  std::vector<std::string> errors;

  [[nodiscard]] bool has(const std::string& section) const { return sections.count(section) != 0; }
  [[nodiscard]] std::optional<std::string> get(const std::string& section, const std::string& key) const {
    const auto s = sections.find(section);
    if (s == sections.end()) return std::nullopt;
    const auto k = s->second.find(key);
    if (k == s->second.end()) return std::nullopt;
    return k->second;
  }
};

std::string upper(std::string s) {
  for (char& c : s) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return s;
}

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return {};
  const auto e = s.find_last_not_of(" \t\r");
  return s.substr(b, e - b + 1);
}

Ini parse_ini(const std::string& path) {
  Ini ini;
  std::ifstream in{path};
  if (!in) {
    ini.errors.push_back("cannot open " + path);
    return ini;
  }
  std::string line;
  std::string section;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    line = trim(line);
    if (line.empty() || line[0] == ';') continue;
    if (line.front() == '[') {
      if (line.back() != ']') {
        ini.errors.push_back("line " + std::to_string(number) + ": bad section header");
        continue;
      }
      section = upper(line.substr(1, line.size() - 2));
      if (ini.sections.count(section) != 0) ini.errors.push_back("duplicate section [" + section + "]");
      ini.sections[section];
      continue;
    }
    const auto eq = line.find('=');
    if (eq == std::string::npos || section.empty()) {
      ini.errors.push_back("line " + std::to_string(number) + ": not key=value in a section: " + line);
      continue;
    }
    const std::string key = trim(line.substr(0, eq));
    auto& keys = ini.sections[section];
    if (keys.count(key) != 0) ini.errors.push_back("[" + section + "] duplicate key " + key);
    keys[key] = trim(line.substr(eq + 1));
  }
  return ini;
}

/// CiA 306 numbers: decimal, or hexadecimal with 0x; negative decimal. nullopt if not a number.
std::optional<std::int64_t> parse_number(const std::string& text) {
  if (text.empty()) return std::nullopt;
  std::size_t i = 0;
  const bool negative = text[0] == '-';
  if (negative) ++i;
  int base = 10;
  if (text.size() > i + 2 && text[i] == '0' && (text[i + 1] == 'x' || text[i + 1] == 'X')) {
    base = 16;
    i += 2;
  }
  if (i >= text.size()) return std::nullopt;
  std::int64_t value = 0;
  for (; i < text.size(); ++i) {
    const int c = std::tolower(static_cast<unsigned char>(text[i]));
    int digit = 0;
    if (c >= '0' && c <= '9') {
      digit = c - '0';
    } else if (base == 16 && c >= 'a' && c <= 'f') {
      digit = c - 'a' + 10;
    } else {
      return std::nullopt;
    }
    value = value * base + digit;
  }
  return negative ? -value : value;
}

std::string hex4(unsigned value) {
  char text[8];
  std::snprintf(text, sizeof text, "%04X", value);
  return text;
}

/// "hh:mmAM" / "hh:mmPM", hh 01..12, mm 00..59.
bool is_cia306_time(const std::string& t) {
  const auto digits = [&](std::size_t at) { return std::isdigit(static_cast<unsigned char>(t[at])) != 0; };
  if (t.size() != 7 || !digits(0) || !digits(1) || t[2] != ':' || !digits(3) || !digits(4)) return false;
  const int hours = std::stoi(t.substr(0, 2));
  const int minutes = std::stoi(t.substr(3, 2));
  return hours >= 1 && hours <= 12 && minutes <= 59 && (t.substr(5) == "AM" || t.substr(5) == "PM");
}

/// "mm-dd-yyyy", mm 01..12, dd 01..31.
bool is_cia306_date(const std::string& d) {
  if (d.size() != 10 || d[2] != '-' || d[5] != '-') return false;
  for (const std::size_t at : {0U, 1U, 3U, 4U, 6U, 7U, 8U, 9U}) {
    if (std::isdigit(static_cast<unsigned char>(d[at])) == 0) return false;
  }
  const int month = std::stoi(d.substr(0, 2));
  const int day = std::stoi(d.substr(3, 2));
  return month >= 1 && month <= 12 && day >= 1 && day <= 31;
}

std::string sub_section(std::uint16_t index, std::uint8_t sub) {
  char text[16];
  std::snprintf(text, sizeof text, "%04XSUB%X", static_cast<unsigned>(index), static_cast<unsigned>(sub));
  return text;
}

// ---- The EDS vocabulary (CiA 306 / CiA 301), independent of the writer ---------------------
std::uint16_t cia_data_type(SdoDataType type) {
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
  return 0xFFFF;
}

std::string cia_access(SdoAccess access) {
  switch (access) {
    case SdoAccess::read_only: return "ro";
    case SdoAccess::write_only: return "wo";
    case SdoAccess::read_write: return "rw";
    case SdoAccess::constant: return "const";
  }
  return "?";
}

std::pair<std::int64_t, std::int64_t> cia_range(SdoDataType type) {
  switch (type) {
    case SdoDataType::integer8: return {-128, 127};
    case SdoDataType::integer16: return {-32768, 32767};
    case SdoDataType::integer32: return {-2147483648LL, 2147483647LL};
    case SdoDataType::unsigned8: return {0, 255};
    case SdoDataType::unsigned16: return {0, 65535};
    case SdoDataType::unsigned32: return {0, 4294967295LL};
    default: return {0, 0};
  }
}

struct Device {
  DeviceProfile profile;
  const char* file;
  std::uint32_t product;  // docs/protocol.md: 1 joint controller, 2 F/T sensor, 3 tactile array
  int rx_pdos;
  int tx_pdos;
};

constexpr Device kDevices[] = {
    {DeviceProfile::joint_controller, "joint_controller.eds", 1, 1, 1},
    {DeviceProfile::force_torque_sensor, "force_torque_sensor.eds", 2, 1, 1},
    {DeviceProfile::tactile_array, "tactile_array.eds", 3, 0, 1},
};

class EdsFile : public ::testing::TestWithParam<Device> {
 protected:
  void SetUp() override {
    ini = parse_ini(std::string{HANDRIG_EDS_DIR} + "/" + GetParam().file);
    ASSERT_TRUE(ini.errors.empty()) << ini.errors.front();
  }
  [[nodiscard]] std::string value(const std::string& section, const std::string& key) const {
    const auto v = ini.get(section, key);
    return v ? *v : "<missing " + section + "." + key + ">";
  }
  [[nodiscard]] std::optional<std::int64_t> number(const std::string& section, const std::string& key) const {
    const auto v = ini.get(section, key);
    return v ? parse_number(*v) : std::nullopt;
  }
  const DeviceDictionary& dictionary() const { return device_dictionary(GetParam().profile); }
  Ini ini;
};

TEST_P(EdsFile, FileInfo_NamesTheFileWithFixedDates) {
  EXPECT_EQ(value("FILEINFO", "FileName"), GetParam().file);
  EXPECT_EQ(value("FILEINFO", "EDSVersion"), "4.0");
  EXPECT_TRUE(number("FILEINFO", "FileVersion").has_value());
  EXPECT_TRUE(number("FILEINFO", "FileRevision").has_value());
  // CiA 306 formats: time hh:mm(AM|PM), date mm-dd-yyyy. (Checked by hand, not by std::regex,
  // whose std::function internals GCC 12 warns about at -O1 under the sanitizers.)
  for (const char* key : {"CreationTime", "ModificationTime"}) {
    EXPECT_TRUE(is_cia306_time(value("FILEINFO", key))) << key << " = " << value("FILEINFO", key);
  }
  for (const char* key : {"CreationDate", "ModificationDate"}) {
    EXPECT_TRUE(is_cia306_date(value("FILEINFO", key))) << key << " = " << value("FILEINFO", key);
  }
}

TEST_P(EdsFile, DeviceInfo_IdentityBitRateBootUpAndPdoCounts) {
  // "HRIG" in ASCII, product 1/2/3, revision 1.0 (major in the upper 16 bits): docs/protocol.md.
  const std::int64_t hrig = ('H' << 24) | ('R' << 16) | ('I' << 8) | 'G';
  EXPECT_EQ(number("DEVICEINFO", "VendorNumber"), hrig);
  EXPECT_EQ(number("DEVICEINFO", "ProductNumber"), GetParam().product);
  EXPECT_EQ(number("DEVICEINFO", "RevisionNumber"), 0x00010000);
  for (const char* rate : {"10", "20", "50", "125", "250", "500", "800"}) {
    EXPECT_EQ(value("DEVICEINFO", std::string{"BaudRate_"} + rate), "0") << rate;
  }
  EXPECT_EQ(value("DEVICEINFO", "BaudRate_1000"), "1");
  EXPECT_EQ(value("DEVICEINFO", "SimpleBootUpSlave"), "1");
  EXPECT_EQ(value("DEVICEINFO", "SimpleBootUpMaster"), "0");
  EXPECT_EQ(value("DEVICEINFO", "Granularity"), "0");  // fixed mapping
  EXPECT_EQ(value("DEVICEINFO", "LSS_Supported"), "0");
  EXPECT_EQ(number("DEVICEINFO", "NrOfRXPDO"), GetParam().rx_pdos);
  EXPECT_EQ(number("DEVICEINFO", "NrOfTXPDO"), GetParam().tx_pdos);
  EXPECT_EQ(static_cast<int>(dictionary().receive_pdos().size()), GetParam().rx_pdos);
  EXPECT_EQ(static_cast<int>(dictionary().transmit_pdos().size()), GetParam().tx_pdos);
  EXPECT_EQ(value("DEVICEINFO", "ProductName"), std::string{dictionary().find({0x1008, 0})->default_text});
}

TEST_P(EdsFile, DummyUsage_TheDummiesTheMappingsUse) {
  for (int d = 1; d <= 7; ++d) {
    const std::string key = "Dummy000" + std::to_string(d);
    EXPECT_EQ(value("DUMMYUSAGE", key), d == 5 || d == 7 ? "1" : "0") << key;
  }
  // And the mappings use no other dummy than those two (UNSIGNED8 0x0005, UNSIGNED32 0x0007).
  for (const auto pdos : {dictionary().receive_pdos(), dictionary().transmit_pdos()}) {
    for (const PdoLayout& pdo : pdos) {
      for (const std::uint32_t m : pdo.mapping) {
        const std::uint32_t index = m >> 16;
        if (index <= 0x0007) {
          EXPECT_TRUE(index == 0x0005 || index == 0x0007) << std::hex << m;
        }
      }
    }
  }
}

TEST_P(EdsFile, ObjectLists_ListExactlyTheObjectsPresent) {
  std::set<std::uint16_t> mandatory, optional, manufacturer;
  for (const DictionaryEntry& e : dictionary().entries()) {
    const std::uint16_t i = e.multiplexer.index;
    if (i == 0x1000 || i == 0x1001 || i == 0x1018) {
      mandatory.insert(i);
    } else if (i >= 0x2000 && i <= 0x5FFF) {
      manufacturer.insert(i);
    } else {
      optional.insert(i);
    }
  }
  EXPECT_EQ(mandatory, (std::set<std::uint16_t>{0x1000, 0x1001, 0x1018}));
  const auto listed = [&](const std::string& section) {
    std::set<std::uint16_t> out;
    const auto count = number(section, "SupportedObjects");
    EXPECT_TRUE(count.has_value()) << section;
    EXPECT_EQ(ini.sections.at(section).size(), static_cast<std::size_t>(count.value_or(0)) + 1) << section;
    for (std::int64_t k = 1; k <= count.value_or(0); ++k) {
      const auto index = number(section, std::to_string(k));
      EXPECT_TRUE(index.has_value()) << section << " " << k;
      EXPECT_TRUE(out.insert(static_cast<std::uint16_t>(index.value_or(0))).second) << "listed twice: " << *index;
    }
    return out;
  };
  EXPECT_EQ(listed("MANDATORYOBJECTS"), mandatory);
  EXPECT_EQ(listed("OPTIONALOBJECTS"), optional);
  EXPECT_EQ(listed("MANUFACTUREROBJECTS"), manufacturer);
}

TEST_P(EdsFile, Sections_OnePerObjectAndPerSubIndex_NoOthers) {
  std::set<std::string> expected{"FILEINFO", "DEVICEINFO", "DUMMYUSAGE", "COMMENTS", "MANDATORYOBJECTS",
                                 "OPTIONALOBJECTS", "MANUFACTUREROBJECTS"};
  for (const DictionaryEntry& e : dictionary().entries()) {
    expected.insert(hex4(e.multiplexer.index));
    if (e.object_code != ObjectCode::variable) expected.insert(sub_section(e.multiplexer.index, e.multiplexer.sub_index));
  }
  std::set<std::string> present;
  for (const auto& [name, keys] : ini.sections) present.insert(name);
  EXPECT_EQ(present, expected);
}

TEST_P(EdsFile, EveryEntry_AsTheDictionaryDescribesIt) {
  std::map<std::uint16_t, int> subs;
  for (const DictionaryEntry& e : dictionary().entries()) ++subs[e.multiplexer.index];
  for (const DictionaryEntry& e : dictionary().entries()) {
    const std::string object = hex4(e.multiplexer.index);
    std::string section = object;
    if (e.object_code != ObjectCode::variable) {
      section = sub_section(e.multiplexer.index, e.multiplexer.sub_index);
      EXPECT_EQ(value(object, "ParameterName"), e.object_name) << object;
      EXPECT_EQ(number(object, "ObjectType"), e.object_code == ObjectCode::array ? 0x8 : 0x9) << object;
      EXPECT_EQ(number(object, "SubNumber"), subs[e.multiplexer.index]) << object;
    }
    SCOPED_TRACE("[" + section + "]");
    EXPECT_EQ(value(section, "ParameterName"), e.name);
    EXPECT_EQ(number(section, "ObjectType"), 0x7);
    EXPECT_EQ(number(section, "DataType"), cia_data_type(e.entry.type));
    EXPECT_EQ(value(section, "AccessType"), cia_access(e.entry.access));
    EXPECT_EQ(value(section, "PDOMapping"), e.pdo_mappable ? "1" : "0");
    if (e.entry.access == SdoAccess::write_only) {
      // A command: nothing reads it back, so the EDS gives no power-on value (CiA 306 makes
      // DefaultValue optional).
      EXPECT_FALSE(ini.get(section, "DefaultValue").has_value());
    } else if (!is_integer(e.entry.type)) {
      EXPECT_EQ(value(section, "DefaultValue"), e.default_text);
      EXPECT_FALSE(ini.get(section, "LowLimit").has_value());
      EXPECT_FALSE(ini.get(section, "HighLimit").has_value());
      continue;
    }
    const std::string text = value(section, "DefaultValue");
    if (e.entry.access == SdoAccess::write_only) {
      // nothing to compare
    } else if (e.plus_node_id) {
      ASSERT_EQ(text.rfind("$NODEID+", 0), 0U) << text;
      EXPECT_EQ(parse_number(text.substr(8)), e.default_value);
    } else {
      EXPECT_EQ(parse_number(text), e.default_value) << text;
    }
    const auto [low, high] = cia_range(e.entry.type);
    if (e.entry.min_value > low) {
      EXPECT_EQ(number(section, "LowLimit"), e.entry.min_value);
    } else {
      EXPECT_FALSE(ini.get(section, "LowLimit").has_value()) << "the type's own minimum needs no LowLimit";
    }
    if (e.entry.max_value < high) {
      EXPECT_EQ(number(section, "HighLimit"), e.entry.max_value);
    } else {
      EXPECT_FALSE(ini.get(section, "HighLimit").has_value()) << "the type's own maximum needs no HighLimit";
    }
  }
}

TEST_P(EdsFile, PdoRecords_TheFixedLayouts) {
  const auto check = [&](const PdoLayout& pdo, std::uint32_t cob_id_base) {
    EXPECT_EQ(pdo.cob_id_base, cob_id_base);
    const std::string map = hex4(pdo.mapping_index);
    EXPECT_EQ(number(map, "ObjectType"), 0x9);
    EXPECT_EQ(number(sub_section(pdo.mapping_index, 0), "DefaultValue"), static_cast<std::int64_t>(pdo.mapping.size()));
    std::uint32_t bits = 0;
    for (std::size_t i = 0; i < pdo.mapping.size(); ++i) {
      const std::string sub = sub_section(pdo.mapping_index, static_cast<std::uint8_t>(i + 1));
      EXPECT_EQ(number(sub, "DefaultValue"), pdo.mapping[i]) << sub;
      EXPECT_EQ(value(sub, "AccessType"), "ro") << sub;  // fixed mapping
      bits += pdo.mapping[i] & 0xFF;
    }
    EXPECT_EQ(bits, pdo.length * 8U);
    // CiA 301: the COB-ID's default is the predefined connection set's, node id added.
    EXPECT_EQ(value(sub_section(pdo.communication_index, 1), "DefaultValue"),
              "$NODEID+0x" + hex4(cob_id_base).substr(1));
  };
  for (const PdoLayout& pdo : dictionary().receive_pdos()) {
    EXPECT_EQ(pdo.communication_index, 0x1400);
    EXPECT_EQ(pdo.mapping_index, 0x1600);
    check(pdo, 0x200);
  }
  for (const PdoLayout& pdo : dictionary().transmit_pdos()) {
    EXPECT_EQ(pdo.communication_index, 0x1800);
    EXPECT_EQ(pdo.mapping_index, 0x1A00);
    check(pdo, 0x180);
  }
  if (dictionary().receive_pdos().empty()) {
    EXPECT_FALSE(ini.has("1400"));
    EXPECT_FALSE(ini.has("1600"));
  }
}

// CiA 301's communication profile as the standard defines it, not as the dictionary does.
TEST_P(EdsFile, CommunicationProfile_AsCiA301DefinesIt) {
  EXPECT_EQ(number("1000", "DataType"), 0x0007);
  EXPECT_TRUE(value("1000", "AccessType") == "ro" || value("1000", "AccessType") == "const");
  EXPECT_EQ(number("1001", "DataType"), 0x0005);
  EXPECT_EQ(value("1001", "AccessType"), "ro");
  EXPECT_EQ(number("1003", "ObjectType"), 0x8);
  EXPECT_EQ(value("1003SUB0", "AccessType"), "rw");  // writing 0 clears the history
  EXPECT_EQ(number("1003SUB0", "DefaultValue"), 0);  // the number of errors: none at power-on
  EXPECT_EQ(number("1003SUB1", "DataType"), 0x0007);
  EXPECT_EQ(number("1005", "DataType"), 0x0007);
  EXPECT_EQ(number("1005", "DefaultValue"), 0x80);
  EXPECT_EQ(number("1008", "DataType"), 0x0009);
  EXPECT_EQ(value("1014", "DefaultValue"), "$NODEID+0x80");
  EXPECT_EQ(number("1016SUB1", "DataType"), 0x0007);
  EXPECT_EQ(number("1017", "DataType"), 0x0006);
  EXPECT_EQ(value("1017", "AccessType"), "rw");
  EXPECT_EQ(number("1017", "DefaultValue"), 100);  // docs/protocol.md: heartbeat every 100 ms
  EXPECT_EQ(number("1018", "ObjectType"), 0x9);
  EXPECT_EQ(number("1018", "SubNumber"), 5);
  for (int sub = 1; sub <= 4; ++sub) {
    EXPECT_EQ(number("1018SUB" + std::to_string(sub), "DataType"), 0x0007);
    EXPECT_EQ(value("1018SUB" + std::to_string(sub), "AccessType"), "ro");
  }
  EXPECT_EQ(number("1019", "DataType"), 0x0005);
  EXPECT_EQ(number("1800SUB2", "DataType"), 0x0005);
  EXPECT_EQ(number("1800SUB3", "DataType"), 0x0006);
  EXPECT_EQ(number("1800SUB5", "DataType"), 0x0006);
  EXPECT_FALSE(ini.has("1800SUB4"));  // reserved (CiA 301)
  EXPECT_EQ(number("1800", "SubNumber"), 5);
}

INSTANTIATE_TEST_SUITE_P(DeviceTypes, EdsFile, ::testing::ValuesIn(kDevices),
                         [](const ::testing::TestParamInfo<Device>& param) {
                           std::string name = param.param.file;
                           return name.substr(0, name.find('.'));
                         });

// CiA 402 drive objects of the joint controller, per CiA 402's object definitions.
TEST(EdsJointController, Cia402Objects_TypesAndAccessPerAxis) {
  const Ini ini = parse_ini(std::string{HANDRIG_EDS_DIR} + "/joint_controller.eds");
  ASSERT_TRUE(ini.errors.empty());
  EXPECT_EQ(parse_number(ini.get("1000", "DefaultValue").value_or("")), 0x00020192);  // 402, servo drive
  struct Expect {
    std::uint16_t index;
    int type;
    const char* access;
  };
  const Expect objects[] = {{0x6040, 0x0006, "rw"}, {0x6041, 0x0006, "ro"}, {0x6060, 0x0002, "rw"},
                            {0x6061, 0x0002, "ro"}, {0x6064, 0x0004, "ro"}, {0x6065, 0x0007, "rw"},
                            {0x6066, 0x0006, "rw"}, {0x606C, 0x0004, "ro"}, {0x607A, 0x0004, "rw"},
                            {0x60FF, 0x0004, "rw"}, {0x6502, 0x0007, "ro"}};
  for (int axis = 0; axis < 6; ++axis) {
    for (const Expect& o : objects) {
      const std::string s = hex4(static_cast<unsigned>(o.index + 0x800 * axis));
      ASSERT_TRUE(ini.has(s)) << s;
      EXPECT_EQ(parse_number(ini.get(s, "DataType").value_or("")), o.type) << s;
      const std::string access = ini.get(s, "AccessType").value_or("");
      // A constant reads as read-only would.
      EXPECT_TRUE(access == o.access || (std::string{o.access} == "ro" && access == "const")) << s << " " << access;
    }
  }
  // The process data objects are mappable, the parameters are not.
  EXPECT_EQ(ini.get("6040", "PDOMapping").value_or(""), "1");
  EXPECT_EQ(ini.get("6064", "PDOMapping").value_or(""), "1");
  EXPECT_EQ(ini.get("6065", "PDOMapping").value_or(""), "0");
  // Supported drive modes: csp (bit 7) and csv (bit 8).
  EXPECT_EQ(parse_number(ini.get("6502", "DefaultValue").value_or("")), 0x180);
}

}  // namespace
}  // namespace handrig::canopen
