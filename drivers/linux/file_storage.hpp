// drivers/linux/file_storage.hpp — records as files in a directory, replaced atomically (tmp, fsync, rename, fsync dir).
#pragma once
#include <string>

#include "hal/storage.hpp"

namespace hc::drivers {

class FileStorage final : public hal::Storage {
 public:
  explicit FileStorage(std::string dir) : dir_(std::move(dir)) {}
  hal::Status open() override;  // creates the directory if needed
  hal::Status write_record(const char* name, const std::uint8_t* data, std::size_t n) override;
  hal::Status read_record(const char* name, std::uint8_t* buf, std::size_t capacity, std::size_t& n) override;
  const char* name() const override { return "file"; }
  const std::string& dir() const { return dir_; }

 private:
  std::string dir_;
};

}  // namespace hc::drivers
