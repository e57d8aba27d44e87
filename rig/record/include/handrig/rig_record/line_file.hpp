#pragma once
// A file of text lines written so that a process killed at any moment (SIGKILL included) leaves
// only whole lines in it.
//
// Why not just "one write(2) per block of whole lines": Linux copies a write to a regular file
// page by page and gives up between two pages when a fatal signal is pending
// (generic_perform_write checks fatal_signal_pending before each page), so a SIGKILL can cut a
// block, and the line in it, at a 4 KiB boundary of the file. LineFile therefore never lets one
// write(2) cross a page boundary: a write lies within one page, is copied in one piece, and is all
// there or not at all. A line that would straddle a boundary starts the next page instead, and
// the line before it is padded to the boundary with spaces before its newline (trailing blanks,
// which CSV number fields and JSON lines both ignore). A line longer than a page cannot be
// written this way and is refused.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <span>
#include <system_error>

namespace handrig::rig_record {

/// The unit within which the kernel copies a write in one piece [bytes].
inline constexpr std::size_t kPageBytes = 4096;

class LineFile {
 public:
  /// Creates `path`, which must not exist (O_EXCL: nothing an earlier run wrote is overwritten).
  /// Throws std::system_error naming the path if it cannot.
  explicit LineFile(const std::filesystem::path& path);
  LineFile(const LineFile&) = delete;
  LineFile& operator=(const LineFile&) = delete;
  LineFile(LineFile&& other) noexcept;
  LineFile& operator=(LineFile&& other) noexcept;
  ~LineFile();

  /// Appends `text`, which must be zero or more whole lines (empty, or ending in '\n'), each at
  /// most kPageBytes long. Whole lines only reach the file. Returns an error (and writes none of
  /// the offending line or those after it) for a line that is too long, text not ending in '\n',
  /// or a failed write. Does not allocate.
  std::error_code append(std::span<const char> text) noexcept;
  /// fsync(2): what was appended survives a power loss too.
  std::error_code sync() noexcept;
  /// fdatasync(2), for a writer that makes the file durable as it goes: the final sync() then
  /// waits only for what came after. On this project's machines the disk's flush costs in
  /// proportion to what was written since the last one (a lift's 22 MB signals.csv took 25-45 ms
  /// to fsync at the end).
  std::error_code sync_data() noexcept;
  /// Bytes appended since the last sync() or sync_data() (or creation).
  [[nodiscard]] std::uint64_t bytes_not_synced() const noexcept { return offset_ - synced_; }

  /// Bytes in the file, padding included.
  [[nodiscard]] std::uint64_t size() const noexcept { return offset_; }
  [[nodiscard]] const std::filesystem::path& path() const noexcept { return path_; }

 private:
  std::error_code write_at(const char* data, std::size_t length, std::uint64_t offset) noexcept;
  std::error_code pad_to_page_end() noexcept;

  std::filesystem::path path_{};
  int fd_{-1};
  std::uint64_t offset_{0};
  std::uint64_t synced_{0};  ///< the size at the last sync() or sync_data()
};

}  // namespace handrig::rig_record
