#pragma once
// The object dictionary as the SDO server sees it (CiA 301): entries addressed by (index,
// sub-index), each with a data type, an access and, for integers, the range a write may set.
// `ObjectDictionary` is the interface the server reads and writes through; it does not own the
// dictionary (a device node does). `BufferObjectDictionary` is a ready-made implementation over
// a table of entries bound to caller-owned storage, built once at set-up.

#include <cstdint>
#include <limits>
#include <span>

#include "handrig/canopen/sdo.hpp"

namespace handrig::canopen {

/// CiA 301 access types. `constant` reads like read_only (a write is
/// sdo_abort::write_of_read_only) and says the value never changes.
enum class SdoAccess : std::uint8_t { read_only, write_only, read_write, constant };

/// The data types the server serves (CiA 301 static data types). Integers are little endian of
/// their fixed size; strings and domains are byte sequences of variable length up to a maximum.
enum class SdoDataType : std::uint8_t {
  unsigned8,
  unsigned16,
  unsigned32,
  integer8,
  integer16,
  integer32,
  visible_string,
  octet_string,
  domain,
};

/// Size in bytes of a fixed-size type (1, 2 or 4); 0 for the variable-size ones.
[[nodiscard]] constexpr std::uint32_t fixed_size(SdoDataType type) noexcept {
  switch (type) {
    case SdoDataType::unsigned8:
    case SdoDataType::integer8: return 1;
    case SdoDataType::unsigned16:
    case SdoDataType::integer16: return 2;
    case SdoDataType::unsigned32:
    case SdoDataType::integer32: return 4;
    case SdoDataType::visible_string:
    case SdoDataType::octet_string:
    case SdoDataType::domain: return 0;
  }
  return 0;
}
[[nodiscard]] constexpr bool is_integer(SdoDataType type) noexcept { return fixed_size(type) != 0; }
[[nodiscard]] constexpr bool is_signed(SdoDataType type) noexcept {
  return type == SdoDataType::integer8 || type == SdoDataType::integer16 ||
         type == SdoDataType::integer32;
}

/// One entry's description: what the server checks before it reads or writes.
struct SdoEntry {
  SdoDataType type{SdoDataType::unsigned8};
  SdoAccess access{SdoAccess::read_only};
  /// Variable-size types: the largest value, in bytes (at least 1). Ignored for integers.
  std::uint32_t max_size{0};
  /// Integers: the inclusive range a download may write, in the type's own value (sign
  /// extended for the integerN types). Above: sdo_abort::value_too_high, below:
  /// value_too_low. The defaults accept every value of every type.
  std::int64_t min_value{std::numeric_limits<std::int64_t>::min()};
  std::int64_t max_value{std::numeric_limits<std::int64_t>::max()};
};

/// The size the server reserves for an entry: the fixed size, or the maximum.
[[nodiscard]] constexpr std::uint32_t capacity(const SdoEntry& entry) noexcept {
  return is_integer(entry.type) ? fixed_size(entry.type) : entry.max_size;
}

/// What the SDO server needs of a dictionary. Called from the server's cyclic path: no
/// allocation, no exception; a refusal is an SDO abort code (0 = done).
class ObjectDictionary {
 public:
  ObjectDictionary() = default;
  ObjectDictionary(const ObjectDictionary&) = delete;
  ObjectDictionary& operator=(const ObjectDictionary&) = delete;
  virtual ~ObjectDictionary() = default;

  /// Fills `entry` and returns 0, or returns sdo_abort::object_does_not_exist (no such index)
  /// or sdo_abort::sub_index_does_not_exist (the index exists, the sub-index does not).
  [[nodiscard]] virtual std::uint32_t find(SdoMultiplexer multiplexer,
                                           SdoEntry& entry) const noexcept = 0;
  /// Copies the current value's bytes into `out` (at least capacity(entry) bytes) and sets
  /// `length` (bytes); returns 0, or an abort code if the value cannot be read now.
  [[nodiscard]] virtual std::uint32_t read(SdoMultiplexer multiplexer, std::span<std::uint8_t> out,
                                           std::uint32_t& length) noexcept = 0;
  /// Stores a value whose access, length and range the server has checked against the entry;
  /// returns 0, or an abort code refusing it (e.g. sdo_abort::value_range_exceeded for a value
  /// inside [min, max] that the device does not accept).
  [[nodiscard]] virtual std::uint32_t write(SdoMultiplexer multiplexer,
                                            std::span<const std::uint8_t> value) noexcept = 0;
  /// The largest capacity() of all entries, in bytes: the server sizes its transfer buffer from
  /// it at set-up.
  [[nodiscard]] virtual std::uint32_t largest_entry_size() const noexcept = 0;
};

/// A dictionary entry bound to storage its owner keeps alive as long as the dictionary.
struct BufferEntry {
  SdoMultiplexer multiplexer{};
  SdoEntry entry{};
  /// The value's bytes: exactly fixed_size(type) for integers, max_size for variable types.
  std::span<std::uint8_t> storage{};
  /// Variable types: the current length in bytes (<= max_size), updated by writes. Required for
  /// them, unused for integers.
  std::uint32_t* length{nullptr};
};

/// An ObjectDictionary over a caller-owned table of BufferEntry (neither the table nor the
/// storage is copied or owned). Lookup is a linear search: device dictionaries have tens of
/// entries and SDO is not the 1 kHz path.
class BufferObjectDictionary : public ObjectDictionary {
 public:
  /// Throws std::invalid_argument for a duplicate multiplexer, storage of the wrong size, a
  /// variable entry without max_size or length, a length above max_size, or min > max.
  explicit BufferObjectDictionary(std::span<const BufferEntry> entries);

  [[nodiscard]] std::uint32_t find(SdoMultiplexer multiplexer,
                                   SdoEntry& entry) const noexcept override;
  [[nodiscard]] std::uint32_t read(SdoMultiplexer multiplexer, std::span<std::uint8_t> out,
                                   std::uint32_t& length) noexcept override;
  [[nodiscard]] std::uint32_t write(SdoMultiplexer multiplexer,
                                    std::span<const std::uint8_t> value) noexcept override;
  [[nodiscard]] std::uint32_t largest_entry_size() const noexcept override { return largest_; }

 private:
  [[nodiscard]] const BufferEntry* lookup(SdoMultiplexer multiplexer) const noexcept;

  std::span<const BufferEntry> entries_{};
  std::uint32_t largest_{0};
};

}  // namespace handrig::canopen
