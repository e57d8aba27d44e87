// A process recording a run, SIGKILLed at random moments, leaves whole lines only and a summary
// marked incomplete; one left to finish leaves a completed summary.
#include "handrig/rig_record/line_file.hpp"
#include "handrig/rig_record/run_directory.hpp"
#include "test_util.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <random>
#include <sstream>
#include <thread>

#ifndef HANDRIG_KILL_WRITER
#error "HANDRIG_KILL_WRITER must name the helper executable"
#endif

namespace handrig::rig_record {
namespace {

struct Child {
  pid_t pid{-1};
  std::filesystem::path run;
};

Child start_writer(const std::filesystem::path& out, const char* cycles) {
  int pipe_fds[2];
  if (::pipe(pipe_fds) != 0) throw std::runtime_error("pipe");
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::dup2(pipe_fds[1], 1);
    ::close(pipe_fds[0]);
    ::execl(HANDRIG_KILL_WRITER, HANDRIG_KILL_WRITER, out.c_str(), cycles, static_cast<char*>(nullptr));
    ::_exit(127);
  }
  ::close(pipe_fds[1]);
  std::string path;
  char c = 0;
  while (::read(pipe_fds[0], &c, 1) == 1 && c != '\n') path += c;
  ::close(pipe_fds[0]);
  return {pid, path};
}

// Every line whole: the file ends in '\n' and every line has the header's number of fields.
void expect_whole_csv(const std::filesystem::path& path, std::size_t& rows) {
  const std::string text = read_file(path);
  ASSERT_FALSE(text.empty());
  ASSERT_EQ(text.back(), '\n') << path << " ends in a truncated line";
  std::istringstream in(text);
  std::string line;
  std::getline(in, line);
  const auto fields = [](const std::string& l) { return std::count(l.begin(), l.end(), ',') + 1; };
  const auto expected = fields(line);
  EXPECT_EQ(expected, 106);
  rows = 0;
  while (std::getline(in, line)) {
    ASSERT_EQ(fields(line), expected) << "row " << rows << ": " << line;
    // The last field is deadline_missed: 0 or 1, perhaps followed by page padding.
    const std::string last = line.substr(line.rfind(',') + 1);
    ASSERT_TRUE(last.rfind('0', 0) == 0 || last.rfind('1', 0) == 0) << "row " << rows << " cut: " << line;
    ASSERT_EQ(last.find_first_not_of(' ', 1), std::string::npos) << line;
    ++rows;
  }
}

TEST(KillSafety, SigkillAtRandomMoments_WholeLinesAndSummaryIncomplete) {
  testing::ScratchDir dir;
  std::mt19937 random(12345);
  std::uniform_int_distribution<int> delay_ms(5, 300);
  std::size_t runs_with_rows = 0;
  for (int trial = 0; trial < 12; ++trial) {
    const Child child = start_writer(dir.path(), nullptr);
    ASSERT_FALSE(child.run.empty());
    std::this_thread::sleep_for(std::chrono::milliseconds(delay_ms(random)));
    ASSERT_EQ(::kill(child.pid, SIGKILL), 0);
    int status = 0;
    ::waitpid(child.pid, &status, 0);
    ASSERT_TRUE(WIFSIGNALED(status));
    std::size_t rows = 0;
    expect_whole_csv(child.run / "signals.csv", rows);
    if (rows > 0) ++runs_with_rows;
    const nlohmann::json summary = nlohmann::json::parse(read_file(child.run / "summary.json"));
    EXPECT_EQ(summary["status"], "incomplete");
    std::istringstream events(read_file(child.run / "events.jsonl"));
    for (std::string line; std::getline(events, line);) {
      EXPECT_TRUE(nlohmann::json::accept(line)) << line;
    }
  }
  EXPECT_GE(runs_with_rows, 10U);
  // Twelve runs, twelve directories: none overwrote another.
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir.path()), {}), 12);
}

TEST(KillSafety, RunLeftToFinish_SummaryCompletedWithEveryRow) {
  testing::ScratchDir dir;
  const Child child = start_writer(dir.path(), "3000");
  int status = 0;
  ::waitpid(child.pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  ASSERT_EQ(WEXITSTATUS(status), 0);
  std::size_t rows = 0;
  expect_whole_csv(child.run / "signals.csv", rows);
  EXPECT_EQ(rows, 3000U);
  const nlohmann::json summary = nlohmann::json::parse(read_file(child.run / "summary.json"));
  EXPECT_EQ(summary["status"], "completed");
  EXPECT_EQ(summary["cycles"], 3000);
  EXPECT_FALSE(std::filesystem::exists(child.run / "summary.json.tmp"));
}

}  // namespace
}  // namespace handrig::rig_record
