#include "handrig/rig_control/control_runner.hpp"

#include <poll.h>
#include <time.h>

#include <array>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <memory>
#include <stdexcept>
#include <system_error>

#include "handrig/can/socketcan_channel.hpp"
#include "handrig/bus_hand/bus_hand.hpp"
#include "handrig/rig_record/events.hpp"
#include "handrig/rig_record/manipulation_signals.hpp"
#include "handrig/rig_record/run_directory.hpp"
#include "handrig/rig_record/run_recorder.hpp"
#include "handrig/rig_record/summary.hpp"
#include "handrig/rig_control/control_config.hpp"
#include "handrig/rig_support/stop_signals.hpp"
#include "handrig/rig_loop/control_loop.hpp"
#include "handrig/rig_loop/run_end.hpp"

namespace handrig::rig_control {

using rig_support::StopSignals;
using rig_support::steady_now;
using rig_support::stop_signal_received;

namespace {

using namespace std::chrono_literals;

const char* device_name(std::size_t device) {
  static constexpr std::array<const char*, bus_hand::BusHand::kDevices> kNames{"joint0", "ft0", "tactile0", "joint1", "ft1",
                                                     "tactile1", "joint2", "ft2", "tactile2"};
  return kNames[device];
}

/// The bus's own events of a cycle: each device's state, each new EMCY (the controller's phase
/// changes are the loop's). Fixed-size records into the recorder's ring; nothing allocates.
class DeviceWatch {
 public:
  void check(const bus_hand::BusHand& hand, double t, rig_record::RunRecorder* recorder) noexcept {
    std::array<char, 104> text{};
    for (std::size_t d = 0; d < states_.size(); ++d) {
      const nodes::DeviceProxy& p = hand.device(d);
      const nodes::DeviceState s = p.state();
      if (s != states_[d]) {
        std::snprintf(text.data(), text.size(), "%s -> %s", nodes::to_string(states_[d]), nodes::to_string(s));
        push(recorder, rig_record::make_event(t, rig_record::EventKind::state_change, device_name(d), text.data(), 0,
                                          static_cast<std::int16_t>(p.node().value)));
        states_[d] = s;
      }
      const std::uint64_t emcy = p.counters().emergencies;
      if (emcy != emergencies_[d]) {
        const canopen::EmergencyMessage& m = p.last_emergency();
        std::snprintf(text.data(), text.size(), "EMCY 0x%04X register 0x%02X", m.error_code, m.error_register);
        push(recorder, rig_record::make_event(t, rig_record::EventKind::emcy, device_name(d), text.data(), m.error_code,
                                          static_cast<std::int16_t>(p.node().value)));
        emergencies_[d] = emcy;
      }
    }
  }

