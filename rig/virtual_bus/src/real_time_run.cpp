#include "handrig/rig_virtual_bus/real_time_run.hpp"

#include <pthread.h>
#include <sched.h>
#include <sys/prctl.h>
#include <sys/mman.h>
#include <time.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <thread>

#include "command_deliveries.hpp"

namespace handrig::rig_virtual_bus {

using namespace std::chrono_literals;

namespace {

timespec to_timespec(std::int64_t ns) {
  return timespec{.tv_sec = static_cast<time_t>(ns / 1'000'000'000), .tv_nsec = static_cast<long>(ns % 1'000'000'000)};
}

/// Sleeps to an absolute time of the steady clock (CLOCK_MONOTONIC), through signals.
void sleep_until(std::int64_t ns) noexcept {
  const timespec wake = to_timespec(ns);
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &wake, nullptr) == EINTR) {
  }
}

/// Real-time threads: the kernel's default timer slack (50 us for SCHED_OTHER) would make every
/// absolute-deadline sleep up to 50 us late; 1 ns asks for the timer as set. Then SCHED_FIFO at
/// `priority` if one is given; returns whether it was granted.
bool ask_fifo(int priority) noexcept {
  (void)prctl(PR_SET_TIMERSLACK, 1UL, 0UL, 0UL, 0UL);
  if (priority <= 0) return false;
  const sched_param param{.sched_priority = priority};
  return pthread_setschedparam(pthread_self(), SCHED_FIFO, &param) == 0;
}

void back_to_normal() noexcept {
  const sched_param param{.sched_priority = 0};
  (void)pthread_setschedparam(pthread_self(), SCHED_OTHER, &param);
}

}  // namespace

/// The bus hand as the loop drives it, with the clock's time of its read's end and the frames
/// its write sent noted for the cycle's timing.
class RealTimeRun::TimedHand final : public grasp_controller::HandInterface {
 public:
  TimedHand(bus_hand::BusHand& hand, RealTimeRun& run) : hand_{hand}, run_{run} {}
  void start(std::chrono::microseconds now) noexcept override { hand_.start(now); }
  grasp_controller::HandRead read(std::chrono::microseconds now, grasp_controller::ControllerInputs& inputs) noexcept override {
    const grasp_controller::HandRead r = hand_.read(now, inputs);
    if (run_.timings_.size() == run_.cycle_ + 1) run_.timings_.back().feedback_in_ns = can::RealTimeBuses::clock_ns();
    return r;
  }
  void write(std::chrono::microseconds now, const grasp_controller::CycleRecord* record) noexcept override {
    hand_.write(now, record);
    if (run_.command_targets_.size() != run_.cycle_ || run_.timings_.size() != run_.cycle_ + 1) return;
    std::array<std::uint64_t, 3> targets{};
    for (std::size_t c = 0; c < run_.controller_.size(); ++c) targets[c] = run_.controller_[c]->sent();
    run_.command_targets_.push_back(targets);
  }
  void stop() noexcept override { hand_.stop(); }

 private:
  bus_hand::BusHand& hand_;
  RealTimeRun& run_;
};

