// Interoperation with independent CAN software on a real bus: can-utils (candump, cansend) as
// other processes, and python-can's log reader on our recorder's file.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "handrig/can/bus_recorder.hpp"
#include "handrig/can/candump.hpp"
#include "handrig/can/socketcan_channel.hpp"
#include "vcan_test_support.hpp"

#if !defined(HANDRIG_READ_CANDUMP_LOG_PY) || !defined(HANDRIG_PYTHON_CAN_SEND_PY)
#error "HANDRIG_READ_CANDUMP_LOG_PY and HANDRIG_PYTHON_CAN_SEND_PY must name the scripts in vcan_tests/"
#endif

namespace handrig::can::vcan_test {
namespace {

/// A mix of every frame kind the log format has.
std::vector<Frame> mixed_traffic() {
  std::vector<Frame> frames;
  frames.push_back(classic_frame(0x123, {0xDE, 0xAD, 0xBE, 0xEF}));
  frames.push_back(classic_frame(0x000, {}));
  frames.push_back(classic_frame(0x7FF, {1, 2, 3, 4, 5, 6, 7, 8}));
  frames.push_back(classic_frame(0x00000001, {0xAA}, true));
  frames.push_back(classic_frame(0x1FFFFFFF, {0x01, 0x02}, true));
  Frame remote{};
  remote.id = 0x321;
  remote.remote = true;
  frames.push_back(remote);
  remote.len = 8;
  frames.push_back(remote);
  frames.push_back(fd_frame(0x456, 64, true, 1));
  frames.push_back(fd_frame(0x457, 12, false, 2));
  Frame esi = fd_frame(0x18DAF110, 48, true, 3);
  esi.extended = true;
  esi.error_state_indicator = true;
  frames.push_back(esi);
  frames.push_back(fd_frame(0x458, 0, true));
  for (std::uint8_t i = 0; i < 20; ++i) frames.push_back(classic_frame(0x200U + i, {i, static_cast<std::uint8_t>(i * 3U)}));
  return frames;
}

class Interop : public ::testing::Test {
 protected:
  void SetUp() override {
    iface_ = bus_interface();
    ASSERT_FALSE(iface_.empty());
    scratch_ = scratch_path(::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::create_directories(scratch_);
  }
  void TearDown() override {
    if (!HasFailure()) std::filesystem::remove_all(scratch_);
  }
  std::string iface_{};
  std::string scratch_{};
};

TEST_F(Interop, CandumpLogs_SameLinesAsOurRecorder) {
  const std::vector<Frame> frames = mixed_traffic();
  const std::string count = std::to_string(frames.size());
  const std::string candump_stdout = scratch_ + "/candump_L.log";
  const std::string candump_l_dir = scratch_ + "/candump_l";
  std::filesystem::create_directories(candump_l_dir);

  const int baseline = registered_receivers(iface_);
  // candump -L to stdout, and candump -l into a file in its working directory: two more
  // processes on the bus. -n makes each exit (and flush) after exactly our frames.
  const pid_t dump_stdout = spawn({"candump", "-L", "-n", count, iface_}, candump_stdout);
  ASSERT_GT(dump_stdout, 0);
  const pid_t dump_file = ::fork();
  ASSERT_GE(dump_file, 0);
  if (dump_file == 0) {
    if (::chdir(candump_l_dir.c_str()) != 0) ::_exit(125);
    std::vector<std::string> argv{"candump", "-l", "-n", count, iface_};
    std::vector<char*> args;
    for (auto& a : argv) args.push_back(a.data());
    args.push_back(nullptr);
    ::execvp(args[0], args.data());
    ::_exit(127);
  }
  ASSERT_TRUE(wait_for_receivers(iface_, baseline, dump_stdout));
  ASSERT_TRUE(wait_for_receivers(iface_, baseline + 1, dump_file));

  SocketCanChannel sender{iface_, SocketCanOptions{.fd = true}};
  SocketCanChannel recording{iface_, SocketCanOptions{.fd = true}};
  const std::string our_log = scratch_ + "/recorder.log";
  {
    BusRecorder recorder{our_log};
    for (const Frame& f : frames) {
      ASSERT_FALSE(sender.send(f));
      Received r{};
      ASSERT_TRUE(receive_frame(recording, r));
      ASSERT_TRUE(same_frame(r.frame, f)) << describe(r.frame) << " vs " << describe(f);
      ASSERT_FALSE(recorder.record(r.timestamp_ns, recording.name(), r.frame));
    }
    ASSERT_FALSE(recorder.flush());
  }
  ASSERT_EQ(wait_exit_status(dump_stdout), 0) << "candump -L failed";
  ASSERT_EQ(wait_exit_status(dump_file), 0) << "candump -l failed";

  const std::vector<std::string> ours = read_lines(our_log);
  const std::vector<std::string> theirs = read_lines(candump_stdout);
  ASSERT_EQ(ours.size(), frames.size());
  ASSERT_EQ(theirs.size(), frames.size());
  // The kernel stamps a frame once, before handing it to every socket, so even the timestamps
  // agree: the whole line must match.
  for (std::size_t i = 0; i < ours.size(); ++i) EXPECT_EQ(ours[i], theirs[i]) << "line " << i + 1;

  std::vector<std::string> logged_files;
  for (const auto& entry : std::filesystem::directory_iterator{candump_l_dir}) logged_files.push_back(entry.path());
  ASSERT_EQ(logged_files.size(), 1U) << "candump -l should write one candump-*.log";
  const std::vector<std::string> from_file = read_lines(logged_files.front());
  ASSERT_EQ(from_file.size(), frames.size());
  for (std::size_t i = 0; i < ours.size(); ++i) EXPECT_EQ(ours[i], from_file[i]) << "candump -l line " << i + 1;

  // And our parser reads candump's log back into the frames that were sent.
  for (std::size_t i = 0; i < theirs.size(); ++i) {
    const CandumpParseResult parsed = parse_candump_line(theirs[i]);
    ASSERT_TRUE(parsed.ok) << theirs[i] << ": " << parsed.error;
    EXPECT_TRUE(same_frame(parsed.record.frame, frames[i])) << theirs[i];
    EXPECT_EQ(parsed.record.interface_name, iface_);
  }
}

TEST_F(Interop, PythonCanReadsOurRecorderLog_SameFrames) {
  const std::vector<Frame> frames = mixed_traffic();
  SocketCanChannel sender{iface_, SocketCanOptions{.fd = true}};
  SocketCanChannel recording{iface_, SocketCanOptions{.fd = true}};
  const std::string our_log = scratch_ + "/recorder.log";
  std::vector<std::string> expected;
  {
    BusRecorder recorder{our_log};
    for (const Frame& f : frames) {
      ASSERT_FALSE(sender.send(f));
      Received r{};
      ASSERT_TRUE(receive_frame(recording, r));
      ASSERT_FALSE(recorder.record(r.timestamp_ns, recording.name(), r.frame));
      // What python-can must report for this frame (see read_candump_log.py). Its dlc is the
      // byte count for data frames, and the requested length for remote frames.
      std::ostringstream line;
      line << r.timestamp_ns / 1000 << ' ' << iface_ << ' ' << std::hex << f.id << std::dec << ' ' << int{f.extended}
           << ' ' << int{f.remote} << ' ' << int{f.fd} << ' ' << int{f.bitrate_switch} << ' '
           << int{f.error_state_indicator} << ' ' << int{f.len} << ' ';
      if (!f.remote) {
        for (std::size_t k = 0; k < f.len; ++k) {
          constexpr const char* kDigits = "0123456789abcdef";
          line << kDigits[f.data[k] >> 4U] << kDigits[f.data[k] & 0xFU];
        }
      }
      expected.push_back(line.str());
    }
  }
  const std::string python_out = scratch_ + "/python.txt";
  const pid_t python = spawn({"/usr/bin/python3", HANDRIG_READ_CANDUMP_LOG_PY, our_log}, python_out);
  ASSERT_EQ(wait_exit_status(python), 0) << "python-can could not read " << our_log
                                         << " (is python3-can installed for /usr/bin/python3?)";
  const std::vector<std::string> got = read_lines(python_out);
  ASSERT_EQ(got.size(), expected.size());
  for (std::size_t i = 0; i < got.size(); ++i) EXPECT_EQ(got[i], expected[i]) << "frame " << i + 1;
}

TEST_F(Interop, PythonCanSendsOnBus_WeReceiveSameFrames) {
  std::vector<Frame> frames = mixed_traffic();
  frames.resize(12);  // every kind once; python's start-up under UML is the cost here
  SocketCanChannel receiver{iface_, SocketCanOptions{.fd = true}};
  std::vector<std::string> argv{"/usr/bin/python3", HANDRIG_PYTHON_CAN_SEND_PY, iface_};
  for (const Frame& f : frames) {
    std::ostringstream spec;
    spec << std::hex << f.id << std::dec << ':' << int{f.extended} << ':' << int{f.remote} << ':' << int{f.fd} << ':'
         << int{f.bitrate_switch} << ':' << int{f.len} << ':';
    if (!f.remote) {
      for (std::size_t k = 0; k < f.len; ++k) {
        constexpr const char* kDigits = "0123456789abcdef";
        spec << kDigits[f.data[k] >> 4U] << kDigits[f.data[k] & 0xFU];
      }
    }
    argv.push_back(spec.str());
  }
  const pid_t python = spawn(argv);
  ASSERT_GT(python, 0);
  for (std::size_t i = 0; i < frames.size(); ++i) {
    Received r{};
    ASSERT_TRUE(receive_frame(receiver, r)) << "frame " << i + 1 << " from python-can";
    // ESI is the transmitter's state, not something python-can lets a sender set.
    Frame expected = frames[i];
    expected.error_state_indicator = r.frame.error_state_indicator;
    EXPECT_TRUE(same_frame(r.frame, expected)) << "frame " << i + 1 << ": " << describe(r.frame) << " vs "
                                               << describe(frames[i]);
  }
  EXPECT_EQ(wait_exit_status(python), 0) << "python-can sender failed (python3-can for /usr/bin/python3?)";
}

TEST_F(Interop, CansendFromAnotherProcess_ReceivedAsSent) {
  SocketCanChannel receiver{iface_, SocketCanOptions{.fd = true}};
  const std::array<std::pair<const char*, Frame>, 4> cases{{
      {"123#DEADBEEF", classic_frame(0x123, {0xDE, 0xAD, 0xBE, 0xEF})},
      {"1ABCDEF0#00.11.22", classic_frame(0x1ABCDEF0, {0x00, 0x11, 0x22}, true)},
      {"321#R", [] { Frame f{}; f.id = 0x321; f.remote = true; return f; }()},
      {"456##1000102030405060708090A0B", [] {
         Frame f = fd_frame(0x456, 12, true);
         for (std::uint8_t i = 0; i < 12; ++i) f.data[i] = i;
         return f;
       }()},
  }};
  for (const auto& [text, expected] : cases) {
    const pid_t cansend = spawn({"cansend", iface_, text});
    ASSERT_EQ(wait_exit_status(cansend), 0) << "cansend " << text;
    Received r{};
    ASSERT_TRUE(receive_frame(receiver, r));
    EXPECT_TRUE(same_frame(r.frame, expected)) << text << " arrived as " << describe(r.frame);
  }
}

}  // namespace
}  // namespace handrig::can::vcan_test
