// hal/storage.hpp — small named records that survive power loss (counter journal, saved config).
#pragma once
#include <cstddef>
#include <cstdint>
#include "hal/status.hpp"

namespace hc::hal {

// write_record() is atomic: after a crash or power cut at any moment, read_record() returns
// either the previous complete record or the new one, never a mix.
// Thread safety: one thread at a time per record name.
class Storage {
 public:
  virtual ~Storage() = default;
  [[nodiscard]] virtual Status open() = 0;
  [[nodiscard]] virtual Status write_record(const char* name, const std::uint8_t* data, std::size_t n) = 0;
  // Status::no_device when the record does not exist, no_space when it is larger than capacity.
  [[nodiscard]] virtual Status read_record(const char* name, std::uint8_t* buf, std::size_t capacity,
                                           std::size_t& n_read) = 0;
  [[nodiscard]] virtual const char* name() const = 0;
};

}  // namespace hc::hal
