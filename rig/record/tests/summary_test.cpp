// Expected values are worked out by hand in the comments, not by the code under test.
#include "handrig/rig_record/summary.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace handrig::rig_record {
namespace {

ManipulationSample sample(double t) {
  ManipulationSample s;
  s.time_s = t;
  for (FingerSignals& f : s.fingers) {
    f.force_desired_n = {0, 0, 0};
    f.force_measured_n = {0, 0, 0};
  }
  s.object_desired.position_m = {0, 0, 0};
  s.object_estimate.position_m = {0, 0, 0};
  return s;
}

TEST(ManipulationSummary, Metrics_SyntheticFourCycles_MatchHandComputedValues) {
  ManipulationSummary summary(16, 0.5);
  // t = 0 and 0.4: before the settling time, force errors of 100 N must not count.
  ManipulationSample a = sample(0.0);
  a.fingers[0].force_desired_n = {100, 0, 0};
  a.gfo_solve_time_us = 4;
  a.gfo_iterations = 2;
  ManipulationSample b = sample(0.4);
  b.fingers[1].force_desired_n = {0, 100, 0};
  b.object_desired.position_m = {0.001, 0, 0};  // 1 mm
  b.gfo_solve_time_us = 1;
  b.gfo_iterations = 3;
  b.gfo_status = gfo::SolveStatus::infeasible;
  // t = 0.5: finger errors |(3,4,0)| = 5, 0, |(0,0,2)| = 2; object |(0,3,4)| mm = 5 mm.
  ManipulationSample c = sample(0.5);
  c.fingers[0].force_desired_n = {3, 4, 0};
  c.fingers[1].force_desired_n = {1, 2, 2};
  c.fingers[1].force_measured_n = {1, 2, 2};
  c.fingers[2].force_desired_n = {0, 0, 10};
  c.fingers[2].force_measured_n = {0, 0, 8};
  c.object_desired.position_m = {0, 0.003, 0.004};
  c.gfo_solve_time_us = 3;
  c.gfo_iterations = 1;
  c.gfo_status = gfo::SolveStatus::max_iterations;
  c.deadline_missed = true;
  // t = 1.0: errors 1, |(2,3,6)| = 7, finger 3 not measured (NaN, skipped); object 2 mm.
  ManipulationSample d = sample(1.0);
  d.fingers[0].force_desired_n = {0, 0, 1};
  d.fingers[1].force_desired_n = {2, 3, 6};
  d.fingers[2].force_measured_n = {kNotMeasured, kNotMeasured, kNotMeasured};
  d.object_estimate.position_m = {0, 0, -0.002};
  d.gfo_solve_time_us = 2;
  d.gfo_iterations = 6;
  for (const ManipulationSample* s : {&a, &b, &c, &d}) summary.add(*s, nullptr);

  const nlohmann::json m = summary.metrics_json("newton-recursive");
  EXPECT_EQ(m["cycles"], 4);
  // Force errors counted: 5, 0, 2, 1, 7 -> max 7, rms sqrt(79 / 5).
  EXPECT_DOUBLE_EQ(m["force_tracking_error_n"]["max"].get<double>(), 7.0);
  EXPECT_NEAR(m["force_tracking_error_n"]["rms"].get<double>(), 3.9749213828703582, 1e-12);
  EXPECT_EQ(m["force_tracking_error_n"]["samples"], 5);
  EXPECT_EQ(m["force_tracking_error_n"]["not_measured"], 1);
  // Object errors against the estimate 0, 1, 5, 2 mm -> max 5, rms sqrt(30 / 4).
  EXPECT_NEAR(m["object_tracking_error_estimated_mm"]["max"].get<double>(), 5.0, 1e-12);
  EXPECT_NEAR(m["object_tracking_error_estimated_mm"]["rms"].get<double>(), 2.7386127875258306, 1e-12);
  // No truth given: the measures against it are empty (null), and say so.
  EXPECT_TRUE(m["object_position_error_mm"]["max"].is_null());
  EXPECT_EQ(m["object_position_error_mm"]["samples"], 0);
  EXPECT_TRUE(m["contact_force_error_n"]["max"].is_null());
  EXPECT_EQ(m["truth"]["cycles"], 0);
  EXPECT_EQ(m["truth"]["cycles_without"], 4);
  // Solve times {1, 2, 3, 4}: nearest rank p50 = 2nd smallest = 2, p99 = 4th = 4.
  EXPECT_DOUBLE_EQ(m["gfo"]["solve_time_us"]["p50"].get<double>(), 2.0);
  EXPECT_DOUBLE_EQ(m["gfo"]["solve_time_us"]["p99"].get<double>(), 4.0);
  EXPECT_DOUBLE_EQ(m["gfo"]["solve_time_us"]["max"].get<double>(), 4.0);
  // Iterations 2, 3, 1, 6 -> mean 3, max 6.
  EXPECT_DOUBLE_EQ(m["gfo"]["iterations"]["mean"].get<double>(), 3.0);
  EXPECT_EQ(m["gfo"]["iterations"]["max"], 6);
  EXPECT_EQ(m["gfo"]["infeasible_cycles"], 1);
  EXPECT_EQ(m["gfo"]["failed_cycles"], 2);
  EXPECT_EQ(m["deadline_misses"], 1);
  EXPECT_EQ(m["gfo"]["algorithm"], "newton-recursive");
}

PlantTruthSample truth_at(std::uint64_t sync) {
  PlantTruthSample t;
  t.sync = sync;
  t.object.position_m = {0, 0, 0};
  t.object.orientation_wxyz = {1, 0, 0, 0};
  return t;
}

TEST(ManipulationSummary, AgainstTheTruth_MatchHandComputedValues) {
  ManipulationSummary summary(4, 0.5);
  // Desired at the origin; the estimate 3 mm along x; the truth 4 mm along y, turned 90 deg
  // about z (q = (cos 45, 0, 0, sin 45)).
  ManipulationSample a = sample(1.0);
  a.object_desired.orientation_wxyz = {1, 0, 0, 0};
  a.object_estimate.position_m = {0.003, 0, 0};
  a.fingers[0].force_desired_n = {0, 0, 5};
  a.fingers[0].force_measured_n = {0, 0, 4};
  PlantTruthSample t = truth_at(7);
  t.object.position_m = {0, 0.004, 0};
  t.object.orientation_wxyz = {std::sqrt(0.5), 0, 0, std::sqrt(0.5)};
  t.fingers[0].force_contact_n = {0, 3, 1};  // desired - true = (0, -3, 4): 5 N; measured - true = (0, -3, 3)
  summary.add(a, &t);
  // A cycle before the settling time: object errors count, contact forces do not.
  ManipulationSample b = sample(0.1);
  b.object_desired.orientation_wxyz = {1, 0, 0, 0};
  b.fingers[1].force_desired_n = {100, 0, 0};
  PlantTruthSample u = truth_at(8);
  summary.add(b, &u);
  const nlohmann::json m = summary.metrics_json("dual-newton");
  EXPECT_NEAR(m["object_position_error_mm"]["max"].get<double>(), 4.0, 1e-12);  // |(0, 4, 0)| mm, then 0
  EXPECT_NEAR(m["object_orientation_error_deg"]["max"].get<double>(), 90.0, 1e-9);
  EXPECT_NEAR(m["object_estimate_error_mm"]["max"].get<double>(), 5.0, 1e-12);  // |(3, -4, 0)| mm
  EXPECT_NEAR(m["object_tracking_error_estimated_mm"]["max"].get<double>(), 3.0, 1e-12);
  EXPECT_NEAR(m["contact_force_error_n"]["max"].get<double>(), 5.0, 1e-12);
  EXPECT_EQ(m["contact_force_error_n"]["samples"], 3);  // three fingers at t = 1.0 only
  EXPECT_NEAR(m["ft_measurement_error_n"]["max"].get<double>(), std::sqrt(18.0), 1e-12);
  EXPECT_EQ(m["truth"]["cycles"], 2);
  EXPECT_EQ(m["truth"]["cycles_without"], 0);
}

TEST(ManipulationSummary, Metrics_NoCycles_NullsNotNaN) {
  ManipulationSummary summary(0);
  const nlohmann::json m = summary.metrics_json("dual-newton");
  EXPECT_TRUE(m["force_tracking_error_n"]["max"].is_null());
  EXPECT_TRUE(m["gfo"]["solve_time_us"]["p50"].is_null());
  EXPECT_NO_THROW((void)m.dump());
}

TEST(PercentileBuffer, OneToHundred_NearestRank) {
  PercentileBuffer buffer(100);
  for (int v = 100; v >= 1; --v) buffer.add(v);  // out of order on purpose
  EXPECT_DOUBLE_EQ(buffer.percentile(50), 50.0);
  EXPECT_DOUBLE_EQ(buffer.percentile(99), 99.0);
  EXPECT_DOUBLE_EQ(buffer.percentile(99.5), 100.0);
  EXPECT_DOUBLE_EQ(buffer.percentile(0), 1.0);
  EXPECT_DOUBLE_EQ(buffer.percentile(100), 100.0);
}

TEST(PercentileBuffer, BeyondCapacity_CountedKeptInMaxNotReallocated) {
  PercentileBuffer buffer(3);
  for (const double v : {5.0, 1.0, 3.0, 1000.0}) buffer.add(v);
  EXPECT_EQ(buffer.size(), 3U);
  EXPECT_EQ(buffer.overflow(), 1U);
  EXPECT_DOUBLE_EQ(buffer.max(), 1000.0);
  EXPECT_DOUBLE_EQ(buffer.percentile(100), 5.0);
}

TEST(MaxRms, ThreeFourTwelve_HandComputed) {
  MaxRms s;
  for (const double v : {3.0, 4.0, 12.0}) s.add(v);
  // rms = sqrt((9 + 16 + 144) / 3) = sqrt(169 / 3)
  EXPECT_NEAR(s.rms(), std::sqrt(169.0 / 3.0), 1e-15);
  EXPECT_DOUBLE_EQ(s.max(), 12.0);
}

}  // namespace
}  // namespace handrig::rig_record
