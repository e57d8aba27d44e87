#include "handrig/rig/control_runner.hpp"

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
#include "handrig/controller_node/controller_node.hpp"
#include "handrig/record/events.hpp"
#include "handrig/record/manipulation_signals.hpp"
#include "handrig/record/run_directory.hpp"
#include "handrig/record/run_recorder.hpp"
#include "handrig/record/summary.hpp"
#include "handrig/rig/control_config.hpp"
#include "handrig/rig/stop_signals.hpp"
#include "handrig/rig_loop/run_end.hpp"
#include "handrig/rig_loop/signals.hpp"

namespace handrig::rig {

namespace {

using namespace std::chrono_literals;

const char* device_name(std::size_t device) {
  static constexpr std::array<const char*, 9> kNames{"joint0", "ft0", "tactile0", "joint1", "ft1",
                                                     "tactile1", "joint2", "ft2", "tactile2"};
  return kNames[device];
}

const nodes::DeviceProxy& proxy_of(const controller_node::ControllerNode& node, std::size_t device) {
  const controller_node::FingerProxies& p = node.finger(device / 3);
  if (device % 3 == 0) return *p.joint;
  if (device % 3 == 1) return *p.force_torque;
  return *p.tactile;
}

/// The events of a cycle: the controller's phase, each device's state, each new EMCY. Fixed-size
/// records into the recorder's ring; nothing allocates.
class EventWatch {
 public:
  void check(const controller_node::ControllerNode& node, const control::CycleRecord& rec, bool stepped,
             double t, record::RunRecorder* recorder) noexcept {
    std::array<char, 104> text{};
    for (std::size_t d = 0; d < states_.size(); ++d) {
      const nodes::DeviceProxy& p = proxy_of(node, d);
      const nodes::DeviceState s = p.state();
      if (s != states_[d]) {
        std::snprintf(text.data(), text.size(), "%s -> %s", nodes::to_string(states_[d]), nodes::to_string(s));
        push(recorder, record::make_event(t, record::EventKind::StateChange, device_name(d), text.data(), 0,
                                          static_cast<std::int16_t>(p.node().value)));
        states_[d] = s;
      }
      const std::uint64_t emcy = p.counters().emergencies;
      if (emcy != emergencies_[d]) {
        const canopen::EmergencyMessage& m = p.last_emergency();
        std::snprintf(text.data(), text.size(), "EMCY 0x%04X register 0x%02X", m.error_code, m.error_register);
        push(recorder, record::make_event(t, record::EventKind::Emcy, device_name(d), text.data(), m.error_code,
                                          static_cast<std::int16_t>(p.node().value)));
        emergencies_[d] = emcy;
      }
    }
    if (!stepped) return;
    const control::Phase phase = rec.decision.phase;
    if (phase != phase_) {
      rig_loop::format_phase_change(phase_, phase, text);
      push(recorder, record::make_event(t, record::EventKind::StateChange, "controller", text.data()));
      if (phase == control::Phase::fault) {
        rig_loop::format_fault_event(rec.decision, text);
        push(recorder, record::make_event(t, record::EventKind::Fault, "controller", text.data()));
      }
      phase_ = phase;
    }
  }

