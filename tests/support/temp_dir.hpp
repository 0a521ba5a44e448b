// tests/support/temp_dir.hpp — a test's scratch directory: made unique by mkdtemp, removed with all it holds when it goes out of scope.
#pragma once
#include <stdlib.h>

#include <cerrno>
#include <filesystem>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>

namespace hc::test {

// <temp dir>/<prefix>XXXXXX, made by mkdtemp ($TMPDIR if set, else /tmp): unique per process and
// per object, so tests running in parallel never share one. The destructor removes it and all it
// holds, so a test that fails an ASSERT (which returns early) or throws leaves nothing behind;
// only a crash, _Exit or kill does. Declare it before anything that writes into it (an Appliance
// whose storage.dir it is), so that it is destroyed after that. If mkdtemp fails the constructor
// throws std::system_error, failing the test there rather than writing into the temp dir itself.
class TempDir {
 public:
  explicit TempDir(std::string_view prefix) {
    std::string tmpl = (std::filesystem::temp_directory_path() / (std::string(prefix) + "XXXXXX")).string();
    if (::mkdtemp(tmpl.data()) == nullptr) throw std::system_error(errno, std::generic_category(), "mkdtemp " + tmpl);
    path_ = std::move(tmpl);
  }
  ~TempDir() { (void)remove(); }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;

  const std::string& path() const { return path_; }
  // path() + "/" + name: a file or subdirectory inside it (not created).
  std::string file(std::string_view name) const { return path_ + "/" + std::string(name); }

  // Removes the directory now (true when it is gone); later calls and the destructor do nothing.
  bool remove() {
    if (removed_) return true;
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
    removed_ = !ec;
    return removed_;
  }

 private:
  std::string path_;
  bool removed_ = false;
};

}  // namespace hc::test
