// drivers/linux/file_storage.cpp — records as files in a directory, replaced atomically.
#include "linux/file_storage.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>

namespace hc::drivers {
namespace {

bool write_all(int fd, const std::uint8_t* p, std::size_t n) {
  while (n > 0) {
    ssize_t w = ::write(fd, p, n);
    if (w < 0) {
      if (errno == EINTR) continue;
      return false;
    }
    p += w;
    n -= static_cast<std::size_t>(w);
  }
  return true;
}

}  // namespace

hal::Status FileStorage::open() {
  // mkdir -p, one level at a time.
  std::string path;
  for (std::size_t i = 0; i <= dir_.size(); ++i) {
    if (i == dir_.size() || dir_[i] == '/') {
      if (!path.empty() && ::mkdir(path.c_str(), 0755) != 0 && errno != EEXIST) return hal::Status::io_error;
    }
    if (i < dir_.size()) path += dir_[i];
  }
  struct stat st{};
  if (::stat(dir_.c_str(), &st) != 0 || !S_ISDIR(st.st_mode)) return hal::Status::io_error;
  return ::access(dir_.c_str(), W_OK) == 0 ? hal::Status::ok : hal::Status::io_error;
}

hal::Status FileStorage::write_record(const char* name, const std::uint8_t* data, std::size_t n) {
  const std::string final_path = dir_ + "/" + name;
  const std::string tmp_path = final_path + ".tmp";
  int fd = ::open(tmp_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) return hal::Status::io_error;
  bool ok = write_all(fd, data, n) && ::fsync(fd) == 0;
  ok = (::close(fd) == 0) && ok;
  if (!ok || ::rename(tmp_path.c_str(), final_path.c_str()) != 0) {
    ::unlink(tmp_path.c_str());
    return hal::Status::io_error;
  }
  int dfd = ::open(dir_.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd < 0) return hal::Status::io_error;
  ok = ::fsync(dfd) == 0;
  ::close(dfd);
  return ok ? hal::Status::ok : hal::Status::io_error;
}

hal::Status FileStorage::read_record(const char* name, std::uint8_t* buf, std::size_t capacity, std::size_t& n) {
  n = 0;
  const std::string path = dir_ + "/" + name;
  int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return errno == ENOENT ? hal::Status::no_device : hal::Status::io_error;
  struct stat st{};
  if (::fstat(fd, &st) != 0) {
    ::close(fd);
    return hal::Status::io_error;
  }
  if (static_cast<std::size_t>(st.st_size) > capacity) {
    ::close(fd);
    return hal::Status::no_space;
  }
  while (n < static_cast<std::size_t>(st.st_size)) {
    ssize_t r = ::read(fd, buf + n, capacity - n);
    if (r < 0 && errno == EINTR) continue;
    if (r <= 0) break;
    n += static_cast<std::size_t>(r);
  }
  ::close(fd);
  return n == static_cast<std::size_t>(st.st_size) ? hal::Status::ok : hal::Status::io_error;
}

}  // namespace hc::drivers
