#include "handrig/rig_record/line_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstring>
#include <string>
#include <utility>

namespace handrig::rig_record {

LineFile::LineFile(const std::filesystem::path& path) : path_(path) {
  // No O_APPEND: Linux appends pwrite(2) data to an O_APPEND file whatever the offset, and the
  // padding rewrites the last newline in place.
  fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd_ < 0) {
    throw std::system_error(errno, std::generic_category(), "cannot create " + path.string());
  }
}

LineFile::LineFile(LineFile&& other) noexcept
    : path_(std::move(other.path_)),
      fd_(std::exchange(other.fd_, -1)),
      offset_(other.offset_),
      synced_(other.synced_) {}

LineFile& LineFile::operator=(LineFile&& other) noexcept {
  if (this != &other) {
    if (fd_ >= 0) ::close(fd_);
    path_ = std::move(other.path_);
    fd_ = std::exchange(other.fd_, -1);
    offset_ = other.offset_;
    synced_ = other.synced_;
  }
  return *this;
}

LineFile::~LineFile() {
  if (fd_ >= 0) ::close(fd_);
}

std::error_code LineFile::write_at(const char* data, std::size_t length, std::uint64_t offset) noexcept {
  // The callers keep [offset, offset + length) within one page, so the kernel copies it in one
  // piece; the loop only finishes a short write (a full disk), it never splits a page on purpose.
  while (length > 0) {
    const ssize_t written = ::pwrite(fd_, data, length, static_cast<off_t>(offset));
    if (written < 0) {
      if (errno == EINTR) continue;
      return {errno, std::generic_category()};
    }
    if (written == 0) return std::make_error_code(std::errc::io_error);
    const auto n = static_cast<std::size_t>(written);
    data += n;
    length -= n;
    offset += n;
  }
  return {};
}

std::error_code LineFile::pad_to_page_end() noexcept {
  const std::size_t used = static_cast<std::size_t>(offset_ % kPageBytes);
  if (used == 0) return {};
  // The file ends in '\n' (only whole lines are written). Overwrite that newline with spaces up
  // to the boundary and end the line there: one write inside the page, so the last line is
  // either as it was or padded, never cut.
  static constexpr std::array<char, kPageBytes> kSpaces = [] {
    std::array<char, kPageBytes> spaces{};
    spaces.fill(' ');
    return spaces;
  }();
  std::array<char, kPageBytes> padding{};
  const std::size_t length = kPageBytes - used + 1;  // from the old newline to the page's end
  std::memcpy(padding.data(), kSpaces.data(), length - 1);
  padding[length - 1] = '\n';
  const std::error_code error = write_at(padding.data(), length, offset_ - 1);
  if (error) return error;
  offset_ += length - 1;
  return {};
}

std::error_code LineFile::append(std::span<const char> text) noexcept {
  if (fd_ < 0) return std::make_error_code(std::errc::bad_file_descriptor);
  if (text.empty()) return {};
  if (text.back() != '\n') return std::make_error_code(std::errc::invalid_argument);
  const char* data = text.data();
  std::size_t left = text.size();
  while (left > 0) {
    const std::size_t room = kPageBytes - static_cast<std::size_t>(offset_ % kPageBytes);
    // The longest run of whole lines that fits in this page.
    const std::size_t window = left < room ? left : room;
    const void* last_newline = ::memrchr(data, '\n', window);
    if (last_newline == nullptr) {
      // The next line does not fit in what is left of this page.
      if (room == kPageBytes) return std::make_error_code(std::errc::value_too_large);
      if (const std::error_code error = pad_to_page_end()) return error;
      continue;
    }
    const std::size_t length = static_cast<std::size_t>(static_cast<const char*>(last_newline) - data) + 1;
    if (const std::error_code error = write_at(data, length, offset_)) return error;
    offset_ += length;
    data += length;
    left -= length;
  }
  return {};
}

std::error_code LineFile::sync_data() noexcept {
  if (fd_ < 0) return std::make_error_code(std::errc::bad_file_descriptor);
  if (::fdatasync(fd_) != 0) return {errno, std::generic_category()};
  synced_ = offset_;
  return {};
}

std::error_code LineFile::sync() noexcept {
  if (fd_ < 0) return std::make_error_code(std::errc::bad_file_descriptor);
  if (::fsync(fd_) != 0) return {errno, std::generic_category()};
  synced_ = offset_;
  return {};
}

}  // namespace handrig::rig_record
