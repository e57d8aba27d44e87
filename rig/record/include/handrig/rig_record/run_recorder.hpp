#pragma once
// The cyclic side's way into the run directory. The control loop (1 kHz) must neither allocate
// nor wait for the disk, so it only copies fixed-size records into preallocated single-producer
// single-consumer rings (boost::lockfree::spsc_queue: wait-free push, no allocation after
// construction); a writer thread drains them every `drain_period`, formats the lines and appends
// them to LineFiles (whole lines only, see line_file.hpp). A full ring drops the record and
// counts it; push never blocks.
//
// One producer at a time per ring: the control thread during the loop; set-up code before the
// loop starts (or after it ends) may push too, since starting and joining threads orders them.

#include "handrig/rig_record/csv.hpp"
#include "handrig/rig_record/events.hpp"
#include "handrig/rig_record/line_file.hpp"
#include "handrig/rig_record/run_directory.hpp"

#include <atomic>
#include <chrono>
#include <cstdint>
#include <memory>
#include <string>
#include <thread>

namespace handrig::rig_record {

struct RecorderOptions {
  /// Rows the signal ring holds: at 1 kHz, 4096 rows give the writer 4 s of slack (4 MiB).
  std::size_t row_capacity{4096};
  /// Events the event ring holds.
  std::size_t event_capacity{1024};
  /// How often the writer thread drains the rings. A kill loses at most this much of the record
  /// (what was still in the rings), never a line already written.
  std::chrono::milliseconds drain_period{10};
  /// Formatted text is written in blocks up to this size [bytes] (one write(2) per page piece).
  std::size_t block_bytes{64 * 1024};
  /// The writer fdatasyncs a file each time this much more has been written to it (0: only at
  /// finish()), so that finish() does not wait for the whole file's flush (LineFile::sync_data).
  /// The rings must hold what the loop produces meanwhile (a few ms).
  std::uint64_t sync_every_bytes{0};
};

struct RecorderStats {
  std::uint64_t rows_pushed{0};
  std::uint64_t rows_dropped{0};  ///< the ring was full
  std::uint64_t rows_written{0};
  std::uint64_t events_pushed{0};
  std::uint64_t events_dropped{0};
  std::uint64_t events_written{0};
  std::uint64_t write_errors{0};  ///< appends that failed (a full disk); the lines are lost
};

class RunRecorder {
 public:
  /// Creates `csv_name` (header written at once) and events.jsonl in the run directory, sizes the
  /// rings and starts the writer thread. Throws std::system_error / std::invalid_argument naming
  /// the file or the option that is wrong.
  RunRecorder(const RunDirectory& directory, const std::string& csv_name, CsvSchema schema,
              RecorderOptions options = {});
  /// The same for a table alone at `csv_path` (a file that must not exist yet), with events into
  /// `events_path`, or none if it is empty (push(Event) then counts a drop). An empty `csv_path`
  /// keeps no table: push(Row) is counted as pushed and keeps nothing (a run that records its
  /// summary and events only, `run.record: summary`), which is not a drop.
  RunRecorder(const std::filesystem::path& csv_path, const std::filesystem::path& events_path, CsvSchema schema,
              RecorderOptions options = {});
  RunRecorder(const RunRecorder&) = delete;
  RunRecorder& operator=(const RunRecorder&) = delete;
  /// Calls finish().
  ~RunRecorder();

  /// Queues one row (the first schema().size() values). Wait-free, allocates nothing; returns
  /// false and counts a drop when the ring is full.
  bool push(const Row& row) noexcept;
  /// Queues one event; as push().
  bool push(const Event& event) noexcept;
  /// Queues one row, waiting while the ring is full (sleeping a fraction of a millisecond at a
  /// time; allocates nothing): for a loop in simulated time, which may wait for the writer and
  /// must lose nothing. A wait is not a drop and is not counted as one. Once finish() has begun
  /// it behaves as push() (no writer is left to make room).
  void push_waiting(const Row& row) noexcept;
  /// Queues one event, waiting as push_waiting(Row) does; without an events file, a drop as push().
  void push_waiting(const Event& event) noexcept;

  /// Stops the writer after it has written everything queued, fsyncs the files. Idempotent.
  RecorderStats finish();
  /// The counters so far (safe from any thread).
  [[nodiscard]] RecorderStats stats() const noexcept;
  [[nodiscard]] const CsvSchema& schema() const noexcept;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace handrig::rig_record
