#include "handrig/rig_record/line_file.hpp"
#include "handrig/rig_record/run_directory.hpp"
#include "test_util.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace handrig::rig_record {
namespace {

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::size_t start = 0;
  while (start < text.size()) {
    const std::size_t end = text.find('\n', start);
    if (end == std::string::npos) {
      lines.push_back("<unterminated>" + text.substr(start));
      break;
    }
    lines.push_back(text.substr(start, end - start));
    start = end + 1;
  }
  return lines;
}

std::string rstrip(std::string s) {
  while (!s.empty() && s.back() == ' ') s.pop_back();
  return s;
}

TEST(LineFile, Append_LinesStraddlingPages_NoLineCrossesA4KiBBoundaryAndTextIsKept) {
  testing::ScratchDir dir;
  LineFile file(dir.path() / "a.csv");
  std::vector<std::string> expected;
  std::string block;
  for (int i = 0; i < 2000; ++i) {
    // Lines of varying length (7 to 306 bytes) so that many fall across page boundaries.
    std::string line =
        "row" + std::to_string(i) + "," + std::string(static_cast<std::size_t>((i * 37) % 300), 'x');
    expected.push_back(line);
    block += line + "\n";
    if (i % 13 == 0) {
      ASSERT_FALSE(file.append(block));
      block.clear();
    }
  }
  ASSERT_FALSE(file.append(block));
  const std::string text = read_file(dir.path() / "a.csv");
  EXPECT_EQ(text.size(), file.size());
  const std::vector<std::string> lines = lines_of(text);
  ASSERT_EQ(lines.size(), expected.size());
  std::size_t offset = 0;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    EXPECT_EQ(rstrip(lines[i]), expected[i]) << "line " << i;
    const std::size_t end = offset + lines[i].size();  // offset of its '\n'
    EXPECT_EQ(offset / kPageBytes, end / kPageBytes) << "line " << i << " crosses a page boundary";
    offset = end + 1;
  }
}

TEST(LineFile, Create_ExistingFile_ThrowsNamingItAndLeavesItIntact) {
  testing::ScratchDir dir;
  write_new_file(dir.path() / "old.csv", "earlier run\n");
  try {
    LineFile file(dir.path() / "old.csv");
    FAIL() << "no exception";
  } catch (const std::system_error& error) {
    EXPECT_NE(std::string(error.what()).find("old.csv"), std::string::npos) << error.what();
  }
  EXPECT_EQ(read_file(dir.path() / "old.csv"), "earlier run\n");
}

TEST(LineFile, Append_LineLongerThanAPage_RefusedAndNothingWritten) {
  testing::ScratchDir dir;
  LineFile file(dir.path() / "a.csv");
  ASSERT_FALSE(file.append(std::string("ok\n")));
  const std::string too_long = std::string(kPageBytes + 10, 'y') + "\n";
  EXPECT_EQ(file.append(too_long), std::make_error_code(std::errc::value_too_large));
  const std::string text = read_file(dir.path() / "a.csv");
  EXPECT_EQ(rstrip(lines_of(text).at(0)), "ok");
  EXPECT_EQ(lines_of(text).size(), 1U);
}

TEST(LineFile, Append_TextNotEndingInNewline_Refused) {
  testing::ScratchDir dir;
  LineFile file(dir.path() / "a.csv");
  EXPECT_EQ(file.append(std::string("half")), std::make_error_code(std::errc::invalid_argument));
  EXPECT_EQ(file.size(), 0U);
}

}  // namespace
}  // namespace handrig::rig_record
