// app/config/keys_io.cpp — configuration keys for modbus, gpio, console, storage.
#include "config/keys.hpp"

namespace hc::app {

std::span<const KeyDesc> io_keys() { return {}; }

}  // namespace hc::app
