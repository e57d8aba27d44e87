#include "handrig/rig_record/run_directory.hpp"
#include "test_util.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <random>
#include <thread>
#include <vector>

namespace handrig::rig_record {
namespace {

using namespace std::chrono;
// 2026-12-12 10:49:43 UTC, written out by hand: 20799 days after 1970-01-01 plus 10 h 49 min 43 s.
const system_clock::time_point kStart =
    system_clock::time_point(seconds(20799LL * 86400 + 10 * 3600 + 49 * 60 + 43));

TEST(RunDirectory, UtcStamp_KnownTime_FormatsAsIso8601Basic) {
  EXPECT_EQ(utc_stamp(kStart), "20261212T104943Z");
  EXPECT_EQ(utc_iso8601(kStart + milliseconds(7)), "2026-12-12T10:49:43.007Z");
}

std::vector<std::string> names_in(const std::filesystem::path& dir) {
  std::vector<std::string> names;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) names.push_back(entry.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

TEST(RunDirectory, Create_SecondRunSameSecond_GetsNewDirectoryAndFirstIsUntouched) {
  testing::ScratchDir dir;
  const RunDirectory first = RunDirectory::create(dir.path() / "runs", "paper-lift", "manipulation", kStart);
  EXPECT_EQ(first.path().filename(), "paper-lift-20261212T104943Z");
  replace_file_atomically(first.file("summary.json"), "{\"status\": \"completed\"}\n");
  const RunDirectory second = RunDirectory::create(dir.path() / "runs", "paper-lift", "manipulation", kStart);
  EXPECT_EQ(second.path().filename(), "paper-lift-20261212T104943Z-2");
  const RunDirectory third = RunDirectory::create(dir.path() / "runs", "paper-lift", "manipulation", kStart);
  EXPECT_EQ(third.path().filename(), "paper-lift-20261212T104943Z-3");
  EXPECT_EQ(read_file(first.file("summary.json")), "{\"status\": \"completed\"}\n");
  EXPECT_EQ(names_in(second.path()), std::vector<std::string>{"summary.json"});
}

TEST(RunDirectory, Create_NewRun_AppearsUnderItsNameWithTheIncompleteSummaryOnly) {
  testing::ScratchDir dir;
  const RunDirectory run = RunDirectory::create(dir.path(), "paper-lift", "manipulation", kStart + milliseconds(7));
  // No staging directory is left beside it, and it holds the summary and nothing else.
  EXPECT_EQ(names_in(dir.path()), std::vector<std::string>{"paper-lift-20261212T104943Z"});
  EXPECT_EQ(names_in(run.path()), std::vector<std::string>{"summary.json"});
  const nlohmann::json summary = nlohmann::json::parse(read_file(run.file("summary.json")));
  EXPECT_EQ(summary, (nlohmann::json{{"experiment", "paper-lift"},
                                     {"kind", "manipulation"},
                                     {"status", "incomplete"},
                                     {"started_utc", "2026-12-12T10:49:43.007Z"}}));
  EXPECT_NO_THROW(RunDirectory::open(run.path()));
}

TEST(RunDirectory, Create_ParentFullOfStagedLeftovers_NamesAsIfTheyWereNotThere) {
  testing::ScratchDir dir;
  // What runs killed inside create() leave: hidden staging directories, empty or with their
  // summary, among them names that differ from a run's only by the staging prefix; and a run
  // directory of an older version killed before its summary (no summary.json).
  for (int i = 0; i < 40; ++i) {
    const std::filesystem::path staged = dir.path() / (".staging-paper-lift-20261212T104943Z-" + std::to_string(i));
    std::filesystem::create_directory(staged);
    if (i % 2 == 0) write_new_file(staged / "summary.json", "{\"status\": \"incomplete\"}\n");
  }
  std::filesystem::create_directory(dir.path() / ".staging-paper-lift-20261212T104943Z");
  std::filesystem::create_directory(dir.path() / "paper-lift-20261212T104943Z-2");
  const RunDirectory first = RunDirectory::create(dir.path(), "paper-lift", "manipulation", kStart);
  EXPECT_EQ(first.path().filename(), "paper-lift-20261212T104943Z");
  const RunDirectory next = RunDirectory::create(dir.path(), "paper-lift", "manipulation", kStart);
  EXPECT_EQ(next.path().filename(), "paper-lift-20261212T104943Z-3") << "-2 is taken, if by a broken run";
  EXPECT_TRUE(std::filesystem::is_empty(dir.path() / "paper-lift-20261212T104943Z-2"));
  const std::vector<std::string> names = names_in(dir.path());
  EXPECT_EQ(std::count_if(names.begin(), names.end(), [](const std::string& n) { return n.front() == '.'; }), 41) << "create() removed or added a staging directory";
}

TEST(RunDirectory, Create_ManyAtOnce_EveryRunGetsItsOwnDirectory) {
  testing::ScratchDir dir;
  std::vector<std::filesystem::path> paths(8);
  std::vector<std::thread> threads;
  for (std::size_t i = 0; i < paths.size(); ++i) {
    threads.emplace_back([&, i] { paths[i] = RunDirectory::create(dir.path(), "x", "optimizer", kStart).path(); });
  }
  for (std::thread& t : threads) t.join();
  std::sort(paths.begin(), paths.end());
  EXPECT_EQ(std::unique(paths.begin(), paths.end()), paths.end());
  EXPECT_EQ(names_in(dir.path()).size(), paths.size()) << "a staging directory was left behind";
}

// A reader looking while runs are being made never sees a run directory without its summary.
TEST(RunDirectory, Create_WatchedWhileRunsAreMade_EveryVisibleRunHasItsSummary) {
  testing::ScratchDir dir;
  std::atomic<bool> done{false};
  std::size_t looks = 0;
  std::vector<std::string> bare;
  std::thread watcher([&] {
    while (!done.load()) {
      ++looks;
      std::error_code error;
      for (const auto& entry : std::filesystem::directory_iterator(dir.path(), error)) {
        const std::string name = entry.path().filename().string();
        if (name.front() != '.' && !std::filesystem::exists(entry.path() / "summary.json")) bare.push_back(name);
      }
    }
  });
  for (int i = 0; i < 100; ++i) (void)RunDirectory::create(dir.path(), "paper-lift", "manipulation", kStart);
  done = true;
  watcher.join();
  EXPECT_TRUE(bare.empty()) << bare.size() << " run directories seen without a summary, first " << bare.front();
  EXPECT_GT(looks, 1U);
  EXPECT_EQ(names_in(dir.path()).size(), 100U);
}

// SIGKILL at random moments of create(), in a process that makes runs one after another: every
// directory under a run's name holds its summary; what a kill leaves is hidden. (The sleep picks
// the moment; it paces nothing.)
TEST(RunDirectory, Create_SigkillAtRandomMoments_NoRunDirectoryWithoutSummary) {
  testing::ScratchDir dir;
  // Moments spread over about three create()s, however long this disk takes for its fsyncs.
  const auto began = steady_clock::now();
  for (int i = 0; i < 5; ++i) (void)RunDirectory::create(dir.path() / "timing", "paper-lift", "manipulation", kStart);
  const auto one = duration_cast<microseconds>(steady_clock::now() - began).count() / 5;
  std::mt19937 random(2026);
  std::uniform_int_distribution<long> delay_us(0, 3 * one + 1);
  for (int trial = 0; trial < 20; ++trial) {
    // The child says when its first run is made, so that the kill falls among its later creates
    // however slow a fork is (AddressSanitizer's made every kill land before the first).
    int ready[2];
    ASSERT_EQ(::pipe(ready), 0);
    const pid_t child = ::fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
      ::close(ready[0]);
      (void)RunDirectory::create(dir.path(), "paper-lift", "manipulation", kStart + seconds(trial));
      const char made = 1;
      if (::write(ready[1], &made, 1) != 1) ::_exit(3);
      while (true) (void)RunDirectory::create(dir.path(), "paper-lift", "manipulation", kStart + seconds(trial));
    }
    ::close(ready[1]);
    char made = 0;
    ASSERT_EQ(::read(ready[0], &made, 1), 1);
    ::close(ready[0]);
    std::this_thread::sleep_for(microseconds(delay_us(random)));
    ASSERT_EQ(::kill(child, SIGKILL), 0);
    int status = 0;
    ASSERT_EQ(::waitpid(child, &status, 0), child);
  }
  std::filesystem::remove_all(dir.path() / "timing");
  std::size_t runs = 0;
  for (const std::string& name : names_in(dir.path())) {
    if (name.front() == '.') {
      EXPECT_EQ(name.rfind(".staging-paper-lift-", 0), 0U) << name;
      continue;
    }
    ++runs;
    const std::filesystem::path summary = dir.path() / name / "summary.json";
    ASSERT_TRUE(std::filesystem::exists(summary)) << name << " has no summary.json";
    EXPECT_EQ(nlohmann::json::parse(read_file(summary))["status"], "incomplete") << name;
  }
  EXPECT_GE(runs, 20U);  // each child's first run, at least
}

TEST(RunDirectory, Create_OutIsAnExistingRun_RefusesNamingIt) {
  testing::ScratchDir dir;
  const RunDirectory run = RunDirectory::create(dir.path(), "paper-lift", "manipulation", kStart);
  try {
    RunDirectory::create(run.path(), "paper-lift", "manipulation", kStart);
    FAIL() << "no exception";
  } catch (const std::runtime_error& error) {
    EXPECT_NE(std::string(error.what()).find("existing run directory"), std::string::npos) << error.what();
  }
  EXPECT_EQ(names_in(run.path()), std::vector<std::string>{"summary.json"}) << "nothing staged inside a run";
}

TEST(RunDirectory, Create_NameWithSlash_Refused) {
  testing::ScratchDir dir;
  EXPECT_THROW(RunDirectory::create(dir.path(), "../escape", "manipulation", kStart), std::runtime_error);
  EXPECT_THROW(RunDirectory::create(dir.path(), "", "manipulation", kStart), std::runtime_error);
  EXPECT_TRUE(std::filesystem::is_empty(dir.path()));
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
}  // namespace handrig::rig_record