 private:
  static void push(rig_record::RunRecorder* recorder, const rig_record::Event& e) noexcept {
    if (recorder != nullptr) (void)recorder->push(e);
  }
  std::array<nodes::DeviceState, bus_hand::BusHand::kDevices> states_{};
  std::array<std::uint64_t, bus_hand::BusHand::kDevices> emergencies_{};
};

}  // namespace

int run_control(const ControlOptions& options) {
  ControlConfig config = load_control_config(options.config);
  if (!options.interfaces.empty()) config.interfaces = options.interfaces;
  const std::size_t wanted = config.hand.layout == bus_hand::BusLayout::one_bus ? 1 : 3;
  if (config.interfaces.size() != wanted) {
    throw std::invalid_argument{"the layout needs " + std::to_string(wanted) +
                                " interface(s) (bus.interfaces or --iface), got " +
                                std::to_string(config.interfaces.size())};
  }
  const bool lockstep = options.lockstep;

  // The interfaces first: a set-up error leaves no record behind.
  std::vector<std::unique_ptr<can::SocketCanChannel>> sockets;
  std::vector<can::Channel*> channels;
  for (const std::string& name : config.interfaces) {
    sockets.push_back(std::make_unique<can::SocketCanChannel>(
        name, can::SocketCanOptions{.fd = true, .receive_buffer_bytes = 1 << 20}));
    channels.push_back(sockets.back().get());
  }
  // The record: RunRecorder writes signals.csv and events.jsonl into one run directory.
  std::unique_ptr<rig_record::RunRecorder> recorder;
  const auto started_utc = std::chrono::system_clock::now();
  if (!options.summary.empty()) {
    rig_record::replace_file_atomically(options.summary,
                                    rig_record::incomplete_summary(config.experiment, "manipulation", started_utc).dump(2) + "\n");
  }
  if (!options.signals.empty()) {
    const std::filesystem::path dir = options.signals.has_parent_path() ? options.signals.parent_path() : ".";
    if (!options.events.empty() && std::filesystem::weakly_canonical(options.events) !=
                                       std::filesystem::weakly_canonical(dir / "events.jsonl")) {
      throw std::invalid_argument{"--events must be events.jsonl beside --signals (" + (dir / "events.jsonl").string() +
                                  "): rig/record's RunRecorder writes both"};
    }
    recorder = std::make_unique<rig_record::RunRecorder>(rig_record::RunDirectory::open(dir), options.signals.filename().string(),
                                                     rig_record::manipulation_schema());
  } else if (!options.events.empty()) {
    throw std::invalid_argument{"--events needs --signals (rig/record's RunRecorder writes both, side by side)"};
  }

  const std::chrono::microseconds period = config.hand.period;
  config.hand.receive_wait = lockstep ? std::chrono::nanoseconds{std::chrono::milliseconds{options.lockstep_wait_ms}}
                                      : std::chrono::nanoseconds{period} * 8 / 10;
  bus_hand::BusHand hand{config.hand, channels};
  grasp_controller::GraspController controller{config.controller};
  const StopSignals signals;
  const double period_s = static_cast<double>(period.count()) * 1e-6;
  const rig_loop::ControlLoopConfig loop_config{
      .end = rig_loop::EndRuleConfig{.period_s = period_s,
                                     .max_duration_s = config.max_duration_s,
                                     .run_on_after_fault_s = config.run_on_after_fault_s},
      // Lockstep: each cycle waits for its frames, no deadline; real time: the period.
      .deadline_us = lockstep ? 0.0 : static_cast<double>(period.count()),
      .planned_cycles = static_cast<std::uint64_t>(config.max_duration_s / period_s) + 1,
      .max_cycles = options.cycles};
  // The bus's ring never waits: a full ring drops and counts (the cycle keeps its time).
  rig_loop::ControlLoop loop{loop_config, hand, controller, rig_loop::LoopRecord{.signals = recorder.get()}};
  DeviceWatch watch{};

  std::string names;
  for (const std::string& n : config.interfaces) names += (names.empty() ? "" : ",") + n;
  std::fprintf(stderr, "rig control: %s on %s, %s, period %lld us\n", config.experiment.c_str(), names.c_str(),
               lockstep ? "lockstep" : "real time", static_cast<long long>(period.count()));

  // The devices' boot-up messages: asked for by NMT reset node (devices already running answer
  // with one), or sent by devices that start after us; up to 10 s of wall time.
  hand.reset_devices();
  const std::chrono::microseconds t0 = lockstep ? 0us : steady_now();
  auto clock_now = [&] { return lockstep ? 0us : steady_now() - t0; };
  {
    const auto give_up = std::chrono::steady_clock::now() + 10s;
    std::vector<pollfd> fds(sockets.size());
    bool all_seen = false;
    while (!all_seen && stop_signal_received() == 0 && std::chrono::steady_clock::now() < give_up) {
      for (std::size_t c = 0; c < sockets.size(); ++c) fds[c] = {.fd = sockets[c]->native_handle(), .events = POLLIN, .revents = 0};
      if (::poll(fds.data(), fds.size(), 100) < 0 && errno != EINTR) throw std::system_error{errno, std::generic_category(), "poll"};
      hand.poll(clock_now());
      all_seen = true;
      for (std::size_t d = 0; d < bus_hand::BusHand::kDevices; ++d)
        all_seen = all_seen && hand.device(d).state() != nodes::DeviceState::unconfigured;
    }
    if (!all_seen && stop_signal_received() == 0) std::fprintf(stderr, "rig control: not every device booted within 10 s; starting anyway\n");
  }
  // CiA 302's boot of each device by SDO, before NMT start: a device that is not the one the
  // configuration names ends the run here, with the node, what was expected and what was found.
  const std::size_t transfers = hand.configure_devices(clock_now());
  std::fprintf(stderr, "rig control: %zu devices checked and configured by SDO (%zu transfers)\n",
               bus_hand::BusHand::kDevices, transfers);
  if (recorder) {
    recorder->push(rig_record::make_event(0.0, rig_record::EventKind::info, "rig",
                                          "devices checked and configured by SDO"));
  }
  loop.start(clock_now());
  if (recorder) recorder->push(rig_record::make_event(0.0, rig_record::EventKind::info, "rig", "controller started"));

  timespec next{};
  clock_gettime(CLOCK_MONOTONIC, &next);
  std::uint64_t cycle = 0;
  while (stop_signal_received() == 0) {
    ++cycle;
    const std::chrono::microseconds now = lockstep ? period * static_cast<std::int64_t>(cycle) : steady_now() - t0;
    const bool more = loop.cycle(now);
    watch.check(hand, hand.time_s(now), recorder.get());
    if (!more) break;
    if (!lockstep) {
      // Real time: the next SYNC at an absolute time of the monotonic clock.
      next.tv_nsec += static_cast<long>(period.count()) * 1000L;
      while (next.tv_nsec >= 1'000'000'000L) {
        next.tv_nsec -= 1'000'000'000L;
        ++next.tv_sec;
      }
      while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, nullptr) == EINTR && stop_signal_received() == 0) {
      }
    }
  }
  hand.stop();  // NMT stop, then reset node, to every device
  const int signal_number = stop_signal_received();
  if (signal_number != 0) loop.stop("stopped by a signal");
  const double end_s = hand.time_s(lockstep ? period * static_cast<std::int64_t>(cycle) : steady_now() - t0);
  if (recorder) {
    recorder->push(rig_record::make_event(end_s, rig_record::EventKind::info, "rig",
                                      signal_number != 0 ? "controller stopped by a signal" : "controller finished"));
  }
  rig_record::RecorderStats stats{};
  if (recorder) stats = recorder->finish();

  const bus_hand::BusHandCounters& k = hand.counters();
  const grasp_controller::CycleRecord& last = loop.record();
  if (!options.summary.empty()) {
    nlohmann::json done = rig_record::incomplete_summary(config.experiment, "manipulation", started_utc);
    done["finished_utc"] = rig_record::utc_iso8601(std::chrono::system_clock::now());
    done["duration_s"] = end_s;
    // The loop's part, as every loop of the rig writes it; the truth is the emulator's (plant.csv).
    done.update(loop.summary_json(std::string{gfo::to_string(config.controller.solver.algorithm)}, stats));
    done["truth"]["source"] =
        "none: the controller sees no plant truth (rig run joins the emulator's plant.csv into the run's summary.json)";
    std::vector<rig_record::BusCounters> bus;
    for (const auto& s : sockets) {
      const can::ChannelCounters& c = s->counters();
      bus.push_back({std::string{s->name()}, c.frames_received, c.error_frames, c.receive_drops});
    }
    done["bus"] = rig_record::bus_json(bus);
    done["deadline_rule"] = lockstep ? "on the bus in lockstep: no deadline (each cycle waits for its frames, up to "
                                       "--lockstep-wait-ms, then goes on without them)"
                                     : "on the bus in real time: a cycle misses its deadline when its computation, "
                                       "receive to send, takes longer than the period (cycle_compute_us)";
    nlohmann::json& counters = done["controller"];
    counters["cycles"] = k.cycles;
    counters["incomplete_cycles"] = k.incomplete_cycles;
    counters["receive_errors"] = k.receive_errors;
    counters["held_setpoints"] = k.held_setpoints;
    counters["held_joint_readings"] = k.held_joint_readings;
    counters["held_force_readings"] = k.held_force_readings;
    counters["held_tactile_scans"] = k.held_tactile_scans;
    rig_record::replace_file_atomically(options.summary, done.dump(2) + "\n");
  }
  std::fprintf(stderr,
               "rig control: %llu cycles, phase %s (%s), force error max %.3f N, incomplete cycles %llu, "
               "held set-points %llu%s\n",
               static_cast<unsigned long long>(cycle), grasp_controller::to_string(last.decision.phase),
               grasp_controller::to_string(last.decision.cause), loop.summary().force_error_n().max(),
               static_cast<unsigned long long>(k.incomplete_cycles), static_cast<unsigned long long>(k.held_setpoints),
               signal_number != 0 ? ", stopped by a signal" : "");
  const rig_loop::RunOutcome outcome = loop.end_rule().outcome();
  if (outcome == rig_loop::RunOutcome::completed) return 0;
  if (outcome == rig_loop::RunOutcome::faulted || loop.last_record() == nullptr) return 1;
  return 3;
}

}  // namespace handrig::rig_control
