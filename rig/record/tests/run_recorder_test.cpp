#include "handrig/rig_record/run_recorder.hpp"
#include "test_util.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <sstream>

namespace handrig::rig_record {
namespace {

CsvSchema two_columns() { return CsvSchema({{"cycle", {}, ""}, {"value_n", {}, ""}}); }

std::vector<std::string> lines(const std::filesystem::path& path) {
  std::istringstream in(read_file(path));
  std::vector<std::string> out;
  for (std::string line; std::getline(in, line);) {
    while (!line.empty() && line.back() == ' ') line.pop_back();  // page padding
    out.push_back(line);
  }
  return out;
}

TEST(RunRecorder, PushRowsAndEvents_AllWrittenInOrderAfterFinish) {
  testing::ScratchDir dir;
  const RunDirectory run = RunDirectory::create(dir.path(), "t", "manipulation", std::chrono::system_clock::now());
  RunRecorder recorder(run, "signals.csv", two_columns(), RecorderOptions{.row_capacity = 20000});
  Row row;
  for (int i = 0; i < 10000; ++i) {
    row.values[0] = i;
    row.values[1] = 0.5 * i;
    ASSERT_TRUE(recorder.push(row));
  }
  ASSERT_TRUE(recorder.push(make_event(1.0, EventKind::state_change, "controller", "inactive -> active")));
  const RecorderStats stats = recorder.finish();
  EXPECT_EQ(stats.rows_written, 10000U);
  EXPECT_EQ(stats.rows_dropped, 0U);
  EXPECT_EQ(stats.events_written, 1U);
  EXPECT_EQ(stats.write_errors, 0U);
  const std::vector<std::string> csv = lines(run.file("signals.csv"));
  ASSERT_EQ(csv.size(), 10001U);
  EXPECT_EQ(csv[0], "cycle,value_n");
  EXPECT_EQ(csv[1], "0,0");
  EXPECT_EQ(csv[10000], "9999,4999.5");
  const std::vector<std::string> events = lines(run.file("events.jsonl"));
  ASSERT_EQ(events.size(), 1U);
  EXPECT_EQ(nlohmann::json::parse(events[0])["text"], "inactive -> active");
}

TEST(RunRecorder, RingFull_PushReturnsFalseCountsDropAndNeverBlocks) {
  testing::ScratchDir dir;
  const RunDirectory run = RunDirectory::create(dir.path(), "t", "manipulation", std::chrono::system_clock::now());
  // A writer that sleeps for a second between drains, and room for 8 rows.
  RunRecorder recorder(run, "signals.csv", two_columns(),
                       RecorderOptions{.row_capacity = 8, .drain_period = std::chrono::milliseconds(1000)});
  std::this_thread::sleep_for(std::chrono::milliseconds(50));  // the writer is asleep now
  Row row;
  int accepted = 0;
  const auto start = std::chrono::steady_clock::now();
  for (int i = 0; i < 100; ++i) accepted += recorder.push(row) ? 1 : 0;
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::milliseconds(100));
  EXPECT_EQ(accepted, 8);
  const RecorderStats stats = recorder.finish();
  EXPECT_EQ(stats.rows_pushed, 100U);
  EXPECT_EQ(stats.rows_dropped, 92U);
  EXPECT_EQ(stats.rows_written, 8U);
}

TEST(RunRecorder, BadOptions_Throw) {
  testing::ScratchDir dir;
  const RunDirectory run = RunDirectory::create(dir.path(), "t", "manipulation", std::chrono::system_clock::now());
  EXPECT_THROW(RunRecorder(run, "a.csv", two_columns(), RecorderOptions{.row_capacity = 0}),
               std::invalid_argument);
}

}  // namespace
}  // namespace handrig::rig_record
