#pragma once
// The run directory: one new directory per run, never reusing or overwriting anything.
//
//   OUT/<experiment>-<YYYYmmddTHHMMSSZ>[-n]/
//       config.yaml     the resolved configuration (every default filled in)
//       summary.json    {"status": "incomplete"} from the start, replaced atomically at the end
//       events.jsonl    the events log (JSON lines)
//       signals.csv     the decoded signals (manipulation experiments), iterations.csv (optimizer)
//       bus.log         the bus in candump format (manipulation experiments)
//
// See docs/run-directory.md.

#include <nlohmann/json.hpp>

#include <chrono>
#include <filesystem>
#include <string>
#include <string_view>

namespace handrig::rig_record {

class RunDirectory {
 public:
  /// Creates a new run directory under `out` (created if missing) named after the experiment and
  /// `start` (UTC, to the second), holding its first summary.json, incomplete_summary(experiment,
  /// kind, start): the directory is recognizable as a run from the moment its name exists. It is
  /// built under a hidden staging name in `out` (".staging-<experiment>-..."), the summary written
  /// and fsynced there, then renamed into place with renameat2(RENAME_NOREPLACE), which fails
  /// rather than replace anything; if the name is taken, -2, -3, ... is appended (up to 1000), so
  /// two runs started in the same second (or at once) get different directories. A kill before
  /// the rename leaves only a hidden staging directory (safe to delete), which no run's name can
  /// match. Throws std::runtime_error when `out` is itself a run directory (it holds a
  /// summary.json: give its parent), `experiment` is not a plain name, or the directory cannot be
  /// made.
  static RunDirectory create(const std::filesystem::path& out, std::string_view experiment, std::string_view kind,
                             std::chrono::system_clock::time_point start);

  /// An existing run directory, for reading (report, compare). Throws std::runtime_error if it
  /// has no summary.json.
  static RunDirectory open(const std::filesystem::path& path);

  [[nodiscard]] const std::filesystem::path& path() const noexcept { return path_; }
  [[nodiscard]] std::filesystem::path file(std::string_view name) const { return path_ / name; }

 private:
  explicit RunDirectory(std::filesystem::path path) : path_(std::move(path)) {}
  std::filesystem::path path_{};
};

/// The run directory's name stamp for `time`: YYYYmmddTHHMMSSZ (UTC).
std::string utc_stamp(std::chrono::system_clock::time_point time);
/// ISO 8601 UTC with milliseconds: 2026-12-12T10:49:43.123Z.
std::string utc_iso8601(std::chrono::system_clock::time_point time);

/// Writes a new file `path` that must not exist (O_EXCL), whole, and fsyncs it. Throws
/// std::system_error naming the path.
void write_new_file(const std::filesystem::path& path, std::string_view content);

/// Replaces `path` atomically: writes `path`.tmp, fsyncs it, renames it over `path` and fsyncs
/// the directory, so a reader (or a kill) sees the old content or the new, never a mix.
/// Throws std::system_error naming the path.
void replace_file_atomically(const std::filesystem::path& path, std::string_view content);

/// Reads a whole file; throws std::runtime_error naming it.
std::string read_file(const std::filesystem::path& path);

/// The summary a run starts with (RunDirectory::create writes it): {"experiment", "kind",
/// "status": "incomplete", "started_utc"}. A run killed before its end keeps this, marked
/// incomplete.
nlohmann::json incomplete_summary(std::string_view experiment, std::string_view kind,
                                  std::chrono::system_clock::time_point start);

}  // namespace handrig::rig_record
