#include "handrig/canopen/object_dictionary.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace handrig::canopen {
namespace {

std::string name(SdoMultiplexer multiplexer) {
  static constexpr char kHex[] = "0123456789ABCDEF";
  std::string text = "0x";
  const unsigned index = multiplexer.index;  // promoted to unsigned, not int, before the shifts
  for (unsigned shift = 16; shift > 0; shift -= 4) text += kHex[(index >> (shift - 4U)) & 0xFU];
  text += ':';
  text += std::to_string(multiplexer.sub_index);
  return text;
}

}  // namespace

BufferObjectDictionary::BufferObjectDictionary(std::span<const BufferEntry> entries)
    : entries_{entries} {
  for (std::size_t i = 0; i < entries_.size(); ++i) {
    const BufferEntry& e = entries_[i];
    const std::string where = "BufferObjectDictionary: entry " + name(e.multiplexer) + ": ";
    for (std::size_t j = 0; j < i; ++j) {
      if (entries_[j].multiplexer == e.multiplexer) throw std::invalid_argument(where + "duplicate");
    }
    if (is_integer(e.entry.type)) {
      if (e.storage.size() != fixed_size(e.entry.type)) {
        throw std::invalid_argument(where + "storage must be the integer's size");
      }
      if (e.entry.min_value > e.entry.max_value) {
        throw std::invalid_argument(where + "min_value above max_value");
      }
    } else {
      if (e.entry.max_size == 0) throw std::invalid_argument(where + "variable entry needs max_size");
      if (e.storage.size() != e.entry.max_size) {
        throw std::invalid_argument(where + "storage must be max_size bytes");
      }
      if (e.length == nullptr) throw std::invalid_argument(where + "variable entry needs length");
      if (*e.length > e.entry.max_size) throw std::invalid_argument(where + "length above max_size");
    }
    largest_ = std::max(largest_, capacity(e.entry));
  }
}

const BufferEntry* BufferObjectDictionary::lookup(SdoMultiplexer multiplexer) const noexcept {
  for (const BufferEntry& e : entries_) {
    if (e.multiplexer == multiplexer) return &e;
  }
  return nullptr;
}

std::uint32_t BufferObjectDictionary::find(SdoMultiplexer multiplexer,
                                           SdoEntry& entry) const noexcept {
  if (const BufferEntry* e = lookup(multiplexer)) {
    entry = e->entry;
    return 0;
  }
  const bool index_exists = std::any_of(entries_.begin(), entries_.end(), [&](const BufferEntry& e) {
    return e.multiplexer.index == multiplexer.index;
  });
  return index_exists ? sdo_abort::sub_index_does_not_exist : sdo_abort::object_does_not_exist;
}

std::uint32_t BufferObjectDictionary::read(SdoMultiplexer multiplexer, std::span<std::uint8_t> out,
                                           std::uint32_t& length) noexcept {
  const BufferEntry* e = lookup(multiplexer);
  if (e == nullptr) return sdo_abort::object_does_not_exist;
  const std::uint32_t size =
      is_integer(e->entry.type) ? fixed_size(e->entry.type) : *e->length;
  if (out.size() < size) return sdo_abort::general_error;
  std::copy_n(e->storage.begin(), size, out.begin());
  length = size;
  return 0;
}

std::uint32_t BufferObjectDictionary::write(SdoMultiplexer multiplexer,
                                            std::span<const std::uint8_t> value) noexcept {
  const BufferEntry* e = lookup(multiplexer);
  if (e == nullptr) return sdo_abort::object_does_not_exist;
  if (value.size() > e->storage.size()) return sdo_abort::length_too_high;
  std::copy(value.begin(), value.end(), e->storage.begin());
  if (!is_integer(e->entry.type)) *e->length = static_cast<std::uint32_t>(value.size());
  return 0;
}

}  // namespace handrig::canopen
