#pragma once
// POSIX file helpers (internal): an append-only output file and a read-only mapping.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>

namespace sa::mcap::detail {

class OutputFile {
 public:
  OutputFile() = default;
  ~OutputFile();
  OutputFile(const OutputFile&) = delete;
  OutputFile& operator=(const OutputFile&) = delete;

  // Creates or truncates. Returns "" or an error message naming the path.
  std::string open(const std::filesystem::path& path);
  // Writes everything (retrying short writes and EINTR). Returns "" or an error.
  std::string write_all(std::span<const std::byte> data) noexcept;
  std::string sync() noexcept;  // fdatasync
  std::string close() noexcept;
  bool is_open() const noexcept { return fd_ >= 0; }

 private:
  int fd_ = -1;
  std::string path_;
};

class MappedFile {
 public:
  // Throws sa::mcap::Error naming the path if it cannot be opened or mapped.
  explicit MappedFile(const std::filesystem::path& path);
  ~MappedFile();
  MappedFile(const MappedFile&) = delete;
  MappedFile& operator=(const MappedFile&) = delete;

  std::span<const std::byte> bytes() const noexcept { return {data_, size_}; }
  std::uint64_t size() const noexcept { return size_; }

 private:
  const std::byte* data_ = nullptr;
  std::size_t size_ = 0;
};

}  // namespace sa::mcap::detail
