#include "handrig/emulator/event_log.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <system_error>

namespace handrig::emulator {

std::string_view to_string(EventKind kind) noexcept {
  switch (kind) {
    case EventKind::fault_start: return "fault_start";
    case EventKind::fault_end: return "fault_end";
    case EventKind::fault_rejected: return "fault_rejected";
    case EventKind::overrun: return "overrun";
    case EventKind::plant_error: return "plant_error";
    case EventKind::started: return "started";
    case EventKind::stopped: return "stopped";
  }
  return "invalid";
}

std::size_t format_event_line(const Event& event, char* out, std::size_t capacity) noexcept {
  const std::string_view kind = to_string(event.kind);
  int n = std::snprintf(out, capacity, "{\"t_s\":%.6f,\"cycle\":%llu,\"event\":\"%.*s\"", event.time_s,
                        static_cast<unsigned long long>(event.cycle), static_cast<int>(kind.size()), kind.data());
  if (n < 0 || static_cast<std::size_t>(n) >= capacity) return 0;
  std::size_t used = static_cast<std::size_t>(n);
  auto append = [&](int written) {
    if (written < 0 || used + static_cast<std::size_t>(written) >= capacity) return false;
    used += static_cast<std::size_t>(written);
    return true;
  };
  if (event.has_fault) {
    const std::string_view device = device_name(event.device);
    const std::string_view fault = to_string(event.fault);
    if (!append(std::snprintf(out + used, capacity - used, ",\"device\":\"%.*s\",\"fault\":\"%.*s\"",
                              static_cast<int>(device.size()), device.data(), static_cast<int>(fault.size()),
                              fault.data()))) {
      return 0;
    }
  }
  if (event.kind == EventKind::overrun &&
      !append(std::snprintf(out + used, capacity - used, ",\"late_us\":%lld", static_cast<long long>(event.late_us)))) {
    return 0;
  }
  // Details are static strings of this project (no quotes or backslashes to escape).
  if (event.detail != nullptr &&
      !append(std::snprintf(out + used, capacity - used, ",\"detail\":\"%s\"", event.detail))) {
    return 0;
  }
  if (!append(std::snprintf(out + used, capacity - used, "}\n"))) return 0;
  return used;
}

JsonLinesEventLog::JsonLinesEventLog(const std::filesystem::path& path) : owned_{true}, line_(512) {
  fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd_ < 0) throw std::system_error{errno, std::generic_category(), "events log " + path.string()};
}

JsonLinesEventLog::JsonLinesEventLog(int fd) : fd_{fd}, line_(512) {}

JsonLinesEventLog::~JsonLinesEventLog() {
  if (owned_ && fd_ >= 0) ::close(fd_);
}

void JsonLinesEventLog::on_event(const Event& event) noexcept {
  const std::size_t n = format_event_line(event, line_.data(), line_.size());
  if (n == 0) {
    ++errors_;
    return;
  }
  // One write() of the whole line: O_APPEND-free files written by one process see it whole.
  const ssize_t written = ::write(fd_, line_.data(), n);
  if (written != static_cast<ssize_t>(n)) {
    ++errors_;
    return;
  }
  ++lines_;
}

}  // namespace handrig::emulator
