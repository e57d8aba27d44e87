// "The 1 kHz cycle does not allocate": pack(), RunRecorder::push() (rows and events, ring full or
// not), make_event() and ManipulationSummary::add() (with and without the plant's truth) counted at
// malloc on the pushing thread.
#include "handrig/rig_record/manipulation_signals.hpp"
#include "handrig/rig_record/run_recorder.hpp"
#include "handrig/rig_record/summary.hpp"
#include "test_util.hpp"

#include <gtest/gtest.h>

#include "handrig/testing/malloc_counter.hpp"

namespace handrig::rig_record {
namespace {

TEST(NoAllocation, CycleSide_PackPushEventSummary_AllocateNothing) {
  testing::ScratchDir dir;
  const RunDirectory run = RunDirectory::create(dir.path(), "alloc", "manipulation", std::chrono::system_clock::now());
  RunRecorder recorder(run, "signals.csv", manipulation_schema(), RecorderOptions{.row_capacity = 64});
  ManipulationSummary summary(5000);
  ManipulationSample sample;
  PlantTruthSample truth;
  Row row;
  (void)manipulation_schema();  // the schema's static is built at set-up
  handrig::testing::start_counting_allocations(handrig::testing::CountedThreads::this_thread);
  for (int k = 0; k < 5000; ++k) {  // 64 rows of ring: most cycles meet a full ring too
    sample.time_s = 0.001 * k;
    sample.cycle = static_cast<std::uint64_t>(k);
    sample.fingers[0].force_desired_n[2] = 5.0;
    sample.fingers[0].force_measured_n = {0.0, 0.0, 4.9};
    sample.gfo_solve_time_us = 2.0;
    pack(sample, row);
    (void)recorder.push(row);
    truth.sync = static_cast<std::uint64_t>(k);
    truth.fingers[0].force_contact_n = {0.0, 0.0, 5.1};
    summary.add(sample, k % 2 == 0 ? &truth : nullptr);
    if (k % 100 == 0)
      (void)recorder.push(make_event(sample.time_s, EventKind::fault, "finger1",
                                     "a long enough text to not fit any small-string buffer", 1, 3));
  }
  const long allocations{handrig::testing::stop_counting_allocations()};
  EXPECT_EQ(allocations, 0);
  const RecorderStats stats = recorder.finish();
  EXPECT_EQ(stats.rows_pushed, 5000U);
  EXPECT_EQ(stats.rows_written + stats.rows_dropped, 5000U);
}

}  // namespace
}  // namespace handrig::rig_record
