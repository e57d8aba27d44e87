#pragma once
// Reads back a table this library wrote (signals.csv, plant.csv) against its schema: the header
// must be the schema's, every line must have its columns, numbers read back exactly (the writer
// uses the shortest exact form), labels back to their index. For the end of a run, not the cycle.

#include "handrig/rig_record/csv.hpp"

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

namespace handrig::rig_record {

struct TableRead {
  std::vector<Row> rows{};
  /// Empty when the whole file read; else what stopped the reading, with the file and line
  /// ("plant.csv line 812: 77 fields, the header has 78"). The rows before it are kept.
  std::string problem{};
  /// The last line had no newline (a writer killed mid-line cannot leave one, but a copy can):
  /// it is not among the rows.
  bool cut_last_line{false};
  bool missing{false};  ///< the file does not exist
};

/// Reads `path` against `schema`. Allocates; never throws for the file's content.
TableRead read_table(const std::filesystem::path& path, const CsvSchema& schema);

}  // namespace handrig::rig_record