RealTimeRun::RealTimeRun(const RealTimeRunConfig& config)
    : config_{config},
      period_{config.sides.control.hand.period},
      charts_{rig_loop::TruthCharts::of(config.sides.emulator.plant)} {
  if (!config.sides.wire) {
    throw std::invalid_argument("RealTimeRun: real time on the in-process bus needs the wire's bit rates (bus.wire)");
  }
  if (period_.count() <= 0) throw std::invalid_argument("RealTimeRun: control.hand.period must be > 0");
  feedback_wait_ = config.feedback_wait.count() > 0 ? config.feedback_wait : std::chrono::nanoseconds{period_} * 8 / 10;
  if (feedback_wait_ >= period_) {
    throw std::invalid_argument("RealTimeRun: feedback_wait must be shorter than the period (the controller must "
                                "compute and send before the next SYNC)");
  }
  const std::size_t channels = config.sides.control.hand.layout == bus_hand::BusLayout::one_bus ? 1 : 3;
  buses_ = std::make_unique<can::RealTimeBuses>(channels, *config.sides.wire, config.sides.transmit_queue_capacity);
  std::vector<can::Channel*> ctl;
  std::vector<can::Channel*> emu;
  for (std::size_t c = 0; c < channels; ++c) {
    controller_.push_back(&buses_->open(c, "controller" + std::to_string(c)));
    emulator_side_.push_back(&buses_->open(c, "emulator" + std::to_string(c)));
    ctl.push_back(controller_.back());
    emu.push_back(emulator_side_.back());
  }
  emulator::EmulatorConfig emulator_config = config.sides.emulator;
  emulator_config.time_mode = emulator::TimeMode::real_time;
  emulator_ = std::make_unique<emulator::HandEmulator>(emulator_config, emu);
  bus_hand::BusHandConfig hand_config = config.sides.control.hand;
  hand_config.receive_wait = feedback_wait_;
  hand_ = std::make_unique<bus_hand::BusHand>(hand_config, ctl);
  timed_hand_ = std::make_unique<TimedHand>(*hand_, *this);
  controller_logic_ = std::make_unique<grasp_controller::GraspController>(config.sides.control.controller);
  const double period_s = static_cast<double>(period_.count()) * 1e-6;
  const auto planned = static_cast<std::uint64_t>(config.sides.control.max_duration_s / period_s) + 2;
  loop_ = std::make_unique<rig_loop::ControlLoop>(
      rig_loop::ControlLoopConfig{.end = {.period_s = period_s,
                                          .max_duration_s = config.sides.control.max_duration_s,
                                          .run_on_after_fault_s = config.sides.control.run_on_after_fault_s},
                                  .deadline_us = static_cast<double>(period_.count()),
                                  .planned_cycles = planned},
      *timed_hand_, *controller_logic_);
  timings_.reserve(planned);
  command_targets_.reserve(planned);
}

RealTimeRun::~RealTimeRun() {
  serving_.store(false);
  emulator_->stop_real_time();
}

std::chrono::microseconds RealTimeRun::loop_time(std::int64_t clock_ns) const noexcept {
  return std::chrono::microseconds{(clock_ns - start_ns_) / 1000};
}

