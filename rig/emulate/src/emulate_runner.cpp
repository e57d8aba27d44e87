#include "handrig/rig_emulate/emulate_runner.hpp"

#include <fcntl.h>
#include <poll.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <memory>
#include <stdexcept>
#include <string_view>
#include <system_error>

#include "handrig/can/socketcan_channel.hpp"
#include "handrig/emulator/event_log.hpp"
#include "handrig/rig_emulate/emulate_config.hpp"
#include "handrig/rig_support/stop_signals.hpp"
#include "handrig/rig_record/plant_truth.hpp"
#include "handrig/rig_record/run_recorder.hpp"
#include "handrig/rig_loop/signals.hpp"

namespace handrig::rig_emulate {

using rig_support::StopSignals;
using rig_support::steady_now;
using rig_support::stop_signal_received;

namespace {

/// Run-time fault commands, one a line, from a descriptor read without blocking. The buffer is
/// sized at set-up; a line longer than it is dropped with a message.
class ControlInput {
 public:
  explicit ControlInput(const std::string& source) {
    if (source.empty()) return;
    if (source == "-") {
      fd_ = STDIN_FILENO;
    } else {
      // O_RDWR on a FIFO: we count as a writer ourselves, so the FIFO never reads as ended
      // between two writers; a plain file is read to its end once.
      fd_ = ::open(source.c_str(), O_RDWR | O_NONBLOCK | O_CLOEXEC);
      if (fd_ < 0) fd_ = ::open(source.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
      if (fd_ < 0) throw std::system_error{errno, std::generic_category(), "control input " + source};
      owned_ = true;
    }
  }
  ~ControlInput() {
    if (owned_ && fd_ >= 0) ::close(fd_);
  }
  ControlInput(const ControlInput&) = delete;
  ControlInput& operator=(const ControlInput&) = delete;

  [[nodiscard]] int fd() const noexcept { return fd_; }

  /// Reads what is there and runs each complete line.
  void read_and_apply(emulator::HandEmulator& emulator, std::chrono::microseconds now) {
    const ssize_t n = ::read(fd_, buffer_.data() + used_, buffer_.size() - used_);
    if (n == 0) {  // end of input: stop watching it
      if (owned_) ::close(fd_);
      fd_ = -1;
      return;
    }
    if (n < 0) return;  // EAGAIN, EINTR: nothing now
    used_ += static_cast<std::size_t>(n);
    std::size_t start = 0;
    for (std::size_t i = 0; i < used_; ++i) {
      if (buffer_[i] != '\n') continue;
      run_line(std::string_view{buffer_.data() + start, i - start}, emulator, now);
      start = i + 1;
    }
    if (start == 0 && used_ == buffer_.size()) {
      std::fprintf(stderr, "rig emulate: control: line longer than %zu bytes dropped\n", buffer_.size());
      used_ = 0;
      return;
    }
    std::memmove(buffer_.data(), buffer_.data() + start, used_ - start);
    used_ -= start;
  }

 private:
  static void run_line(std::string_view line, emulator::HandEmulator& emulator, std::chrono::microseconds now) {
    emulator::FaultCommand command{};
    const emulator::CommandParseResult result = emulator::parse_fault_command(line, command);
    if (!result.ok) {
      std::fprintf(stderr, "rig emulate: control: %s: '%.*s' in '%.*s'\n", result.error,
                   static_cast<int>(result.word.size()), result.word.data(), static_cast<int>(line.size()),
                   line.data());
      return;
    }
    if (!emulator.apply(command, now)) {
      std::fprintf(stderr, "rig emulate: control: refused: '%.*s'\n", static_cast<int>(line.size()), line.data());
    }
  }

  int fd_{-1};
  bool owned_{false};
  std::array<char, 4096> buffer_{};
  std::size_t used_{0};
};

void print_summary(const emulator::HandEmulator& emulator) {
  const emulator::EmulatorCounters c = emulator.counters();
  std::fprintf(stderr,
               "rig emulate: %llu cycles, %llu frames handled, faults started %llu ended %llu rejected %llu, "
               "plant errors %llu",
               static_cast<unsigned long long>(c.cycles), static_cast<unsigned long long>(c.frames_handled),
               static_cast<unsigned long long>(c.faults_started), static_cast<unsigned long long>(c.faults_ended),
               static_cast<unsigned long long>(c.faults_rejected), static_cast<unsigned long long>(c.plant_errors));
  if (emulator.config().time_mode == emulator::TimeMode::real_time) {
    std::fprintf(stderr, ", real-time steps %llu, overruns %llu (worst %lld us late)",
                 static_cast<unsigned long long>(c.real_time_steps), static_cast<unsigned long long>(c.overruns),
                 static_cast<long long>(c.worst_late_us));
  }
  std::fprintf(stderr, "\n");
  for (std::size_t ch = 0; ch < emulator.channel_count(); ++ch) {
    const emulator::FaultChannel& f = emulator.fault_channel(ch);
    const can::ChannelCounters& k = f.counters();
    std::fprintf(stderr, "rig emulate: %.*s: sent %llu received %llu given up %llu receive drops %llu\n",
                 static_cast<int>(f.name().size()), f.name().data(), static_cast<unsigned long long>(k.frames_sent),
                 static_cast<unsigned long long>(k.frames_received), static_cast<unsigned long long>(k.frames_given_up),
                 static_cast<unsigned long long>(k.receive_drops));
  }
}

}  // namespace

int run_emulate(const EmulateOptions& options) {
  EmulateConfig config = load_emulate_config(options.config, options.interfaces);
  if (options.time_mode) config.emulator.time_mode = *options.time_mode;
  if (config.interfaces.empty()) {
    throw std::invalid_argument{options.config.string() + ": no interface: give bus.interfaces or --iface"};
  }
  const bool lockstep = config.emulator.time_mode == emulator::TimeMode::lockstep;

  std::vector<std::unique_ptr<can::SocketCanChannel>> sockets;
  std::vector<can::Channel*> channels;
  for (const std::string& name : config.interfaces) {
    sockets.push_back(std::make_unique<can::SocketCanChannel>(
        name, can::SocketCanOptions{.fd = true, .receive_buffer_bytes = 1 << 20}));
    channels.push_back(sockets.back().get());
  }
  std::unique_ptr<emulator::JsonLinesEventLog> events;
  if (!options.events.empty()) events = std::make_unique<emulator::JsonLinesEventLog>(options.events);
  emulator::HandEmulator hand{config.emulator, channels, events.get()};
  // The truth is written by the recorder's own thread from a ring, as the controller's signals.
  std::unique_ptr<rig_record::RunRecorder> truth;
  if (!options.truth.empty())
    truth = std::make_unique<rig_record::RunRecorder>(options.truth, std::filesystem::path{}, rig_record::plant_truth_schema());
  const rig_loop::TruthCharts charts = rig_loop::TruthCharts::of(config.emulator.plant);
  rig_record::PlantTruthSample truth_sample;
  rig_record::Row truth_row;
  std::uint64_t truth_sync = 0;
  // Each SYNC that starts an emulator cycle steps the plant (lockstep) or takes its newest state
  // (real time): that state is what the SYNC's readings show, and the row plant.csv keeps for it.
  auto record_truth = [&] {
    if (!truth || hand.cycles() == truth_sync) return;
    truth_sync = hand.cycles();
    rig_loop::fill_plant_truth(hand.state(), charts, truth_sync, truth_sample);
    rig_record::pack(truth_sample, truth_row);
    (void)truth->push(truth_row);  // a full ring counts a drop (RecorderStats)
  };
  ControlInput control{options.control};
  const StopSignals signals;

  std::string names;
  for (const std::string& n : config.interfaces) names += (names.empty() ? "" : ",") + n;
  std::fprintf(stderr, "rig emulate: 9 devices on %s, %s, SYNC period %lld us%s\n", names.c_str(),
               lockstep ? "lockstep" : "real time", static_cast<long long>(hand.sync_period().count()),
               options.cycles != 0 ? (", stopping after " + std::to_string(options.cycles) + " SYNCs").c_str() : "");

  if (!lockstep) hand.start_real_time();
  const std::chrono::microseconds t0 = lockstep ? std::chrono::microseconds{0} : steady_now();
  auto now = [&] { return lockstep ? hand.sync_period() * static_cast<std::int64_t>(hand.cycles()) : steady_now() - t0; };
  hand.poll(now());  // the boot-up messages

  std::vector<pollfd> fds(sockets.size() + 1);
  bool done = false;
  while (!done && stop_signal_received() == 0) {
    for (std::size_t c = 0; c < sockets.size(); ++c) fds[c] = {.fd = sockets[c]->native_handle(), .events = POLLIN, .revents = 0};
    fds[sockets.size()] = {.fd = control.fd(), .events = POLLIN, .revents = 0};  // fd -1 is ignored
    // Lockstep has nothing to do between frames (its time moves with the SYNCs); real time polls
    // the heartbeats every millisecond.
    const int timeout_ms = lockstep ? 200 : 1;
    const int ready = ::poll(fds.data(), fds.size(), timeout_ms);
    if (ready < 0) {
      if (errno == EINTR) continue;
      throw std::system_error{errno, std::generic_category(), "poll"};
    }
    for (std::size_t c = 0; c < sockets.size(); ++c) {
      if ((fds[c].revents & POLLIN) == 0) continue;
      can::Received r{};
      while (!sockets[c]->receive(r, std::chrono::nanoseconds{0})) {
        if (r.kind != can::Received::Kind::frame || r.own_message) continue;
        const auto t = lockstep ? hand.lockstep_time(c, r.frame) : steady_now() - t0;
        hand.handle(c, r.frame, t);
        record_truth();
        if (options.cycles != 0 && hand.cycles() >= options.cycles) done = true;
      }
    }
    if ((fds[sockets.size()].revents & (POLLIN | POLLHUP)) != 0) control.read_and_apply(hand, now());
    if (!lockstep) hand.poll(now());
  }
  if (events) {
    events->on_event({.kind = emulator::EventKind::stopped,
                      .time_s = static_cast<double>(now().count()) * 1e-6,
                      .cycle = hand.cycles(),
                      .detail = stop_signal_received() != 0 ? "signal" : (done ? "cycles reached" : "")});
  }
  hand.stop_real_time();
  if (truth) {
    const rig_record::RecorderStats s = truth->finish();
    std::fprintf(stderr, "rig emulate: plant truth: %llu rows written, %llu dropped, %llu write errors\n",
                 static_cast<unsigned long long>(s.rows_written), static_cast<unsigned long long>(s.rows_dropped),
                 static_cast<unsigned long long>(s.write_errors));
  }
  if (stop_signal_received() != 0) std::fprintf(stderr, "rig emulate: stopped by signal %d\n", stop_signal_received());
  print_summary(hand);
  return 0;
}

}  // namespace handrig::rig_emulate
