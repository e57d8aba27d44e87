// plant.csv and signals.csv written by the recorder, read back, and joined by sync into the
// summary's measures against the truth (rig_record::joined_metrics), as the bus runner does after a
// run. Expected values are worked out by hand in the comments.
#include "handrig/rig_record/plant_truth.hpp"
#include "handrig/rig_record/run_recorder.hpp"
#include "handrig/rig_record/summary.hpp"
#include "handrig/rig_record/table_reader.hpp"
#include "test_util.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

namespace handrig::rig_record {
namespace {

ManipulationSample controller_cycle(std::uint64_t cycle, std::uint64_t sync) {
  ManipulationSample s;
  s.time_s = 1.0 + 0.001 * static_cast<double>(cycle);  // after the 0.5 s settling
  s.cycle = cycle;
  s.sync = sync;
  s.object_desired.position_m = {0, 0, 0.4};
  s.object_desired.orientation_wxyz = {1, 0, 0, 0};
  s.object_estimate.position_m = {0, 0, 0.4};
  s.object_estimate.orientation_wxyz = {1, 0, 0, 0};
  for (FingerSignals& f : s.fingers) {
    f.force_desired_n = {0, 0, 2};
    f.force_measured_n = {0, 0, 2};
  }
  s.gfo_solve_time_us = 3.0;
  return s;
}

PlantTruthSample plant_step(std::uint64_t sync, double z_m, double normal_n) {
  PlantTruthSample t;
  t.sync = sync;
  t.time_s = 0.001 * static_cast<double>(sync);
  t.object.position_m = {0, 0, z_m};
  t.object.orientation_wxyz = {1, 0, 0, 0};
  for (FingerTruth& f : t.fingers) {
    f.in_contact = true;
    f.force_contact_n = {0, 0, normal_n};
    f.object_contact_rad = {0.125, -1.5};  // exact in binary: read back equal
  }
  return t;
}

struct Files {
  testing::ScratchDir dir;
  std::filesystem::path signals{dir.path() / "signals.csv"};
  std::filesystem::path plant{dir.path() / "plant.csv"};
};

void write(const Files& files, const std::vector<ManipulationSample>& cycles, const std::vector<PlantTruthSample>& steps) {
  RunRecorder controller(files.signals, {}, manipulation_schema());
  RunRecorder truth(files.plant, {}, plant_truth_schema());
  Row row;
  for (const ManipulationSample& s : cycles) {
    pack(s, row);
    ASSERT_TRUE(controller.push(row));
  }
  for (const PlantTruthSample& t : steps) {
    pack(t, row);
    ASSERT_TRUE(truth.push(row));
  }
  controller.finish();
  truth.finish();
}

TEST(TruthJoin, JoinedBySync_TheMeasuresAgainstThePlantsRows) {
  const Files files;
  // The controller's cycles 0..2 read SYNCs 3..5; the plant wrote steps 1..5. Step 4 has the
  // object 2 mm low and 3.5 N of true normal force (desired 2 N: 1.5 N of error per finger);
  // steps 3 and 5 are exact. A sync off by one would pair the 2 mm with another cycle.
  write(files, {controller_cycle(0, 3), controller_cycle(1, 4), controller_cycle(2, 5)},
        {plant_step(1, 0.4, 9.0), plant_step(2, 0.4, 9.0), plant_step(3, 0.4, 2.0), plant_step(4, 0.398, 3.5),
         plant_step(5, 0.4, 2.0)});
  const nlohmann::json m = joined_metrics(files.signals, files.plant, "newton-recursive");
  EXPECT_EQ(m["cycles"], 3);
  EXPECT_NEAR(m["object_position_error_mm"]["max"].get<double>(), 2.0, 1e-9);
  EXPECT_NEAR(m["object_position_error_mm"]["rms"].get<double>(), std::sqrt(4.0 / 3.0), 1e-9);
  EXPECT_NEAR(m["object_estimate_error_mm"]["max"].get<double>(), 2.0, 1e-9);
  EXPECT_NEAR(m["contact_force_error_n"]["max"].get<double>(), 1.5, 1e-12);
  EXPECT_EQ(m["contact_force_error_n"]["samples"], 9);
  EXPECT_EQ(m["truth"]["cycles"], 3);
  EXPECT_EQ(m["truth"]["cycles_without"], 0);
  EXPECT_EQ(m["truth"]["plant_rows"], 5);
  EXPECT_TRUE(m["truth"]["complete"].get<bool>());
  EXPECT_FALSE(m["truth"].contains("problem"));
}

TEST(TruthJoin, PlantRowsRoundTripExactly) {
  const Files files;
  PlantTruthSample t = plant_step(7, 0.123456789012345, 1.0 / 3.0);
  t.fingers[2].in_contact = false;
  t.fingers[1].joint_position_rad[4] = -0.7071067811865476;
  write(files, {}, {t});
  const TableRead read = read_table(files.plant, plant_truth_schema());
  ASSERT_TRUE(read.problem.empty()) << read.problem;
  ASSERT_EQ(read.rows.size(), 1U);
  PlantTruthSample back;
  unpack(read.rows[0], back);
  EXPECT_EQ(back.sync, 7U);
  EXPECT_EQ(back.object.position_m[2], 0.123456789012345);
  EXPECT_EQ(back.fingers[0].force_contact_n[2], 1.0 / 3.0);
  EXPECT_FALSE(back.fingers[2].in_contact);
  EXPECT_EQ(back.fingers[1].joint_position_rad[4], -0.7071067811865476);
  EXPECT_TRUE(std::isnan(back.fingers[0].contact_point_w_m[0]));  // not set: nan, read back as nan
}

TEST(TruthJoin, MissingOrDamagedPlantRecord_SaidInTheSummaryNotFilledIn) {
  const Files files;
  write(files, {controller_cycle(0, 1), controller_cycle(1, 2)}, {plant_step(1, 0.4, 2.0)});
  // One step short: cycle 1 has no truth.
  nlohmann::json m = joined_metrics(files.signals, files.plant, "dual-newton");
  EXPECT_EQ(m["truth"]["cycles"], 1);
  EXPECT_EQ(m["truth"]["cycles_without"], 1);
  EXPECT_FALSE(m["truth"]["complete"].get<bool>());

  // No plant.csv at all: no measure against the truth, and the summary says why.
  std::filesystem::remove(files.plant);
  m = joined_metrics(files.signals, files.plant, "dual-newton");
  EXPECT_TRUE(m["object_position_error_mm"]["max"].is_null());
  EXPECT_EQ(m["truth"]["cycles_without"], 2);
  EXPECT_NE(m["truth"]["problem"].get<std::string>().find("plant.csv: missing"), std::string::npos);

  // A damaged line: the reading stops there, naming the line and the column.
  {
    std::ofstream out{files.plant};
    out << plant_truth_schema().header_line() << "1,1,zero\n";
  }
  const TableRead read = read_table(files.plant, plant_truth_schema());
  EXPECT_NE(read.problem.find("plant.csv line 2: column object_x_m is not a number: 'zero'"), std::string::npos)
      << read.problem;
  // A header of another schema.
  {
    std::ofstream out{files.plant};
    out << manipulation_schema().header_line();
  }
  EXPECT_NE(read_table(files.plant, plant_truth_schema()).problem.find("header"), std::string::npos);
}

// A damaged plant.csv cannot size or crash the join: a sync of 1e15 is only a key nothing joins,
// a NaN or negative one is counted as a problem, and the good rows still join.
TEST(TruthJoin, DamagedSyncs_CountedNeverSizeAnything) {
  const Files files;
  {
    RunRecorder controller(files.signals, {}, manipulation_schema());
    RunRecorder truth(files.plant, {}, plant_truth_schema());
    Row row;
    pack(controller_cycle(0, 1), row);
    ASSERT_TRUE(controller.push(row));
    row.values[manipulation_schema().index_of("sync")] = std::nan("");
    ASSERT_TRUE(controller.push(row));
    const std::size_t sync = plant_truth_schema().index_of("sync");
    for (const double damaged : {1e15, std::nan(""), -3.0, 2.5}) {
      pack(plant_step(1, 0.4, 2.0), row);
      row.values[sync] = damaged;
      ASSERT_TRUE(truth.push(row));
    }
    pack(plant_step(1, 0.397, 2.0), row);  // the good row: 3 mm low
    ASSERT_TRUE(truth.push(row));
  }
  const nlohmann::json m = joined_metrics(files.signals, files.plant, "newton-recursive");
  EXPECT_EQ(m["truth"]["cycles"], 1);
  EXPECT_EQ(m["truth"]["cycles_without"], 1);
  EXPECT_NEAR(m["object_position_error_mm"]["max"].get<double>(), 3.0, 1e-9);
  // Three plant rows (NaN, -3, 2.5) and one signals row (NaN) have no usable sync.
  EXPECT_NE(m["truth"]["problem"].get<std::string>().find("4 row(s) whose sync is not a whole number"), std::string::npos)
      << m["truth"];
  EXPECT_EQ(row_count(std::nan("")), 0U);
  EXPECT_EQ(row_count(-1.0, 7), 7U);
  EXPECT_EQ(row_count(1e300, 7), 7U);
  EXPECT_EQ(row_count(12.0), 12U);
}

}  // namespace
}  // namespace handrig::rig_record
