#pragma once
// CSV tables of fixed-size rows: a schema (column names, units, labels for enumerations) fixed
// at set-up, rows of numbers pushed by the cyclic side, text formatted by the writer thread.

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace handrig::rig_record {

/// Most columns a row can carry: rows are fixed-size so that a ring of them is preallocated.
inline constexpr std::size_t kMaxColumns = 128;

struct Column {
  /// Header name, unit included as a suffix (`time_s`, `finger1_force_desired_z_n`).
  std::string name{};
  /// Empty: the value is a number, written in the shortest form that reads back exactly
  /// (std::to_chars); NaN is written as `nan`. Otherwise the value is an index into `labels`
  /// and the label is written (an index outside them is written as the number).
  std::vector<std::string> labels{};
  /// One line of documentation (unit and frame), for docs/run-directory.md and tests.
  std::string description{};
};

/// A table's columns, in order. Throws std::invalid_argument at construction for an empty
/// schema, more than kMaxColumns columns, a repeated or empty name, or a name needing quotes.
class CsvSchema {
 public:
  explicit CsvSchema(std::vector<Column> columns);
  [[nodiscard]] std::size_t size() const noexcept { return columns_.size(); }
  [[nodiscard]] const std::vector<Column>& columns() const noexcept { return columns_; }
  /// Index of the column called `name`; throws std::out_of_range naming it if there is none.
  [[nodiscard]] std::size_t index_of(const std::string& name) const;
  /// The header line, '\n' included.
  [[nodiscard]] std::string header_line() const;

 private:
  std::vector<Column> columns_{};
};

/// One row of a table: the first `schema.size()` values are meaningful.
struct Row {
  std::array<double, kMaxColumns> values{};
};

/// A count read back from a row (a cycle, a sync, an index): the value if it is a whole number in
/// [0, 2^53], else `fallback`. Converting anything else (NaN, negative, huge) with a cast would
/// be undefined; a damaged file must not make it so.
std::uint64_t row_count(double value, std::uint64_t fallback = 0) noexcept;

/// Longest line format_row() can write: 24 characters per number and a separator.
inline constexpr std::size_t kMaxRowChars = kMaxColumns * 25 + 1;

/// Writes `row` as one CSV line ending in '\n' into `out`. Returns the length, or 0 if `out` is
/// too small (it never is at kMaxRowChars unless labels are longer than 24 characters).
/// Does not allocate.
std::size_t format_row(const CsvSchema& schema, const Row& row, std::span<char> out) noexcept;

}  // namespace handrig::rig_record
