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

// Simulated time's way: a ring far smaller than the run, a writer that drains it often and
// fdatasyncs as it goes. push_waiting waits for room, so every row arrives, none is counted as
// dropped, and the file is the one the plain push into a ring holding the run writes.
TEST(RunRecorder, PushWaitingIntoASmallRingWithSyncs_LosesNothingAndWritesTheSameFile) {
  testing::ScratchDir dir;
  const RunDirectory run = RunDirectory::create(dir.path(), "t", "manipulation", std::chrono::system_clock::now());
  constexpr int kRows = 20000;
  {
    RunRecorder small(run.file("small.csv"), run.file("small.jsonl"), two_columns(),
                      RecorderOptions{.row_capacity = 16,
                                      .drain_period = std::chrono::milliseconds(1),
                                      .block_bytes = 4096,
                                      .sync_every_bytes = 64 * 1024});
    RunRecorder whole(run.file("whole.csv"), run.file("whole.jsonl"), two_columns(),
                      RecorderOptions{.row_capacity = kRows + 1});
    Row row;
    for (int i = 0; i < kRows; ++i) {
      row.values[0] = i;
      row.values[1] = 0.25 * i;
      small.push_waiting(row);
      ASSERT_TRUE(whole.push(row));
    }
    small.push_waiting(make_event(1.0, EventKind::info, "rig", "done"));
    ASSERT_TRUE(whole.push(make_event(1.0, EventKind::info, "rig", "done")));
    const RecorderStats stats = small.finish();
    EXPECT_EQ(stats.rows_pushed, static_cast<std::uint64_t>(kRows));
    EXPECT_EQ(stats.rows_dropped, 0U);
    EXPECT_EQ(stats.rows_written, static_cast<std::uint64_t>(kRows));
    EXPECT_EQ(stats.events_dropped, 0U);
    EXPECT_EQ(stats.events_written, 1U);
    EXPECT_EQ(stats.write_errors, 0U);
    (void)whole.finish();
  }
  EXPECT_EQ(read_file(run.file("small.csv")), read_file(run.file("whole.csv")));
  EXPECT_EQ(read_file(run.file("small.jsonl")), read_file(run.file("whole.jsonl")));
}

TEST(RunRecorder, BadOptions_Throw) {
  testing::ScratchDir dir;
  const RunDirectory run = RunDirectory::create(dir.path(), "t", "manipulation", std::chrono::system_clock::now());
  EXPECT_THROW(RunRecorder(run, "a.csv", two_columns(), RecorderOptions{.row_capacity = 0}),
               std::invalid_argument);
}

}  // namespace
}  // namespace handrig::rig_record