 private:
  static void push(record::RunRecorder* recorder, const record::Event& e) noexcept {
    if (recorder != nullptr) (void)recorder->push(e);
  }
  std::array<nodes::DeviceState, 9> states_{};
  std::array<std::uint64_t, 9> emergencies_{};
  control::Phase phase_{control::Phase::bring_up};
};

}  // namespace

int run_control(const ControlOptions& options) {
  ControlConfig config = load_control_config(options.config);
  if (!options.interfaces.empty()) config.interfaces = options.interfaces;
  const std::size_t wanted = config.node.layout == controller_node::BusLayout::one_bus ? 1 : 3;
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
  std::unique_ptr<record::RunRecorder> recorder;
  const auto started_utc = std::chrono::system_clock::now();
  if (!options.summary.empty()) {
    record::replace_file_atomically(options.summary,
                                    record::incomplete_summary(config.experiment, "manipulation", started_utc).dump(2) + "\n");
  }
  if (!options.signals.empty()) {
    const std::filesystem::path dir = options.signals.has_parent_path() ? options.signals.parent_path() : ".";
    if (!options.events.empty() && std::filesystem::weakly_canonical(options.events) !=
                                       std::filesystem::weakly_canonical(dir / "events.jsonl")) {
      throw std::invalid_argument{"--events must be events.jsonl beside --signals (" + (dir / "events.jsonl").string() +
                                  "): rig/record's RunRecorder writes both"};
    }
    recorder = std::make_unique<record::RunRecorder>(record::RunDirectory::open(dir), options.signals.filename().string(),
                                                     record::manipulation_schema());
  } else if (!options.events.empty()) {
    throw std::invalid_argument{"--events needs --signals (rig/record's RunRecorder writes both, side by side)"};
  }

  controller_node::ControllerNode node{config.node, channels};
  const StopSignals signals;
  const std::chrono::microseconds period = config.node.period;
  const std::uint64_t planned_cycles =
      static_cast<std::uint64_t>(config.max_duration_s / (static_cast<double>(period.count()) * 1e-6)) + 1;
  record::ManipulationSummary summary{planned_cycles};
  record::ManipulationSample sample{};
  record::Row row{};
  EventWatch watch{};

  std::string names;
  for (const std::string& n : config.interfaces) names += (names.empty() ? "" : ",") + n;
  std::fprintf(stderr, "rig control: %s on %s, %s, period %lld us\n", config.experiment.c_str(), names.c_str(),
               lockstep ? "lockstep" : "real time", static_cast<long long>(period.count()));

  // The devices' boot-up messages: asked for by NMT reset node (devices already running answer
  // with one), or sent by devices that start after us; up to 10 s of wall time.
  node.reset_devices();
  const std::chrono::microseconds t0 = lockstep ? 0us : steady_now();
  auto clock_now = [&] { return lockstep ? 0us : steady_now() - t0; };
  {
    const auto give_up = std::chrono::steady_clock::now() + 10s;
    std::vector<pollfd> fds(sockets.size());
    bool all_seen = false;
    while (!all_seen && stop_signal_received() == 0 && std::chrono::steady_clock::now() < give_up) {
      for (std::size_t c = 0; c < sockets.size(); ++c) fds[c] = {.fd = sockets[c]->native_handle(), .events = POLLIN, .revents = 0};
      if (::poll(fds.data(), fds.size(), 100) < 0 && errno != EINTR) throw std::system_error{errno, std::generic_category(), "poll"};
      node.poll(clock_now());
      all_seen = true;
      for (std::size_t d = 0; d < 9; ++d) all_seen = all_seen && proxy_of(node, d).state() != nodes::DeviceState::unconfigured;
    }
    if (!all_seen && stop_signal_received() == 0) std::fprintf(stderr, "rig control: not every device booted within 10 s; starting anyway\n");
  }
  node.start(clock_now());
  if (recorder) recorder->push(record::make_event(0.0, record::EventKind::Info, "rig", "controller started"));

  const auto wait = lockstep ? std::chrono::nanoseconds{std::chrono::milliseconds{options.lockstep_wait_ms}}
                             : std::chrono::nanoseconds{period} * 8 / 10;
  timespec next{};
  clock_gettime(CLOCK_MONOTONIC, &next);
  std::uint64_t cycle = 0;
  std::uint64_t recorded = 0;
  // The end of the run: the rule every loop of the rig applies (rig_loop::EndRule).
  rig_loop::EndRule end{rig_loop::EndRuleConfig{.period_s = static_cast<double>(period.count()) * 1e-6,
                                                .max_duration_s = config.max_duration_s,
                                                .run_on_after_fault_s = config.run_on_after_fault_s}};
  while (stop_signal_received() == 0) {
    ++cycle;
    const std::chrono::microseconds now = lockstep ? period * static_cast<std::int64_t>(cycle) : steady_now() - t0;
    node.begin_cycle(now);
    (void)node.receive(now, wait);
    const auto compute_start = std::chrono::steady_clock::now();
    const control::CycleRecord& rec = node.compute(now);
    node.end_cycle(now);
    const double compute_us =
        std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - compute_start).count();
    const bool stepped = node.stepped();
    const double t = node.time_s(now);
    watch.check(node, rec, stepped, t, recorder.get());
    if (stepped) {
      sample = record::ManipulationSample{};
      // SYNC `cycle` brought this cycle's readings: the emulator's plant had stepped `cycle` times.
      rig_loop::fill_sample(rec, recorded++, cycle, sample);
      sample.cycle_compute_us = compute_us;
      sample.deadline_missed = !lockstep && compute_us > static_cast<double>(period.count());
      summary.add(sample, nullptr);  // the controller sees no truth; the bus runner joins plant.csv
      if (recorder) {
        record::pack(sample, row);
        (void)recorder->push(row);
      }
      if (end.observe(t, cycle, rec.decision)) break;
    }
    if (options.cycles != 0 && cycle >= options.cycles) {
      end.stop("the cycle limit (--cycles) reached");
      break;
    }
    if (t >= config.max_duration_s) {
      end.stop("run.max_duration_s reached");  // cycles the controller did not step count too
      break;
    }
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
  node.stop(true);  // NMT stop, then reset node, to every device
  const int signal_number = stop_signal_received();
  if (signal_number != 0) end.stop("stopped by a signal");
  if (recorder) {
    recorder->push(record::make_event(node.time_s(lockstep ? period * static_cast<std::int64_t>(cycle) : steady_now() - t0),
                                      record::EventKind::Info, "rig",
                                      signal_number != 0 ? "controller stopped by a signal" : "controller finished"));
  }
  record::RecorderStats stats{};
  if (recorder) stats = recorder->finish();

  const controller_node::ControllerNodeCounters& k = node.counters();
  const control::CycleRecord& last = node.record();
  if (!options.summary.empty()) {
    nlohmann::json done = record::incomplete_summary(config.experiment, "manipulation", started_utc);
    done["finished_utc"] = record::utc_iso8601(std::chrono::system_clock::now());
    done["duration_s"] = node.time_s(lockstep ? period * static_cast<std::int64_t>(cycle) : steady_now() - t0);
    done.update(summary.metrics_json(std::string{gfo::to_string(config.node.controller.solver.algorithm)}));
    done["truth"]["source"] =
        "none: the controller sees no plant truth (rig run joins the emulator's plant.csv into the run's summary.json)";
    std::vector<record::BusCounters> bus;
    for (const auto& s : sockets) {
      const can::ChannelCounters& c = s->counters();
      bus.push_back({std::string{s->name()}, c.frames_received, c.error_frames, c.receive_drops});
    }
    done["bus"] = record::bus_json(bus);
    done["deadline_rule"] = lockstep ? "on the bus in lockstep: no deadline (each cycle waits for its frames, up to "
                                       "--lockstep-wait-ms, then goes on without them)"
                                     : "on the bus in real time: a cycle misses its deadline when its computation, "
                                       "receive to send, takes longer than the period (cycle_compute_us)";
    // The end as every loop of the rig summarizes it; the truth is the emulator's (plant.csv).
    done.update(rig_loop::end_summary(end, node.stepped() ? &last : nullptr, rig_loop::EndTruth{}));
    nlohmann::json& counters = done["controller"];
    counters.update(rig_loop::controller_counters_json(node.controller()));
    counters["cycles"] = k.cycles;
    counters["incomplete_cycles"] = k.incomplete_cycles;
    counters["receive_errors"] = k.receive_errors;
    counters["held_setpoints"] = k.held_setpoints;
    done["record"] = rig_loop::record_json(stats);
    record::replace_file_atomically(options.summary, done.dump(2) + "\n");
  }
  std::fprintf(stderr,
               "rig control: %llu cycles, phase %s (%s), force error max %.3f N, incomplete cycles %llu, "
               "held set-points %llu%s\n",
               static_cast<unsigned long long>(cycle), control::to_string(last.decision.phase),
               control::to_string(last.decision.cause), summary.force_error_n().max(),
               static_cast<unsigned long long>(k.incomplete_cycles), static_cast<unsigned long long>(k.held_setpoints),
               signal_number != 0 ? ", stopped by a signal" : "");
  if (end.outcome() == rig_loop::RunOutcome::completed) return 0;
  if (end.outcome() == rig_loop::RunOutcome::faulted || !node.stepped()) return 1;
  return 3;
}

}  // namespace handrig::rig
