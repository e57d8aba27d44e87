// vcan_bench: timing of the channel layer on a real SocketCAN bus. Run it under with_can_bus.sh
// (target run_vcan_bench). Figures taken under User-Mode Linux describe UML's syscall cost, not
// a rig's bus: see docs/bus-measurements.md.
//
//   round trip: driver -> echo peer (a separate process) -> driver, one frame in flight
//   throughput: one socket to another with a send window, and lost frames from the counters
//
// Parameters from the environment: HANDRIG_BENCH_ROUND_TRIPS (default 20000),
// HANDRIG_BENCH_FRAMES (default 100000).
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <exception>
#include <string>
#include <vector>

#include "handrig/can/socketcan_channel.hpp"

namespace {

using namespace std::chrono_literals;
using handrig::can::Frame;
using handrig::can::KernelFilter;
using handrig::can::Received;
using handrig::can::SocketCanChannel;
using handrig::can::SocketCanOptions;

constexpr std::uint32_t kRequestId = 0x101, kReplyId = 0x102, kReadyId = 0x103, kStopId = 0x104;
constexpr auto kGuard = 10s;

std::uint64_t env_count(const char* name, std::uint64_t fallback) {
  const char* v = std::getenv(name);
  return v != nullptr ? std::strtoull(v, nullptr, 10) : fallback;
}

Frame make_frame(std::uint32_t id, std::uint64_t sequence) {
  Frame f{};
  f.id = id;
  f.len = 8;
  for (unsigned k = 0; k < 8; ++k) f.data[k] = static_cast<std::uint8_t>(sequence >> (8U * k));
  return f;
}

[[noreturn]] void run_echo_peer(const std::string& iface) {
  int status = 0;
  try {
    SocketCanChannel peer{iface, SocketCanOptions{.filters = {KernelFilter{.id = kRequestId, .mask = 0x7FF},
                                                              KernelFilter{.id = kStopId, .mask = 0x7FF}}}};
    if (peer.send(make_frame(kReadyId, 0))) ::_exit(3);
    for (;;) {
      Received r{};
      if (peer.receive(r, kGuard)) {
        status = 4;
        break;
      }
      if (r.frame.id == kStopId) break;
      r.frame.id = kReplyId;
      if (peer.send(r.frame)) {
        status = 5;
        break;
      }
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "echo peer: %s\n", e.what());
    status = 6;
  }
  ::_exit(status);
}

int round_trip(const std::string& iface, std::uint64_t count) {
  SocketCanChannel driver{iface, SocketCanOptions{.filters = {KernelFilter{.id = kReplyId, .mask = 0x7FF},
                                                              KernelFilter{.id = kReadyId, .mask = 0x7FF}}}};
  const pid_t peer = ::fork();
  if (peer == 0) run_echo_peer(iface);
  Received r{};
  if (driver.receive(r, kGuard) || r.frame.id != kReadyId) {
    std::fprintf(stderr, "echo peer did not start\n");
    return 1;
  }
  std::vector<std::int64_t> rtt_ns(count);
  for (std::uint64_t i = 0; i < count; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    if (driver.send(make_frame(kRequestId, i))) return 1;
    if (driver.receive(r, kGuard) || r.frame.id != kReplyId || r.frame.data[0] != static_cast<std::uint8_t>(i)) {
      std::fprintf(stderr, "round trip %llu: no or wrong reply\n", static_cast<unsigned long long>(i));
      return 1;
    }
    rtt_ns[i] = std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now() - t0).count();
  }
  (void)driver.send(make_frame(kStopId, 0));
  int status = 0;
  ::waitpid(peer, &status, 0);
  std::sort(rtt_ns.begin(), rtt_ns.end());
  auto at = [&](double q) { return static_cast<double>(rtt_ns[static_cast<std::size_t>(q * static_cast<double>(count - 1))]) / 1000.0; };
  std::printf("round trip driver -> echo process -> driver, %llu exchanges, classic 8-byte frames:\n",
              static_cast<unsigned long long>(count));
  std::printf("  min %.1f us  median %.1f us  p90 %.1f us  p99 %.1f us  p99.9 %.1f us  max %.1f us\n", at(0.0),
              at(0.5), at(0.9), at(0.99), at(0.999), at(1.0));
  std::printf("  driver counters: sent %llu received %llu drops %llu retries %llu\n",
              static_cast<unsigned long long>(driver.counters().frames_sent),
              static_cast<unsigned long long>(driver.counters().frames_received),
              static_cast<unsigned long long>(driver.counters().receive_drops),
              static_cast<unsigned long long>(driver.counters().send_retries));
  return WIFEXITED(status) && WEXITSTATUS(status) == 0 ? 0 : 1;
}

