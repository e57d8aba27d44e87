#pragma once
// summary.json's metrics, accumulated as the run goes: one add() per cycle, no allocation after
// construction, O(1) per cycle except the solve times, which go into a buffer sized at set-up
// for the run's cycles (their percentiles need them all; they are sorted once, at the end).

#include "handrig/rig_record/manipulation_signals.hpp"
#include "handrig/rig_record/plant_truth.hpp"

#include <nlohmann/json.hpp>

#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

namespace handrig::rig_record {

/// max and root mean square of a stream of non-negative values (NaN skipped and counted).
class MaxRms {
 public:
  void add(double value) noexcept;
  [[nodiscard]] std::uint64_t count() const noexcept { return count_; }
  [[nodiscard]] std::uint64_t skipped() const noexcept { return skipped_; }
  /// NaN when nothing was added.
  [[nodiscard]] double max() const noexcept;
  [[nodiscard]] double rms() const noexcept;

 private:
  std::uint64_t count_{0};
  std::uint64_t skipped_{0};
  double max_{0.0};
  double sum_squares_{0.0};
};

/// Values kept for percentiles, in a buffer allocated once. Past its capacity a value still
/// counts towards max() but not the percentiles (overflow() says how many).
class PercentileBuffer {
 public:
  explicit PercentileBuffer(std::size_t capacity);
  void add(double value) noexcept;
  [[nodiscard]] std::size_t size() const noexcept { return values_.size(); }
  [[nodiscard]] std::uint64_t overflow() const noexcept { return overflow_; }
  /// Nearest rank: the smallest kept value v with at least p% of the values <= v, i.e. the
  /// ceil(p/100 * n)-th smallest (1-based; p = 0 gives the smallest). NaN when empty. Sorts the
  /// buffer (call it after the loop).
  [[nodiscard]] double percentile(double p);
  [[nodiscard]] double max() const noexcept;

 private:
  std::vector<double> values_{};
  std::uint64_t overflow_{0};
  double max_{0.0};
  bool any_{false};
  bool sorted_{true};
};

/// At most this many solve times are kept for percentiles (32 MB; 70 min at 1 kHz); the rest count
/// towards the max and "beyond_buffer".
inline constexpr std::size_t kMaxPercentileSamples{std::size_t{1} << 22};

class ManipulationSummary {
 public:
  /// `expected_cycles`: the run's planned cycles (sizes the solve-time buffer, at most
  /// kMaxPercentileSamples).
  /// `force_settle_s`: force-tracking errors count from this time on [s] (issue 6: 0.5 s, the
  /// transient from the initial-point force to the optimum is not a tracking error).
  explicit ManipulationSummary(std::size_t expected_cycles, double force_settle_s = 0.5);

  /// One cycle, with the plant's truth for it (nullptr: none, as in the controller process on
  /// the bus, or a row missing from plant.csv). Allocates nothing.
  /// From the controller's record: the force-tracking error per finger ||x_i^d - x_i|| [N] (x_i
  /// from the F/T, after force_settle_s) and the object's tracking error as the controller sees
  /// it, ||p^d - p_estimate|| [mm]. Against the truth: ||p^d - p_true|| [mm], the angle from the
  /// desired to the true orientation [deg], the estimate's error ||p_estimate - p_true|| [mm],
  /// the contact-force error ||x_i^d - x_i,true|| [N] and the F/T's ||x_i - x_i,true|| [N] (both
  /// after force_settle_s), and the slip speed of each finger in contact [m/s] (from the start). And the solve time, iterations, infeasible cycles (status
  /// infeasible), failed cycles (any status but optimal) and deadline misses.
  void add(const ManipulationSample& sample, const PlantTruthSample* truth) noexcept;

  [[nodiscard]] std::uint64_t cycles() const noexcept { return cycles_; }
  [[nodiscard]] const MaxRms& force_error_n() const noexcept { return force_error_n_; }
  /// Against the truth (empty without it).
  [[nodiscard]] const MaxRms& position_error_mm() const noexcept { return position_error_mm_; }
  [[nodiscard]] const MaxRms& estimate_error_mm() const noexcept { return estimate_error_mm_; }
  [[nodiscard]] const MaxRms& contact_force_error_n() const noexcept { return contact_force_error_n_; }
  [[nodiscard]] std::uint64_t cycles_with_truth() const noexcept { return cycles_with_truth_; }

  /// The metrics part of summary.json: cycles, force_tracking_error_n, object_tracking_error_
  /// estimated_mm (the controller's view), and against the truth object_position_error_mm,
  /// object_orientation_error_deg, object_estimate_error_mm, contact_force_error_n,
  /// ft_measurement_error_n, slip_speed_m_s (the true slip of every finger in contact, from the
  /// start) (each {max, rms, samples, not_measured}; max and rms null without a
  /// truth), truth {cycles, cycles_without}, gfo {algorithm, solve_time_us {p50, p99, max},
  /// iterations {mean, max}, infeasible_cycles, failed_cycles}, deadline_misses.
  [[nodiscard]] nlohmann::json metrics_json(const std::string& algorithm);

 private:
  double force_settle_s_{0.5};
  std::uint64_t cycles_{0};
  std::uint64_t cycles_with_truth_{0};
  MaxRms force_error_n_{};
  MaxRms estimated_tracking_error_mm_{};
  MaxRms position_error_mm_{};
  MaxRms orientation_error_deg_{};
  MaxRms estimate_error_mm_{};
  MaxRms contact_force_error_n_{};
  MaxRms ft_measurement_error_n_{};
  MaxRms slip_speed_m_s_{};
  PercentileBuffer solve_time_us_;
  std::uint64_t iteration_sum_{0};
  int iteration_max_{0};
  std::uint64_t infeasible_cycles_{0};
  std::uint64_t failed_cycles_{0};
  std::uint64_t deadline_misses_{0};
};

/// The metrics of a run whose controller and plant ran apart (on the bus), from its files: every
/// row of `signals` (signals.csv) joined by `sync` with its row of `plant` (plant.csv, the
/// emulator's) and fed to a ManipulationSummary, so the summary has the same schema and the same
/// measures as an in-process run's. What could not be joined is said in "truth": rows read,
/// cycles_without (no plant row for their sync), and the problem that stopped a file's reading.
nlohmann::json joined_metrics(const std::filesystem::path& signals, const std::filesystem::path& plant,
                              const std::string& algorithm, double force_settle_s = 0.5);

/// Frames, error frames and drops of one interface, from the bus recorder and the channel.
struct BusCounters {
  std::string interface_name{};
  std::uint64_t frames{0};
  std::uint64_t errors{0};
  std::uint64_t drops{0};
};

/// {"vcan0": {"frames", "errors", "drops"}, ...}
nlohmann::json bus_json(std::span<const BusCounters> interfaces);

/// A double as JSON: null for NaN or infinity (JSON has neither).
nlohmann::json number_or_null(double value);

}  // namespace handrig::rig_record
