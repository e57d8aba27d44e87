#include "handrig/rig_record/csv.hpp"

#include <charconv>
#include <cmath>
#include <cstring>
#include <set>
#include <stdexcept>

namespace handrig::rig_record {

CsvSchema::CsvSchema(std::vector<Column> columns) : columns_(std::move(columns)) {
  if (columns_.empty()) throw std::invalid_argument("CSV schema: no columns");
  if (columns_.size() > kMaxColumns) {
    throw std::invalid_argument("CSV schema: " + std::to_string(columns_.size()) + " columns, at most " +
                                std::to_string(kMaxColumns));
  }
  std::set<std::string> seen;
  for (const Column& column : columns_) {
    if (column.name.empty()) throw std::invalid_argument("CSV schema: a column has an empty name");
    if (column.name.find_first_of(",\"\n\r ") != std::string::npos) {
      throw std::invalid_argument("CSV schema: column name '" + column.name + "' needs quoting");
    }
    if (!seen.insert(column.name).second) {
      throw std::invalid_argument("CSV schema: column '" + column.name + "' appears twice");
    }
    for (const std::string& label : column.labels) {
      if (label.empty() || label.size() > 24 || label.find_first_of(",\"\n\r ") != std::string::npos) {
        throw std::invalid_argument("CSV schema: column '" + column.name + "': label '" + label +
                                    "' must be 1-24 characters with no comma, quote, space or newline");
      }
    }
  }
}

std::size_t CsvSchema::index_of(const std::string& name) const {
  for (std::size_t i = 0; i < columns_.size(); ++i) {
    if (columns_[i].name == name) return i;
  }
  throw std::out_of_range("CSV schema: no column '" + name + "'");
}

std::string CsvSchema::header_line() const {
  std::string line;
  for (std::size_t i = 0; i < columns_.size(); ++i) {
    if (i > 0) line += ',';
    line += columns_[i].name;
  }
  line += '\n';
  return line;
}

std::uint64_t row_count(double value, std::uint64_t fallback) noexcept {
  constexpr double kLargestExact = 9007199254740992.0;  // 2^53
  if (!(value >= 0.0 && value <= kLargestExact) || value != std::floor(value)) return fallback;
  return static_cast<std::uint64_t>(value);
}

std::size_t format_row(const CsvSchema& schema, const Row& row, std::span<char> out) noexcept {
  char* cursor = out.data();
  char* const end = out.data() + out.size();
  const std::vector<Column>& columns = schema.columns();
  for (std::size_t i = 0; i < columns.size(); ++i) {
    if (i > 0) {
      if (cursor == end) return 0;
      *cursor++ = ',';
    }
    const double value = row.values[i];
    const std::vector<std::string>& labels = columns[i].labels;
    if (!labels.empty() && value >= 0.0 && value < static_cast<double>(labels.size())) {
      const std::string& label = labels[static_cast<std::size_t>(value)];
      if (static_cast<std::size_t>(end - cursor) < label.size()) return 0;
      std::memcpy(cursor, label.data(), label.size());
      cursor += label.size();
      continue;
    }
    if (std::isnan(value)) {
      // to_chars would write "nan" or "-nan"; one spelling for readers.
      if (end - cursor < 3) return 0;
      std::memcpy(cursor, "nan", 3);
      cursor += 3;
      continue;
    }
    const std::to_chars_result result = std::to_chars(cursor, end, value);
    if (result.ec != std::errc{}) return 0;
    cursor = result.ptr;
  }
  if (cursor == end) return 0;
  *cursor++ = '\n';
  return static_cast<std::size_t>(cursor - out.data());
}

}  // namespace handrig::rig_record