/// Sends `total` frames with at most `window` in flight; returns 0 if none was lost.
int throughput(const std::string& iface, std::uint64_t total, std::uint64_t window) {
  SocketCanChannel sender{iface};
  SocketCanChannel receiver{iface, SocketCanOptions{.receive_buffer_bytes = 1 << 20}};
  std::uint64_t sent = 0, received = 0, gaps = 0;
  const auto start = std::chrono::steady_clock::now();
  while (received < total) {
    while (sent < total && sent - received < window) {
      if (sender.send(make_frame(0x200, sent))) return 1;
      ++sent;
    }
    Received r{};
    if (receiver.receive(r, kGuard)) {
      std::fprintf(stderr, "stalled at %llu\n", static_cast<unsigned long long>(received));
      return 1;
    }
    std::uint64_t sequence = 0;
    for (unsigned k = 0; k < 8; ++k) sequence |= std::uint64_t{r.frame.data[k]} << (8U * k);
    if (sequence != received) ++gaps;
    received = sequence + 1;
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("  window %4llu: %llu frames in %.2f s = %.0f frames/s; gaps %llu, kernel drops %llu, send retries %llu, given up %llu\n",
              static_cast<unsigned long long>(window), static_cast<unsigned long long>(total), seconds,
              static_cast<double>(total) / seconds, static_cast<unsigned long long>(gaps),
              static_cast<unsigned long long>(receiver.counters().receive_drops),
              static_cast<unsigned long long>(sender.counters().send_retries),
              static_cast<unsigned long long>(sender.counters().frames_given_up));
  return gaps == 0 && receiver.counters().receive_drops == 0 ? 0 : 1;
}

/// Sender in a child process, receiver here; the receiver grants credit (an ack frame with its
/// count every window/4 frames), so at most `window` frames are in flight, as between two nodes.
int throughput_two_processes(const std::string& iface, std::uint64_t total, std::uint64_t window) {
  constexpr std::uint32_t kDataId = 0x210, kAckId = 0x211, kHelloId = 0x212;
  const std::uint64_t ack_every = std::max<std::uint64_t>(window / 4, 1);
  SocketCanChannel receiver{iface, SocketCanOptions{.filters = {KernelFilter{.id = kDataId, .mask = 0x7FF},
                                                                KernelFilter{.id = kHelloId, .mask = 0x7FF}},
                                                    .receive_buffer_bytes = 1 << 20}};
  const pid_t child = ::fork();
  if (child == 0) {
    int status = 0;
    try {
      SocketCanChannel sender{iface, SocketCanOptions{.filters = {KernelFilter{.id = kAckId, .mask = 0x7FF}}}};
      if (sender.send(make_frame(kHelloId, 0))) ::_exit(3);
      std::uint64_t sent = 0, acked = 0;
      while (acked < total && status == 0) {
        while (sent < total && sent - acked < window) {
          if (sender.send(make_frame(kDataId, sent))) ::_exit(4);
          ++sent;
        }
        Received r{};
        if (sender.receive(r, kGuard)) ::_exit(5);
        acked = 0;
        for (unsigned k = 0; k < 8; ++k) acked |= std::uint64_t{r.frame.data[k]} << (8U * k);
      }
    } catch (...) {
      status = 6;
    }
    ::_exit(status);
  }
  Received r{};
  if (receiver.receive(r, kGuard) || r.frame.id != kHelloId) return 1;
  std::uint64_t received = 0, gaps = 0;
  const auto start = std::chrono::steady_clock::now();
  while (received < total) {
    if (receiver.receive(r, kGuard)) {
      std::fprintf(stderr, "two-process stalled at %llu\n", static_cast<unsigned long long>(received));
      return 1;
    }
    std::uint64_t sequence = 0;
    for (unsigned k = 0; k < 8; ++k) sequence |= std::uint64_t{r.frame.data[k]} << (8U * k);
    if (sequence != received) ++gaps;
    received = sequence + 1;
    if (received % ack_every == 0 || received == total) {
      if (receiver.send(make_frame(kAckId, received))) return 1;
    }
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  int status = 0;
  ::waitpid(child, &status, 0);
  std::printf("  window %4llu: %llu frames in %.2f s = %.0f frames/s; gaps %llu, kernel drops %llu\n",
              static_cast<unsigned long long>(window), static_cast<unsigned long long>(total), seconds,
              static_cast<double>(total) / seconds, static_cast<unsigned long long>(gaps),
              static_cast<unsigned long long>(receiver.counters().receive_drops));
  const bool child_ok = WIFEXITED(status) && WEXITSTATUS(status) == 0;
  return gaps == 0 && receiver.counters().receive_drops == 0 && child_ok ? 0 : 1;
}

}  // namespace

int main() {
  const char* iface_env = std::getenv("HANDRIG_VCAN_IFACE");
  if (iface_env == nullptr) {
    std::fprintf(stderr, "vcan_bench: HANDRIG_VCAN_IFACE not set; run it with rig/bus/with_can_bus.sh\n");
    return 2;
  }
  const std::string iface = iface_env;
  const char* via = std::getenv("HANDRIG_VCAN_VIA");
  std::time_t now = std::time(nullptr);
  char date[32]{};
  std::strftime(date, sizeof(date), "%Y-%m-%d %H:%M UTC", std::gmtime(&now));
  std::printf("vcan_bench on %s (%s), %s, %ld online CPU(s)\n", iface.c_str(), via != nullptr ? via : "?", date,
              ::sysconf(_SC_NPROCESSORS_ONLN));
  try {
    int failures = round_trip(iface, env_count("HANDRIG_BENCH_ROUND_TRIPS", 20'000));
    const std::uint64_t frames = env_count("HANDRIG_BENCH_FRAMES", 100'000);
    std::printf("throughput, one socket to another, classic 8-byte frames:\n");
    for (std::uint64_t window : {1ULL, 16ULL, 64ULL}) failures += throughput(iface, frames, window);
    std::printf("throughput, sender process to receiver process, credit every window/4 frames:\n");
    for (std::uint64_t window : {16ULL, 64ULL, 256ULL}) failures += throughput_two_processes(iface, frames, window);
    return failures == 0 ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "vcan_bench: %s\n", e.what());
    return 1;
  }
}
