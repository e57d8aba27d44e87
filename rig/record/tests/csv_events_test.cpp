#include "handrig/rig_record/csv.hpp"
#include "handrig/rig_record/events.hpp"
#include "handrig/rig_record/manipulation_signals.hpp"
#include "handrig/rig_record/plant_truth.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <array>
#include <cmath>
#include <string>

namespace handrig::rig_record {
namespace {

std::string format(const CsvSchema& schema, const Row& row) {
  std::array<char, kMaxRowChars> out{};
  const std::size_t n = format_row(schema, row, out);
  return std::string(out.data(), n);
}

TEST(CsvRow, Format_NumbersLabelsNaN_ShortestExactText) {
  const CsvSchema schema({{"time_s", {}, ""}, {"status", {"optimal", "infeasible"}, ""}, {"x_n", {}, ""}});
  Row row;
  row.values[0] = 0.1;
  row.values[1] = 1;
  row.values[2] = std::nan("");
  EXPECT_EQ(format(schema, row), "0.1,infeasible,nan\n");
  row.values[1] = 7;  // outside the labels: the number
  row.values[2] = -2.5e-300;
  EXPECT_EQ(format(schema, row), "0.1,7,-2.5e-300\n");
  EXPECT_EQ(schema.header_line(), "time_s,status,x_n\n");
}

TEST(CsvSchema, BadColumns_ThrowNamingThem) {
  EXPECT_THROW(CsvSchema({}), std::invalid_argument);
  try {
    CsvSchema({{"a", {}, ""}, {"a", {}, ""}});
    FAIL();
  } catch (const std::invalid_argument& error) {
    EXPECT_NE(std::string(error.what()).find("'a' appears twice"), std::string::npos);
  }
  EXPECT_THROW(CsvSchema({{"a,b", {}, ""}}), std::invalid_argument);
}

TEST(ManipulationSchema, Columns_ThreeFingersSixJoints_106InDocumentedOrder) {
  const CsvSchema& schema = manipulation_schema();
  // time, cycle, sync; per finger 3 + 3 forces, 4 + 4 contact coordinates, 2 angles, 6 + 6
  // joints; object desired and estimate 3 + 4 each; solve time, iterations, status, compute
  // time, miss.
  EXPECT_EQ(schema.size(), 3U + 3U * (6U + 8U + 2U + 12U) + 14U + 5U);
  EXPECT_EQ(schema.columns().front().name, "time_s");
  EXPECT_EQ(schema.columns().back().name, "deadline_missed");
  EXPECT_EQ(schema.index_of("sync"), 2U);
  EXPECT_EQ(schema.index_of("finger1_force_desired_x_n"), 3U);
  EXPECT_EQ(schema.index_of("finger2_force_desired_x_n"), 3U + 28U);
  EXPECT_EQ(schema.index_of("object_desired_x_m"), 3U + 84U);
  EXPECT_EQ(schema.index_of("object_estimate_x_m"), 3U + 91U);
}

TEST(PlantTruthSchema, Columns_81InDocumentedOrder) {
  const CsvSchema& schema = plant_truth_schema();
  // time, sync; object pose 7 and twist 6; per finger contact flag 1, point 3, forces 3 + 3,
  // depth 1, slip 1, coordinates 2 + 2, joints 6.
  EXPECT_EQ(schema.size(), 2U + 13U + 3U * 22U);
  EXPECT_EQ(schema.index_of("finger1_in_contact"), 15U);
  EXPECT_EQ(schema.index_of("finger2_in_contact"), 15U + 22U);
  EXPECT_EQ(schema.index_of("finger1_slip_m_s"), 15U + 11U);
  EXPECT_EQ(schema.columns().back().name, "finger3_q6_rad");
}

TEST(ManipulationSchema, Pack_FieldsLandInTheirNamedColumns) {
  ManipulationSample s;
  s.time_s = 1.5;
  s.cycle = 1500;
  s.fingers[1].force_measured_n = {0.1, 0.2, 5.5};
  s.fingers[2].finger_contact_rad = {0.3, -0.4};
  s.fingers[0].joint_position_rad[5] = 1.25;
  s.object_estimate.position_m = {0.01, 0.02, 0.1};
  s.sync = 1501;
  s.object_desired.orientation_wxyz = {1, 0, 0, 0};
  s.gfo_status = gfo::SolveStatus::infeasible;
  s.gfo_iterations = 4;
  s.deadline_missed = true;
  Row row;
  pack(s, row);
  const CsvSchema& schema = manipulation_schema();
  auto at = [&](const char* name) { return row.values[schema.index_of(name)]; };
  EXPECT_EQ(at("time_s"), 1.5);
  EXPECT_EQ(at("cycle"), 1500.0);
  EXPECT_EQ(at("finger2_force_z_n"), 5.5);
  EXPECT_EQ(at("finger3_finger_v_rad"), -0.4);
  EXPECT_EQ(at("finger1_q6_rad"), 1.25);
  EXPECT_EQ(at("object_estimate_z_m"), 0.1);
  EXPECT_EQ(at("sync"), 1501.0);
  EXPECT_EQ(at("object_desired_qw"), 1.0);
  EXPECT_EQ(at("gfo_iterations"), 4.0);
  EXPECT_EQ(at("deadline_missed"), 1.0);
  EXPECT_TRUE(std::isnan(at("finger1_force_z_n")));
  const std::string line = format(schema, row);
  EXPECT_NE(line.find(",infeasible,"), std::string::npos) << line;
}

TEST(EventLine, Format_QuotesAndControlCharacters_ValidJson) {
  const Event event = make_event(0.25, EventKind::emcy, "finger2", "say \"hi\"\n\\ ok", 0x8130, 12);
  std::array<char, kMaxEventChars> out{};
  const std::size_t n = format_event(event, out);
  ASSERT_GT(n, 0U);
  const std::string line(out.data(), n);
  EXPECT_EQ(line.back(), '\n');
  const nlohmann::json parsed = nlohmann::json::parse(line);
  EXPECT_EQ(parsed["t_s"], 0.25);
  EXPECT_EQ(parsed["kind"], "emcy");
  EXPECT_EQ(parsed["source"], "finger2");
  EXPECT_EQ(parsed["node"], 12);
  EXPECT_EQ(parsed["code"], 0x8130);
  EXPECT_EQ(parsed["text"], "say \"hi\"\n\\ ok");
}

TEST(EventLine, MakeEvent_LongText_Truncated) {
  const Event event = make_event(0, EventKind::info, std::string(100, 's'), std::string(500, 't'));
  std::array<char, kMaxEventChars> out{};
  const nlohmann::json parsed = nlohmann::json::parse(std::string(out.data(), format_event(event, out)));
  EXPECT_EQ(parsed["source"].get<std::string>().size(), 23U);
  EXPECT_EQ(parsed["text"].get<std::string>().size(), 103U);
  EXPECT_FALSE(parsed.contains("node"));
}

}  // namespace
}  // namespace handrig::rig_record
