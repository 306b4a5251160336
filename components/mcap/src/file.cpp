#include "file.hpp"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "sa/mcap/types.hpp"

namespace sa::mcap::detail {

namespace {
std::string errno_text(const std::string& what, const std::string& path) {
  return path + ": " + what + ": " + std::strerror(errno);
}
}  // namespace

OutputFile::~OutputFile() { (void)close(); }

std::string OutputFile::open(const std::filesystem::path& path) {
  path_ = path.string();
  fd_ = ::open(path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd_ < 0) return errno_text("cannot create file", path_);
  return {};
}

std::string OutputFile::write_all(std::span<const std::byte> data) noexcept {
  const std::byte* p = data.data();
  std::size_t left = data.size();
  while (left > 0) {
    const ssize_t n = ::write(fd_, p, left);
    if (n < 0) {
      if (errno == EINTR) continue;
      return errno_text("write failed", path_);
    }
    p += n;
    left -= static_cast<std::size_t>(n);
  }
  return {};
}

std::string OutputFile::sync() noexcept {
  if (::fdatasync(fd_) != 0) return errno_text("fdatasync failed", path_);
  return {};
}

std::string OutputFile::close() noexcept {
  if (fd_ < 0) return {};
  const int r = ::close(fd_);
  fd_ = -1;
  if (r != 0) return errno_text("close failed", path_);
  return {};
}

MappedFile::MappedFile(const std::filesystem::path& path) {
  const std::string p = path.string();
  const int fd = ::open(p.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw Error(errno_text("cannot open", p));
  struct stat st {};
  if (::fstat(fd, &st) != 0) {
    const std::string e = errno_text("fstat failed", p);
    ::close(fd);
    throw Error(e);
  }
  if (!S_ISREG(st.st_mode)) {
    ::close(fd);
    throw Error(p + ": not a regular file");
  }
  size_ = static_cast<std::size_t>(st.st_size);
  if (size_ > 0) {
    void* m = ::mmap(nullptr, size_, PROT_READ, MAP_PRIVATE, fd, 0);
    if (m == MAP_FAILED) {
      const std::string e = errno_text("mmap failed", p);
      ::close(fd);
      throw Error(e);
    }
    data_ = static_cast<const std::byte*>(m);
  }
  ::close(fd);
}

MappedFile::~MappedFile() {
  if (data_ != nullptr) ::munmap(const_cast<std::byte*>(data_), size_);
}

}  // namespace sa::mcap::detail
