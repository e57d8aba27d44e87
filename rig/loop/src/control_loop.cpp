#include "handrig/rig_loop/control_loop.hpp"

#include "handrig/rig_loop/signals.hpp"

#include <array>
#include <limits>
#include <stdexcept>

namespace handrig::rig_loop {

namespace {

std::size_t summary_capacity(const ControlLoopConfig& config) {
  if (!(config.deadline_us >= 0.0)) throw std::invalid_argument{"ControlLoopConfig.deadline_us must be >= 0"};
  if (config.planned_cycles == 0) throw std::invalid_argument{"ControlLoopConfig.planned_cycles must be > 0"};
  return static_cast<std::size_t>(config.planned_cycles);
}

}  // namespace

ControlLoop::ControlLoop(const ControlLoopConfig& config, grasp_controller::HandInterface& hand,
                         grasp_controller::GraspController& controller, const LoopRecord& record, TruthSource* truth)
    : config_{config},
      hand_{hand},
      controller_{controller},
      record_sinks_{record},
      truth_{truth},
      end_{config.end},
      summary_{summary_capacity(config)} {
  set_record(record);
}

void ControlLoop::set_record(const LoopRecord& record) {
  if (cycles_ != 0) throw std::logic_error{"ControlLoop::set_record: the loop has run"};
  if (record.truth != nullptr && truth_ == nullptr)
    throw std::logic_error{"ControlLoop: a plant.csv recorder needs a TruthSource"};
  record_sinks_ = record;
}

template <typename Entry>
void ControlLoop::push(rig_record::RunRecorder* recorder, const Entry& entry) noexcept {
  if (recorder == nullptr) return;
  // The wait does not allocate; it is for simulated time only (LoopRecord::wait_when_full).
  if (record_sinks_.wait_when_full) {
    recorder->push_waiting(entry);
  } else {
    (void)recorder->push(entry);
  }
}

void ControlLoop::record_event(const rig_record::Event& event) noexcept { push(record_sinks_.signals, event); }

void ControlLoop::start(std::chrono::microseconds now) noexcept { hand_.start(now); }

const grasp_controller::CycleRecord& ControlLoop::record() const noexcept { return last_ != nullptr ? *last_ : idle_record_; }

bool ControlLoop::cycle(std::chrono::microseconds now) noexcept {
  if (end_.ended()) return false;
  ++cycles_;
  read_ = hand_.read(now, inputs_);
  if (read_.failure != nullptr) {
    record_ = nullptr;
    end_.stop(read_.failure);
    return false;
  }
  const rig_record::PlantTruthSample* truth{truth_ != nullptr ? truth_->truth(read_.sync) : nullptr};
  if (truth != nullptr) {
    truth_seen_ = true;
    last_object_position_m_ = {truth->object.position_m[0], truth->object.position_m[1], truth->object.position_m[2]};
    rig_record::pack(*truth, row_);
    push(record_sinks_.truth, row_);
  }

  const auto compute_start{std::chrono::steady_clock::now()};
  // The controller's first cycle needs the measured joints (its set-points start there): until
  // the hand has them it does not run and nothing is commanded.
  record_ = read_.ready ? &controller_.step(inputs_) : nullptr;
  hand_.write(now, record_);
  compute_us_ = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - compute_start).count();

  if (record_ != nullptr) {
    last_ = record_;
    sample_ = rig_record::ManipulationSample{};
    fill_sample(*record_, stepped_cycles_++, read_.sync, sample_);
    sample_.cycle_compute_us = compute_us_;
    sample_.deadline_missed = config_.deadline_us > 0.0 && compute_us_ > config_.deadline_us;
    summary_.add(sample_, truth);
    rig_record::pack(sample_, row_);
    push(record_sinks_.signals, row_);
    record_cycle(*record_);
    if (truth != nullptr && record_->decision.phase == grasp_controller::Phase::fault && !fault_recorded_) {
      object_z_at_fault_m_ = truth->object.position_m[2];
      fault_recorded_ = true;
    }
    if (end_.observe(record_->time_s, read_.sync, record_->decision)) return false;
  } else if (inputs_.time_s >= config_.end.max_duration_s) {
    // Cycles the controller did not step count toward the time limit too.
    end_.stop("run.max_duration_s reached");
    return false;
  }
  if (config_.max_cycles != 0 && cycles_ >= config_.max_cycles) {
    end_.stop("the cycle limit (--cycles) reached");
    return false;
  }
  return true;
}

void ControlLoop::record_cycle(const grasp_controller::CycleRecord& rec) noexcept {
  if (rec.decision.phase == phase_) return;
  std::array<char, 104> text{};
  format_phase_change(phase_, rec.decision.phase, text);
  push(record_sinks_.signals, rig_record::make_event(rec.time_s, rig_record::EventKind::state_change, "controller", text.data()));
  if (rec.decision.phase == grasp_controller::Phase::fault) {
    format_fault_event(rec.decision, text);
    push(record_sinks_.signals, rig_record::make_event(rec.time_s, rig_record::EventKind::fault, "controller", text.data()));
  }
  phase_ = rec.decision.phase;
}

EndTruth ControlLoop::end_truth() const noexcept {
  return EndTruth{.known = truth_seen_,
                  .object_position_m = last_object_position_m_,
                  .object_z_at_fault_m = fault_recorded_ ? object_z_at_fault_m_ : std::numeric_limits<double>::quiet_NaN()};
}

nlohmann::json ControlLoop::summary_json(const std::string& algorithm, const rig_record::RecorderStats& signals_stats) {
  nlohmann::json out = summary_.metrics_json(algorithm);
  out.update(end_summary(end_, last_, end_truth()));
  out["controller"].update(controller_counters_json(controller_));
  out["record"] = record_json(signals_stats);
  return out;
}

}  // namespace handrig::rig_loop
