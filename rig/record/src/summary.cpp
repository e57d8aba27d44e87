#include "handrig/rig_record/summary.hpp"

#include "handrig/rig_record/table_reader.hpp"

#include <algorithm>
#include <map>
#include <cmath>
#include <limits>

namespace handrig::rig_record {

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

namespace {

double distance_mm(const std::array<double, 3>& a, const std::array<double, 3>& b) noexcept {
  double sum = 0.0;
  for (std::size_t k = 0; k < 3; ++k) sum += (a[k] - b[k]) * (a[k] - b[k]);
  return 1000.0 * std::sqrt(sum);
}

double distance(const std::array<double, 3>& a, const std::array<double, 3>& b) noexcept {
  return distance_mm(a, b) / 1000.0;
}

/// The rotation angle between two unit quaternions (w, x, y, z) [deg].
double angle_deg(const std::array<double, 4>& a, const std::array<double, 4>& b) noexcept {
  double dot = 0.0;
  for (std::size_t k = 0; k < 4; ++k) dot += a[k] * b[k];
  return 2.0 * std::acos(std::min(1.0, std::abs(dot))) * 180.0 / std::acos(-1.0);
}

}  // namespace

void ManipulationSummary::add(const ManipulationSample& s, const PlantTruthSample* truth) noexcept {
  ++cycles_;
  const bool settled = s.time_s >= force_settle_s_;
  if (settled) {
    // NaN (a force not measured) is skipped and counted.
    for (const FingerSignals& f : s.fingers) force_error_n_.add(distance(f.force_desired_n, f.force_measured_n));
  }
  estimated_tracking_error_mm_.add(distance_mm(s.object_desired.position_m, s.object_estimate.position_m));
  if (truth != nullptr) {
    ++cycles_with_truth_;
    position_error_mm_.add(distance_mm(s.object_desired.position_m, truth->object.position_m));
    orientation_error_deg_.add(angle_deg(s.object_desired.orientation_wxyz, truth->object.orientation_wxyz));
    estimate_error_mm_.add(distance_mm(s.object_estimate.position_m, truth->object.position_m));
    // Slip from the start: the grasp's first settling is slip too, and a ball that slips out
    // does so before any settling time.
    for (const FingerTruth& f : truth->fingers) {
      if (f.in_contact) slip_speed_m_s_.add(f.slip_speed_m_s);
    }
    if (settled) {
      for (std::size_t i = 0; i < s.fingers.size(); ++i) {
        contact_force_error_n_.add(distance(s.fingers[i].force_desired_n, truth->fingers[i].force_contact_n));
        ft_measurement_error_n_.add(distance(s.fingers[i].force_measured_n, truth->fingers[i].force_contact_n));
      }
    }
  }
  solve_time_us_.add(s.gfo_solve_time_us);
  iteration_sum_ += static_cast<std::uint64_t>(std::max(s.gfo_iterations, 0));
  iteration_max_ = std::max(iteration_max_, s.gfo_iterations);
  if (s.gfo_status == gfo::SolveStatus::infeasible) ++infeasible_cycles_;
  if (s.gfo_status != gfo::SolveStatus::optimal) ++failed_cycles_;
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
  auto max_rms = [](const MaxRms& m) {
    return json{{"max", number_or_null(m.max())},
                {"rms", number_or_null(m.rms())},
                {"samples", m.count()},
                {"not_measured", m.skipped()}};
  };
  out["object_tracking_error_estimated_mm"] = max_rms(estimated_tracking_error_mm_);
  out["object_position_error_mm"] = max_rms(position_error_mm_);
  out["object_orientation_error_deg"] = max_rms(orientation_error_deg_);
  out["object_estimate_error_mm"] = max_rms(estimate_error_mm_);
  out["contact_force_error_n"] = max_rms(contact_force_error_n_);
  out["contact_force_error_n"]["from_s"] = force_settle_s_;
  out["ft_measurement_error_n"] = max_rms(ft_measurement_error_n_);
  out["ft_measurement_error_n"]["from_s"] = force_settle_s_;
  out["slip_speed_m_s"] = max_rms(slip_speed_m_s_);
  out["truth"] = {{"cycles", cycles_with_truth_}, {"cycles_without", cycles_ - cycles_with_truth_}};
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

nlohmann::json joined_metrics(const std::filesystem::path& signals, const std::filesystem::path& plant,
                              const std::string& algorithm, double force_settle_s) {
  const TableRead controller = read_table(signals, manipulation_schema());
  const TableRead truth = read_table(plant, plant_truth_schema());
  // A row's truth is found by its sync. A map, not a vector indexed by sync: a damaged file's
  // sync of 1e15 must not size anything. A sync that is not a whole number is no key at all.
  constexpr std::uint64_t kNoSync = ~std::uint64_t{0};
  const std::size_t sync_column = plant_truth_schema().index_of("sync");
  std::map<std::uint64_t, PlantTruthSample> by_sync;
  std::uint64_t bad_syncs = 0;
  for (const Row& row : truth.rows) {
    if (row_count(row.values[sync_column], kNoSync) == kNoSync) {
      ++bad_syncs;
      continue;
    }
    PlantTruthSample t;
    unpack(row, t);
    by_sync[t.sync] = t;
  }
  const std::size_t signal_sync_column = manipulation_schema().index_of("sync");
  ManipulationSummary summary(controller.rows.size(), force_settle_s);
  ManipulationSample sample;
  for (const Row& row : controller.rows) {
    unpack(row, sample);
    const bool keyed = row_count(row.values[signal_sync_column], kNoSync) != kNoSync;
    const auto found = keyed ? by_sync.find(sample.sync) : by_sync.end();
    if (!keyed) ++bad_syncs;
    summary.add(sample, found != by_sync.end() ? &found->second : nullptr);
  }
  nlohmann::json out = summary.metrics_json(algorithm);
  nlohmann::json& t = out["truth"];
  t["source"] = plant.filename().string() + " (the emulator's plant), joined with " + signals.filename().string() +
                " by sync";
  t["plant_rows"] = truth.rows.size();
  t["signal_rows"] = controller.rows.size();
  std::string problems;
  if (bad_syncs != 0) problems = std::to_string(bad_syncs) + " row(s) whose sync is not a whole number >= 0";
  for (const TableRead* read : {&controller, &truth}) {
    if (!read->problem.empty()) problems += (problems.empty() ? "" : "; ") + read->problem;
    if (read->cut_last_line) problems += std::string(problems.empty() ? "" : "; ") + "a cut last line";
  }
  t["complete"] = problems.empty() && summary.cycles_with_truth() == summary.cycles() && summary.cycles() > 0;
  if (!problems.empty()) t["problem"] = problems;
  return out;
}

nlohmann::json bus_json(std::span<const BusCounters> interfaces) {
  nlohmann::json out = nlohmann::json::object();
  for (const BusCounters& b : interfaces) {
    out[b.interface_name] = {{"frames", b.frames}, {"errors", b.errors}, {"drops", b.drops}};
  }
  return out;
}

}  // namespace handrig::rig_record
