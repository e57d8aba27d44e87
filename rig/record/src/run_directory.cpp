#include "handrig/rig_record/run_directory.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <random>
#include <sstream>
#include <stdexcept>
#include <system_error>

namespace handrig::rig_record {

namespace {

std::system_error io_error(const std::string& what, const std::filesystem::path& path) {
  return {errno, std::generic_category(), what + " " + path.string()};
}

void write_all(int fd, std::string_view content, const std::filesystem::path& path) {
  const char* data = content.data();
  std::size_t left = content.size();
  while (left > 0) {
    const ssize_t n = ::write(fd, data, left);
    if (n < 0) {
      if (errno == EINTR) continue;
      throw io_error("cannot write", path);
    }
    data += n;
    left -= static_cast<std::size_t>(n);
  }
}

void write_and_sync(const std::filesystem::path& path, std::string_view content, int flags) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_CLOEXEC | flags, 0644);
  if (fd < 0) throw io_error("cannot create", path);
  try {
    write_all(fd, content, path);
    if (::fsync(fd) != 0) throw io_error("cannot fsync", path);
  } catch (...) {
    ::close(fd);
    throw;
  }
  if (::close(fd) != 0) throw io_error("cannot close", path);
}

void sync_directory(const std::filesystem::path& directory) {
  const int fd = ::open(directory.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) throw io_error("cannot open directory", directory);
  const int result = ::fsync(fd);
  ::close(fd);
  if (result != 0) throw io_error("cannot fsync directory", directory);
}

bool plain_name(std::string_view name) {
  if (name.empty() || name.size() > 100 || name.front() == '.' || name.front() == '-') return false;
  for (const char c : name) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '-' ||
                    c == '_' || c == '.';
    if (!ok) return false;
  }
  return true;
}

std::tm utc_tm(std::chrono::system_clock::time_point time) {
  const std::time_t seconds = std::chrono::system_clock::to_time_t(time);
  std::tm tm{};
  ::gmtime_r(&seconds, &tm);
  return tm;
}

}  // namespace

std::string utc_stamp(std::chrono::system_clock::time_point time) {
  const std::tm tm = utc_tm(time);
  char text[32];
  std::strftime(text, sizeof text, "%Y%m%dT%H%M%SZ", &tm);
  return text;
}

std::string utc_iso8601(std::chrono::system_clock::time_point time) {
  const std::tm tm = utc_tm(time);
  char text[40];
  std::strftime(text, sizeof text, "%Y-%m-%dT%H:%M:%S", &tm);
  const auto millis =
      std::chrono::duration_cast<std::chrono::milliseconds>(time.time_since_epoch()).count() % 1000;
  char out[48];
  std::snprintf(out, sizeof out, "%s.%03dZ", text, static_cast<int>(millis < 0 ? millis + 1000 : millis));
  return out;
}

namespace {

/// A new hidden directory in `out` for building the run in: ".staging-<base>-<random>", a name
/// that no run's (which starts with the experiment, never with a dot) can equal.
std::filesystem::path make_staging_directory(const std::filesystem::path& out, const std::string& base) {
  std::random_device random;
  for (int attempt = 0; attempt < 100; ++attempt) {
    char suffix[16];
    std::snprintf(suffix, sizeof suffix, "%08x", random());
    const std::filesystem::path staging = out / (".staging-" + base + "-" + suffix);
    if (::mkdir(staging.c_str(), 0755) == 0) return staging;
    if (errno != EEXIST) throw io_error("cannot create a staging directory", staging);
  }
  throw std::runtime_error("--out " + out.string() + ": no free staging name for " + base);
}

/// Renames the staged directory to `target` unless `target` exists. Returns 0, or the errno
/// (EEXIST or ENOTEMPTY: the name is taken).
int rename_into_place(const std::filesystem::path& staged, const std::filesystem::path& target) {
  if (::renameat2(AT_FDCWD, staged.c_str(), AT_FDCWD, target.c_str(), RENAME_NOREPLACE) == 0) return 0;
  if (errno != EINVAL && errno != ENOSYS) return errno;
  // A file system that cannot rename without replacing (NFS): take the name with mkdir(2), which
  // fails rather than reuse a directory, then replace that empty directory, ours, with the staged
  // one (rename(2) replaces an empty directory atomically). Only there can a kill between the two
  // leave an empty run directory.
  if (::mkdir(target.c_str(), 0755) != 0) return errno;
  if (::rename(staged.c_str(), target.c_str()) != 0) {
    const int error = errno;
    ::rmdir(target.c_str());
    return error;
  }
  return 0;
}

}  // namespace

