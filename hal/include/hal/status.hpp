// hal/status.hpp — the status value every HAL call returns; no exceptions cross the HAL.
#pragma once
#include <cstdint>

namespace hc::hal {

enum class Status : std::int8_t {
  ok = 0,
  timeout,          // nothing arrived within the caller's bound; try again
  end_of_stream,    // a finite source (replay) has no more data
  no_device,        // the device is absent or was unplugged
  io_error,         // the OS or library reported a failure
  bad_format,       // data or configuration the driver cannot interpret
  not_supported,    // this backend does not implement the operation
  invalid_argument, // caller passed something out of contract (bug or bad config)
  busy,             // resource in use
  corrupt,          // stored data failed its integrity check
  no_space,         // caller-owned buffer or device storage too small
};

constexpr const char* to_string(Status s) {
  switch (s) {
    case Status::ok: return "ok";
    case Status::timeout: return "timeout";
    case Status::end_of_stream: return "end of stream";
    case Status::no_device: return "no device";
    case Status::io_error: return "i/o error";
    case Status::bad_format: return "bad format";
    case Status::not_supported: return "not supported";
    case Status::invalid_argument: return "invalid argument";
    case Status::busy: return "busy";
    case Status::corrupt: return "corrupt";
    case Status::no_space: return "no space";
  }
  return "unknown";
}

}  // namespace hc::hal