void RealTimeRun::serve_emulator(rig_record::RunRecorder* truth) noexcept {
  rig_record::PlantTruthSample sample;
  rig_record::Row row;
  std::uint64_t recorded_sync = 0;
  emulator_->poll(loop_time(can::RealTimeBuses::clock_ns()));  // the boot-up messages
  while (serving_.load(std::memory_order_relaxed)) {
    for (std::size_t c = 0; c < emulator_side_.size(); ++c) {
      can::Received r{};
      while (!emulator_side_[c]->receive(r, 0ns)) {
        if (r.kind != can::Received::Kind::frame || r.own_message) continue;
        emulator_->handle(c, r.frame, loop_time(can::RealTimeBuses::clock_ns()));
        // The state a SYNC's readings show is plant.csv's row for it (as `rig emulate` writes it).
        if (truth != nullptr && emulator_->cycles() != recorded_sync) {
          recorded_sync = emulator_->cycles();
          rig_loop::fill_plant_truth(emulator_->state(), charts_, recorded_sync, sample);
          rig_record::pack(sample, row);
          (void)truth->push(row);  // a full ring counts a drop
        }
      }
    }
    emulator_->poll(loop_time(can::RealTimeBuses::clock_ns()));
    (void)buses_->wait_any(emulator_side_, can::RealTimeBuses::clock_ns() + 500'000);
  }
}

void RealTimeRun::resolve_delivered() noexcept {
  detail::resolve_command_deliveries<can::RealTimeChannel>(
      timings_, command_targets_, first_undelivered_,
      std::span<const can::RealTimeChannel* const>{controller_.data(), controller_.size()});
}

void RealTimeRun::run(rig_record::RunRecorder* truth, int (*stopped)()) {
  if (config_.lock_memory) {
    setup_.memory_locked = mlockall(MCL_CURRENT | MCL_FUTURE) == 0;
    if (!setup_.memory_locked) setup_.memory_lock_error = std::strerror(errno);
  }
  start_ns_ = can::RealTimeBuses::clock_ns();
  setup_.plant_fifo = emulator_->start_real_time(std::max(0, config_.fifo_priority - 1));
  serving_.store(true);
  std::atomic<int> bus_thread_fifo{-1};
  std::thread bus_thread{[this, truth, &bus_thread_fifo] {
    bus_thread_fifo.store(ask_fifo(std::max(0, config_.fifo_priority - 2)) ? 1 : 0);
    serve_emulator(truth);
  }};
  setup_.controller_fifo = ask_fifo(config_.fifo_priority);

  // The devices' boot-up messages, up to 2 s (they answer within microseconds here).
  const std::int64_t give_up = can::RealTimeBuses::clock_ns() + 2'000'000'000;
  const auto all_seen = [&] {
    for (std::size_t d = 0; d < bus_hand::BusHand::kDevices; ++d)
      if (hand_->device(d).state() == nodes::DeviceState::unconfigured) return false;
    return true;
  };
  while (!all_seen() && can::RealTimeBuses::clock_ns() < give_up) {
    (void)buses_->wait_any(controller_, can::RealTimeBuses::clock_ns() + 10'000'000);
    hand_->poll(loop_time(can::RealTimeBuses::clock_ns()));
  }
  // The devices' boot-up by SDO (identity checked, heartbeats and scan period written). A
  // refused device ends the run before its first SYNC, with the threads stopped first.
  try {
    hand_->configure_devices(loop_time(can::RealTimeBuses::clock_ns()));
  } catch (...) {
    serving_.store(false);
    bus_thread.join();
    emulator_->stop_real_time();
    if (setup_.controller_fifo) back_to_normal();
    if (setup_.memory_locked) munlockall();
    throw;
  }
  std::int64_t deadline = can::RealTimeBuses::clock_ns();
  loop_->start(loop_time(deadline));
  const std::int64_t period_ns = period_.count() * 1000;
  for (;;) {
    sleep_until(deadline);
    const std::int64_t woke = can::RealTimeBuses::clock_ns();
    resolve_delivered();
    if (timings_.size() < timings_.capacity()) {
      timings_.push_back(CycleTiming{.cycle = cycle_, .sync_due_ns = deadline, .sync_sent_ns = woke});
    } else {
      ++timings_beyond_;
    }
    const bool more = loop_->cycle(loop_time(woke));
    if (timings_.size() == cycle_ + 1) {
      timings_.back().complete = readings_fresh(*hand_);
      timings_.back().stepped = loop_->stepped();
      timings_.back().compute_us = loop_->last_compute_us();
    }
    ++cycle_;
    if (!more) break;
    if (stopped != nullptr && stopped() != 0) {
      loop_->stop("stopped by a signal");
      break;
    }
    deadline += period_ns;
    // Far behind (a stall of the whole machine): start afresh rather than send a burst of SYNCs.
    if (can::RealTimeBuses::clock_ns() - deadline > 10 * period_ns) deadline = can::RealTimeBuses::clock_ns();
  }
  timed_hand_->stop();
  // What is on the wire arrives (the last cycle's commands, NMT stop): a few periods.
  sleep_until(can::RealTimeBuses::clock_ns() + 5 * period_ns);
  buses_->settle();
  resolve_delivered();
  end_ns_ = can::RealTimeBuses::clock_ns();
  serving_.store(false);
  bus_thread.join();
  setup_.bus_thread_fifo = bus_thread_fifo.load() == 1;
  emulator_->stop_real_time();
  if (setup_.controller_fifo) back_to_normal();
  if (setup_.memory_locked) munlockall();
}

}  // namespace handrig::rig_virtual_bus