RunDirectory RunDirectory::create(const std::filesystem::path& out, std::string_view experiment,
                                  std::string_view kind, std::chrono::system_clock::time_point start) {
  if (!plain_name(experiment)) {
    throw std::runtime_error(
        "experiment name '" + std::string(experiment) +
        "' is not a plain name (letters, digits, '-', '_', '.'; not starting with '.' or '-')");
  }
  std::error_code error;
  std::filesystem::create_directories(out, error);
  if (error) throw std::runtime_error("--out " + out.string() + ": cannot create it: " + error.message());
  if (!std::filesystem::is_directory(out))
    throw std::runtime_error("--out " + out.string() + ": not a directory");
  if (std::filesystem::exists(out / "summary.json")) {
    throw std::runtime_error("--out " + out.string() +
                             " is an existing run directory (it has a summary.json); a run never writes into "
                             "another: give the directory that should hold the runs");
  }
  const std::string base = std::string(experiment) + "-" + utc_stamp(start);
  const std::filesystem::path staging = make_staging_directory(out, base);
  const auto discard_staging = [&staging] {
    std::error_code ignored;
    std::filesystem::remove_all(staging, ignored);
  };
  try {
    write_new_file(staging / "summary.json", incomplete_summary(experiment, kind, start).dump(2) + "\n");
    sync_directory(staging);
    for (int n = 1; n <= 1000; ++n) {
      const std::filesystem::path candidate = out / (n == 1 ? base : base + "-" + std::to_string(n));
      const int result = rename_into_place(staging, candidate);
      if (result == 0) {
        sync_directory(out);
        return RunDirectory(candidate);
      }
      if (result != EEXIST && result != ENOTEMPTY) {
        errno = result;
        throw io_error("cannot create run directory", candidate);
      }
    }
  } catch (...) {
    discard_staging();
    throw;
  }
  discard_staging();
  throw std::runtime_error("--out " + out.string() + ": 1000 runs named " + base + " already exist");
}

RunDirectory RunDirectory::open(const std::filesystem::path& path) {
  if (!std::filesystem::is_directory(path)) throw std::runtime_error(path.string() + ": not a directory");
  if (!std::filesystem::exists(path / "summary.json")) {
    throw std::runtime_error(path.string() + ": not a run directory (no summary.json)");
  }
  return RunDirectory(path);
}

void write_new_file(const std::filesystem::path& path, std::string_view content) {
  write_and_sync(path, content, O_EXCL);
}

void replace_file_atomically(const std::filesystem::path& path, std::string_view content) {
  std::filesystem::path temporary = path;
  temporary += ".tmp";
  write_and_sync(temporary, content, O_TRUNC);
  if (::rename(temporary.c_str(), path.c_str()) != 0) throw io_error("cannot rename over", path);
  sync_directory(path.has_parent_path() ? path.parent_path() : std::filesystem::path("."));
}

std::string read_file(const std::filesystem::path& path) {
  std::ifstream file(path, std::ios::binary);
  if (!file) throw std::runtime_error("cannot read " + path.string());
  std::ostringstream buffer;
  buffer << file.rdbuf();
  return buffer.str();
}

nlohmann::json incomplete_summary(std::string_view experiment, std::string_view kind,
                                  std::chrono::system_clock::time_point start) {
  return {{"experiment", experiment},
          {"kind", kind},
          {"status", "incomplete"},
          {"started_utc", utc_iso8601(start)}};
}

}  // namespace handrig::rig_record
