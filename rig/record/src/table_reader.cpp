#include "handrig/rig_record/table_reader.hpp"

#include <charconv>
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>
#include <string_view>

namespace handrig::rig_record {
namespace {

std::string_view trimmed(std::string_view field) {
  // LineFile pads a line that would straddle a page with spaces before its newline.
  while (!field.empty() && (field.back() == ' ' || field.back() == '\r')) field.remove_suffix(1);
  return field;
}

bool parse_field(std::string_view field, const Column& column, double& value) {
  field = trimmed(field);
  if (!column.labels.empty()) {
    for (std::size_t i = 0; i < column.labels.size(); ++i) {
      if (field == column.labels[i]) {
        value = static_cast<double>(i);
        return true;
      }
    }
  }
  if (field == "nan") {
    value = std::numeric_limits<double>::quiet_NaN();
    return true;
  }
  const char* end = field.data() + field.size();
  const std::from_chars_result r = std::from_chars(field.data(), end, value);
  return r.ec == std::errc{} && r.ptr == end;
}

}  // namespace

TableRead read_table(const std::filesystem::path& path, const CsvSchema& schema) {
  TableRead out;
  std::ifstream in{path, std::ios::binary};
  const std::string name = path.filename().string();
  if (!in) {
    out.missing = !std::filesystem::exists(path);
    out.problem = name + (out.missing ? ": missing" : ": cannot be read");
    return out;
  }
  std::stringstream buffer;
  buffer << in.rdbuf();
  const std::string text = buffer.str();
  std::string header = schema.header_line();
  header.pop_back();  // its '\n'
  std::size_t start = 0;
  std::size_t line_number = 0;
  const std::vector<Column>& columns = schema.columns();
  while (start < text.size()) {
    const std::size_t newline = text.find('\n', start);
    if (newline == std::string::npos) {
      out.cut_last_line = true;
      break;
    }
    const std::string_view line{text.data() + start, newline - start};
    start = newline + 1;
    ++line_number;
    if (line_number == 1) {
      if (trimmed(line) != header) {
        out.problem = name + ": its header is not the " + std::to_string(columns.size()) + "-column schema's";
        return out;
      }
      continue;
    }
    Row row;
    std::size_t column = 0;
    std::size_t field_start = 0;
    bool bad = false;
    while (!bad) {
      const std::size_t comma = line.find(',', field_start);
      const std::string_view field = line.substr(field_start, comma == std::string_view::npos ? line.npos : comma - field_start);
      if (column >= columns.size()) {
        bad = true;
        break;
      }
      if (!parse_field(field, columns[column], row.values[column])) {
        out.problem = name + " line " + std::to_string(line_number) + ": column " + columns[column].name +
                      " is not a number: '" + std::string(trimmed(field)) + "'";
        return out;
      }
      ++column;
      if (comma == std::string_view::npos) break;
      field_start = comma + 1;
    }
    if (bad || column != columns.size()) {
      out.problem = name + " line " + std::to_string(line_number) + ": " +
                    (bad ? "more" : std::to_string(column)) + " fields, the header has " +
                    std::to_string(columns.size());
      return out;
    }
    out.rows.push_back(row);
  }
  if (line_number == 0) out.problem = name + ": empty (no header)";
  return out;
}

}  // namespace handrig::rig_record
