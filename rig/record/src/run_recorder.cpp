#include "handrig/rig_record/run_recorder.hpp"

#include <boost/lockfree/spsc_queue.hpp>

#include <optional>
#include <stdexcept>
#include <vector>

namespace handrig::rig_record {

struct RunRecorder::Impl {
  Impl(const std::filesystem::path& csv_path, const std::filesystem::path& events_path, CsvSchema table_schema,
       RecorderOptions recorder_options)
      : schema(std::move(table_schema)),
        options(recorder_options),
        rows(recorder_options.row_capacity),
        events(recorder_options.event_capacity) {
    if (!events_path.empty()) events_file.emplace(events_path);
    block.resize(options.block_bytes + kMaxRowChars + kMaxEventChars);
    if (csv_path.empty()) return;  // no table: the rows are not kept
    csv.emplace(csv_path);
    const std::string header = schema.header_line();
    if (const std::error_code error = csv->append(header)) {
      throw std::system_error(error, "cannot write the header of " + csv->path().string());
    }
  }

  // The writer thread: drain, sleep, until told to stop; then drain what is left.
  void run() {
    while (!stopping.load(std::memory_order_acquire)) {
      drain();
      std::this_thread::sleep_for(options.drain_period);
    }
    drain();
  }

  void flush_block(LineFile& file, std::size_t& used) noexcept {
    if (used == 0) return;
    if (file.append(std::span<const char>(block.data(), used)))
      write_errors.fetch_add(1, std::memory_order_relaxed);
    used = 0;
    // Make the file durable as the run goes, on this thread, so that finish()'s fsync on the
    // loop's side waits only for the last stretch. A failure is a write error like any other
    // (Linux reports a lost write to one sync only).
    if (options.sync_every_bytes > 0 && file.bytes_not_synced() >= options.sync_every_bytes && file.sync_data())
      write_errors.fetch_add(1, std::memory_order_relaxed);
  }

  void drain() noexcept {
    std::size_t used = 0;
    std::uint64_t written = 0;
    while (csv && rows.pop(row_scratch)) {
      const std::size_t n =
          format_row(schema, row_scratch, std::span<char>(block.data() + used, block.size() - used));
      if (n == 0) {
        write_errors.fetch_add(1, std::memory_order_relaxed);
        continue;
      }
      used += n;
      ++written;
      if (used >= options.block_bytes) flush_block(*csv, used);
    }
    if (csv) flush_block(*csv, used);
    rows_written.fetch_add(written, std::memory_order_relaxed);
    written = 0;
    if (!events_file) return;
    while (events.pop(event_scratch)) {
      const std::size_t n =
          format_event(event_scratch, std::span<char>(block.data() + used, block.size() - used));
      if (n == 0) {
        write_errors.fetch_add(1, std::memory_order_relaxed);
        continue;
      }
      used += n;
      ++written;
      if (used >= options.block_bytes) flush_block(*events_file, used);
    }
    flush_block(*events_file, used);
    events_written.fetch_add(written, std::memory_order_relaxed);
  }

