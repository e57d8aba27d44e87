#include "handrig/record/run_directory.hpp"
#include "test_util.hpp"

#include <gtest/gtest.h>

#include <thread>
#include <vector>

namespace handrig::record {
namespace {

using namespace std::chrono;
// 2026-12-12 10:49:43 UTC, written out by hand: 20799 days after 1970-01-01 plus 10 h 49 min 43 s.
const system_clock::time_point kStart =
    system_clock::time_point(seconds(20799LL * 86400 + 10 * 3600 + 49 * 60 + 43));

TEST(RunDirectory, UtcStamp_KnownTime_FormatsAsIso8601Basic) {
  EXPECT_EQ(utc_stamp(kStart), "20261212T104943Z");
  EXPECT_EQ(utc_iso8601(kStart + milliseconds(7)), "2026-12-12T10:49:43.007Z");
}

TEST(RunDirectory, Create_SecondRunSameSecond_GetsNewDirectoryAndFirstIsUntouched) {
  testing::ScratchDir dir;
  const RunDirectory first = RunDirectory::create(dir.path() / "runs", "paper-lift", kStart);
  EXPECT_EQ(first.path().filename(), "paper-lift-20261212T104943Z");
  write_new_file(first.file("summary.json"), "{\"status\": \"completed\"}\n");
  const RunDirectory second = RunDirectory::create(dir.path() / "runs", "paper-lift", kStart);
  EXPECT_EQ(second.path().filename(), "paper-lift-20261212T104943Z-2");
  const RunDirectory third = RunDirectory::create(dir.path() / "runs", "paper-lift", kStart);
  EXPECT_EQ(third.path().filename(), "paper-lift-20261212T104943Z-3");
  EXPECT_EQ(read_file(first.file("summary.json")), "{\"status\": \"completed\"}\n");
  EXPECT_TRUE(std::filesystem::is_empty(second.path()));
}

TEST(RunDirectory, Create_ManyAtOnce_EveryRunGetsItsOwnDirectory) {
  testing::ScratchDir dir;
  std::vector<std::filesystem::path> paths(8);
  std::vector<std::thread> threads;
  for (std::size_t i = 0; i < paths.size(); ++i) {
    threads.emplace_back([&, i] { paths[i] = RunDirectory::create(dir.path(), "x", kStart).path(); });
  }
  for (std::thread& t : threads) t.join();
  std::sort(paths.begin(), paths.end());
  EXPECT_EQ(std::unique(paths.begin(), paths.end()), paths.end());
}

TEST(RunDirectory, Create_OutIsAnExistingRun_RefusesNamingIt) {
  testing::ScratchDir dir;
  const RunDirectory run = RunDirectory::create(dir.path(), "paper-lift", kStart);
  write_new_file(run.file("summary.json"), "{}\n");
  try {
    RunDirectory::create(run.path(), "paper-lift", kStart);
    FAIL() << "no exception";
  } catch (const std::runtime_error& error) {
    EXPECT_NE(std::string(error.what()).find("existing run directory"), std::string::npos) << error.what();
  }
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(run.path()), {}), 1);
}

TEST(RunDirectory, Create_NameWithSlash_Refused) {
  testing::ScratchDir dir;
  EXPECT_THROW(RunDirectory::create(dir.path(), "../escape", kStart), std::runtime_error);
  EXPECT_THROW(RunDirectory::create(dir.path(), "", kStart), std::runtime_error);
}

TEST(RunDirectory, ReplaceAtomically_ExistingSummary_NewContentAndNoTemporaryLeft) {
  testing::ScratchDir dir;
  const std::filesystem::path summary = dir.path() / "summary.json";
  replace_file_atomically(summary, "{\"status\": \"incomplete\"}\n");
  replace_file_atomically(summary, "{\"status\": \"completed\"}\n");
  EXPECT_EQ(read_file(summary), "{\"status\": \"completed\"}\n");
  EXPECT_FALSE(std::filesystem::exists(dir.path() / "summary.json.tmp"));
}

TEST(RunDirectory, Open_DirectoryWithoutSummary_RefusesNamingIt) {
  testing::ScratchDir dir;
  EXPECT_THROW(RunDirectory::open(dir.path()), std::runtime_error);
  EXPECT_THROW(RunDirectory::open(dir.path() / "missing"), std::runtime_error);
}

}  // namespace
}  // namespace handrig::record
