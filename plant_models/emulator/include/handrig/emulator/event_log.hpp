#pragma once
// The emulator's events (fault start and end, run-time commands refused, real-time overruns,
// plant failures), each with its time, for a later recorder to read: one JSON object a line.
//
//   {"t_s":1.250000,"cycle":250,"event":"fault_start","device":"ft1","fault":"bias"}
//   {"t_s":1.350000,"cycle":350,"event":"fault_end","device":"ft1","fault":"bias"}
//   {"t_s":0.431000,"cycle":431,"event":"overrun","late_us":212}
//
// t_s is the emulator's time [s] when it happened (lockstep: the SYNC-derived time; real time:
// the monotonic clock the caller passes), cycle the emulator's SYNC count. Sinks are called in
// the emulator's loop: they must not block for long nor allocate.

#include <cstdint>
#include <filesystem>
#include <string_view>
#include <vector>

#include "handrig/emulator/faults.hpp"

namespace handrig::emulator {

enum class EventKind : std::uint8_t {
  fault_start,
  fault_end,
  fault_rejected,  ///< a fault that could not be scheduled (table full, bad parameter)
  overrun,         ///< real time: the plant finished a step after its next deadline
  plant_error,     ///< HandPlant::step failed; the joints report a fault
  started,         ///< the emulator's first cycle
  stopped,
};

[[nodiscard]] std::string_view to_string(EventKind kind) noexcept;

struct Event {
  EventKind kind{EventKind::started};
  double time_s{0.0};
  std::uint64_t cycle{0};
  bool has_fault{false};
  DeviceRef device{};
  FaultKind fault{FaultKind::silent};
  std::int64_t late_us{0};        ///< overrun: how far past the deadline the step ended
  const char* detail{nullptr};    ///< a static string, or null
};

class EventSink {
 public:
  EventSink() = default;
  EventSink(const EventSink&) = delete;
  EventSink& operator=(const EventSink&) = delete;
  virtual ~EventSink() = default;
  virtual void on_event(const Event& event) noexcept = 0;
};

/// Writes one JSON line per event to a file. Each line is formatted into a buffer owned here
/// and written whole with one write(), so a reader never sees half a line.
class JsonLinesEventLog final : public EventSink {
 public:
  /// Creates or truncates `path`; throws std::system_error naming it if it cannot.
  explicit JsonLinesEventLog(const std::filesystem::path& path);
  /// Writes to an open descriptor (not closed here), e.g. 2 for stderr.
  explicit JsonLinesEventLog(int fd);
  ~JsonLinesEventLog() override;
  void on_event(const Event& event) noexcept override;
  [[nodiscard]] std::uint64_t lines_written() const noexcept { return lines_; }
  [[nodiscard]] std::uint64_t write_errors() const noexcept { return errors_; }

 private:
  int fd_{-1};
  bool owned_{false};
  std::vector<char> line_{};
  std::uint64_t lines_{0};
  std::uint64_t errors_{0};
};

/// Formats an event as its JSON line (newline included) into `out`; returns the length, 0 if
/// it does not fit.
std::size_t format_event_line(const Event& event, char* out, std::size_t capacity) noexcept;

}  // namespace handrig::emulator