  CsvSchema schema;
  RecorderOptions options;
  boost::lockfree::spsc_queue<Row> rows;
  boost::lockfree::spsc_queue<Event> events;
  std::optional<LineFile> csv{};  ///< none: a recorder of events only (the rows are not kept)
  std::optional<LineFile> events_file{};
  std::vector<char> block{};
  Row row_scratch{};
  Event event_scratch{};
  std::atomic<bool> stopping{false};
  std::atomic<std::uint64_t> rows_pushed{0};
  std::atomic<std::uint64_t> rows_dropped{0};
  std::atomic<std::uint64_t> rows_written{0};
  std::atomic<std::uint64_t> events_pushed{0};
  std::atomic<std::uint64_t> events_dropped{0};
  std::atomic<std::uint64_t> events_written{0};
  std::atomic<std::uint64_t> write_errors{0};
  std::thread writer{};
  bool finished{false};
};

RunRecorder::RunRecorder(const RunDirectory& directory, const std::string& csv_name, CsvSchema schema,
                         RecorderOptions options)
    : RunRecorder(directory.file(csv_name), directory.file("events.jsonl"), std::move(schema), options) {}

RunRecorder::RunRecorder(const std::filesystem::path& csv_path, const std::filesystem::path& events_path,
                         CsvSchema schema, RecorderOptions options) {
  if (options.row_capacity == 0) throw std::invalid_argument("recorder: row_capacity must be > 0");
  if (options.event_capacity == 0) throw std::invalid_argument("recorder: event_capacity must be > 0");
  if (options.block_bytes < kPageBytes) throw std::invalid_argument("recorder: block_bytes must be >= 4096");
  impl_ = std::make_unique<Impl>(csv_path, events_path, std::move(schema), options);
  impl_->writer = std::thread([this] { impl_->run(); });
}

RunRecorder::~RunRecorder() {
  if (impl_) finish();
}

bool RunRecorder::push(const Row& row) noexcept {
  impl_->rows_pushed.fetch_add(1, std::memory_order_relaxed);
  if (!impl_->csv) return true;  // no table: not kept, by the run's choice, and not a drop
  if (impl_->rows.push(row)) return true;
  impl_->rows_dropped.fetch_add(1, std::memory_order_relaxed);
  return false;
}

bool RunRecorder::push(const Event& event) noexcept {
  impl_->events_pushed.fetch_add(1, std::memory_order_relaxed);
  if (impl_->events_file && impl_->events.push(event)) return true;
  impl_->events_dropped.fetch_add(1, std::memory_order_relaxed);
  return false;
}

namespace {
// How long push_waiting sleeps before trying a full ring again: a fraction of the writer's drain
// period, which is when room appears.
constexpr std::chrono::microseconds kFullRingWait{200};
}  // namespace

void RunRecorder::push_waiting(const Row& row) noexcept {
  while (impl_->csv && !impl_->rows.push(row)) {
    if (impl_->stopping.load(std::memory_order_acquire)) {
      impl_->rows_dropped.fetch_add(1, std::memory_order_relaxed);
      break;
    }
    std::this_thread::sleep_for(kFullRingWait);
  }
  impl_->rows_pushed.fetch_add(1, std::memory_order_relaxed);
}

void RunRecorder::push_waiting(const Event& event) noexcept {
  if (!impl_->events_file) {
    (void)push(event);
    return;
  }
  while (!impl_->events.push(event)) {
    if (impl_->stopping.load(std::memory_order_acquire)) {
      impl_->events_dropped.fetch_add(1, std::memory_order_relaxed);
      break;
    }
    std::this_thread::sleep_for(kFullRingWait);
  }
  impl_->events_pushed.fetch_add(1, std::memory_order_relaxed);
}

RecorderStats RunRecorder::finish() {
  if (!impl_->finished) {
    impl_->stopping.store(true, std::memory_order_release);
    if (impl_->writer.joinable()) impl_->writer.join();
    if (impl_->csv && impl_->csv->sync()) impl_->write_errors.fetch_add(1, std::memory_order_relaxed);
    if (impl_->events_file && impl_->events_file->sync()) impl_->write_errors.fetch_add(1, std::memory_order_relaxed);
    impl_->finished = true;
  }
  return stats();
}

RecorderStats RunRecorder::stats() const noexcept {
  RecorderStats s;
  s.rows_pushed = impl_->rows_pushed.load(std::memory_order_relaxed);
  s.rows_dropped = impl_->rows_dropped.load(std::memory_order_relaxed);
  s.rows_written = impl_->rows_written.load(std::memory_order_relaxed);
  s.events_pushed = impl_->events_pushed.load(std::memory_order_relaxed);
  s.events_dropped = impl_->events_dropped.load(std::memory_order_relaxed);
  s.events_written = impl_->events_written.load(std::memory_order_relaxed);
  s.write_errors = impl_->write_errors.load(std::memory_order_relaxed);
  return s;
}

const CsvSchema& RunRecorder::schema() const noexcept { return impl_->schema; }

}  // namespace handrig::rig_record
