#include "handrig/record/summary.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace handrig::record {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
}

void MaxRms::add(double value) noexcept {
  if (std::isnan(value)) {
    ++skipped_;
    return;
  }
  max_ = count_ == 0 ? value : std::max(max_, value);
  sum_squares_ += value * value;
  ++count_;
}

double MaxRms::max() const noexcept { return count_ == 0 ? kNaN : max_; }

double MaxRms::rms() const noexcept {
  return count_ == 0 ? kNaN : std::sqrt(sum_squares_ / static_cast<double>(count_));
}

PercentileBuffer::PercentileBuffer(std::size_t capacity) { values_.reserve(capacity); }

void PercentileBuffer::add(double value) noexcept {
  if (std::isnan(value)) return;
  max_ = any_ ? std::max(max_, value) : value;
  any_ = true;
  if (values_.size() < values_.capacity()) {
    values_.push_back(value);  // within the reserved capacity: no allocation
    sorted_ = false;
  } else {
    ++overflow_;
  }
}

double PercentileBuffer::percentile(double p) {
  if (values_.empty()) return kNaN;
  if (!sorted_) {
    std::sort(values_.begin(), values_.end());
    sorted_ = true;
  }
  const double n = static_cast<double>(values_.size());
  const double rank = std::ceil(std::clamp(p, 0.0, 100.0) / 100.0 * n);
  const std::size_t index = rank < 1.0 ? 0 : static_cast<std::size_t>(rank) - 1;
  return values_[std::min(index, values_.size() - 1)];
}

double PercentileBuffer::max() const noexcept { return any_ ? max_ : kNaN; }

ManipulationSummary::ManipulationSummary(std::size_t expected_cycles, double force_settle_s)
    : force_settle_s_(force_settle_s), solve_time_us_(std::min(expected_cycles, kMaxPercentileSamples)) {}

void ManipulationSummary::add(const ManipulationSample& s) noexcept {
  ++cycles_;
  if (s.time_s >= force_settle_s_) {
    for (const FingerSignals& f : s.fingers) {
      double sum = 0.0;
      for (std::size_t k = 0; k < 3; ++k) {
        const double d = f.force_desired_n[k] - f.force_measured_n[k];
        sum += d * d;
      }
      force_error_n_.add(std::sqrt(sum));  // NaN (a force not measured) is skipped and counted
    }
  }
  double sum = 0.0;
  for (std::size_t k = 0; k < 3; ++k) {
    const double d = s.object_desired.position_m[k] - s.object_actual.position_m[k];
    sum += d * d;
  }
  position_error_mm_.add(1000.0 * std::sqrt(sum));
  solve_time_us_.add(s.gfo_solve_time_us);
  iteration_sum_ += static_cast<std::uint64_t>(std::max(s.gfo_iterations, 0));
  iteration_max_ = std::max(iteration_max_, s.gfo_iterations);
  if (s.gfo_status == gfo::SolveStatus::Infeasible) ++infeasible_cycles_;
  if (s.gfo_status != gfo::SolveStatus::Optimal) ++failed_cycles_;
  if (s.deadline_missed) ++deadline_misses_;
}

nlohmann::json number_or_null(double value) {
  if (!std::isfinite(value)) return nullptr;
  return value;
}

nlohmann::json ManipulationSummary::metrics_json(const std::string& algorithm) {
  using nlohmann::json;
  json out;
  out["cycles"] = cycles_;
  out["force_tracking_error_n"] = {{"max", number_or_null(force_error_n_.max())},
                                   {"rms", number_or_null(force_error_n_.rms())},
                                   {"samples", force_error_n_.count()},
                                   {"not_measured", force_error_n_.skipped()},
                                   {"from_s", force_settle_s_}};
  out["object_position_error_mm"] = {{"max", number_or_null(position_error_mm_.max())},
                                     {"rms", number_or_null(position_error_mm_.rms())},
                                     {"samples", position_error_mm_.count()},
                                     {"not_measured", position_error_mm_.skipped()}};
  out["gfo"] = {
      {"algorithm", algorithm},
      {"solve_time_us",
       {{"p50", number_or_null(solve_time_us_.percentile(50.0))},
        {"p99", number_or_null(solve_time_us_.percentile(99.0))},
        {"max", number_or_null(solve_time_us_.max())},
        {"beyond_buffer", solve_time_us_.overflow()}}},
      {"iterations",
       {{"mean", cycles_ == 0 ? json(nullptr)
                              : json(static_cast<double>(iteration_sum_) / static_cast<double>(cycles_))},
        {"max", iteration_max_}}},
      {"infeasible_cycles", infeasible_cycles_},
      {"failed_cycles", failed_cycles_}};
  out["deadline_misses"] = deadline_misses_;
  return out;
}

nlohmann::json bus_json(std::span<const BusCounters> interfaces) {
  nlohmann::json out = nlohmann::json::object();
  for (const BusCounters& b : interfaces) {
    out[b.interface_name] = {{"frames", b.frames}, {"errors", b.errors}, {"drops", b.drops}};
  }
  return out;
}

}  // namespace handrig::record
