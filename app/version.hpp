// app/version.hpp — firmware version (Modbus input register 1 = major*256 + minor).
#pragma once

namespace hc {
inline constexpr int kVersionMajor = 0;
inline constexpr int kVersionMinor = 1;
inline constexpr const char* kVersionString = "0.1";
}  // namespace hc
