// app/config/keys_io.cpp — configuration keys for modbus, gpio, console, storage and counter resets.
#include "config/keys.hpp"

namespace hc::app {

static const KeyDesc kIoKeys[] = {
    // Modbus TCP
    {"modbus.tcp.bind", KeyType::string, "0.0.0.0", 0, 0, "15",
     "IPv4 address the Modbus TCP server listens on; 0.0.0.0 = every interface"},
    {"modbus.tcp.port", KeyType::integer, "502", 0, 65535, nullptr, "Modbus TCP port; 0 = no TCP server"},
    {"modbus.tcp.max_clients", KeyType::integer, "8", 1, 64, nullptr,
     "simultaneous Modbus TCP clients; one more is accepted and closed at once (refused, counted)"},
    {"modbus.tcp.idle_timeout_s", KeyType::integer, "60", 0, 86400, nullptr,
     "a TCP client that sends nothing for this long is disconnected, seconds; 0 = never"},
    // Modbus RTU
    {"modbus.rtu.device", KeyType::string, "", 0, 0, "127", "serial device for Modbus RTU, e.g. /dev/ttyUSB0; empty = no RTU"},
    {"modbus.rtu.baud", KeyType::integer, "19200", 1200, 921600, nullptr, "Modbus RTU baud rate, bit/s"},
    {"modbus.rtu.parity", KeyType::choice, "even", 0, 0, "none|even|odd",
     "Modbus RTU parity (the serial-line specification's default is even)"},
    {"modbus.rtu.stop_bits", KeyType::integer, "1", 1, 2, nullptr, "Modbus RTU stop bits (use 2 with parity none)"},
    {"modbus.unit_id", KeyType::integer, "1", 1, 247, nullptr,
     "Modbus unit (slave) id answered on RTU; TCP answers any unit id and echoes it"},
    {"modbus.unlock_code", KeyType::integer, "0", 0, 65535, nullptr,
     "code written to holding register 0 to allow counter reset/settings for 60 s; 0 = Modbus writes disabled"},
    {"modbus.word_order", KeyType::choice, "high_first", 0, 0, "high_first|low_first",
     "order of the two registers of a 32-bit value (high_first = big-endian word order)"},
    // Console
    {"console.device", KeyType::string, "none", 0, 0, "127", "diagnostics console: stdio, none, or a tty path such as /dev/ttyAMA0"},
    {"console.baud", KeyType::integer, "115200", 1200, 921600, nullptr, "console baud rate on a tty, bit/s (8N1)"},
    {"console.pin", KeyType::string, "", 0, 0, "15",
     "service PIN the console asks for before `config set` / `config save`; empty = changes refused"},
    // Storage
    {"storage.dir", KeyType::string, "/var/lib/headcount", 0, 0, "255",
     "directory for the counter records (A/B with CRC) and the console's saved site.conf; empty = nothing persisted"},
    {"storage.interval_s", KeyType::real, "60", 0.1, 86400, nullptr,
     "counters are persisted this often (when changed) and on clean shutdown, seconds; a power cut loses at most this"},
    // GPIO
    {"gpio.driver", KeyType::choice, "null", 0, 0, "gpiod|fake|null",
     "GPIO backend: gpiod = Linux GPIO character device (libgpiod), fake = records edges, null = none"},
    {"gpio.chip", KeyType::string, "gpiochip0", 0, 0, "63", "GPIO chip name or path for gpio.driver = gpiod"},
    {"gpio.active_low", KeyType::boolean, "false", 0, 0, nullptr,
     "invert every output line (an active pulse / energised relay / lit LED drives the pin low)"},
    {"gpio.pulse.*.in_offset", KeyType::integer, "-1", -1, 1023, nullptr,
     "GPIO line offset pulsed once per person counted 'in' on count line *; -1 = no pulse"},
    {"gpio.pulse.*.out_offset", KeyType::integer, "-1", -1, 1023, nullptr,
     "GPIO line offset pulsed once per person counted 'out' on count line *; -1 = no pulse"},
    {"gpio.pulse_ms", KeyType::integer, "100", 1, 10000, nullptr, "width of one count pulse, ms"},
    {"gpio.gap_ms", KeyType::integer, "100", 1, 10000, nullptr,
     "minimum time between two pulses on the same output, ms (pulses queue, see docs/gpio.md)"},
    {"gpio.fault_relay_offset", KeyType::integer, "-1", -1, 1023, nullptr,
     "GPIO line of the fault relay: energised = healthy, released on any fault or stop; -1 = none"},
    {"gpio.heartbeat_offset", KeyType::integer, "-1", -1, 1023, nullptr,
     "GPIO line of the heartbeat LED: blinks at 1 Hz (500 ms on, 500 ms off) while the main loop runs; -1 = none"},
    // Counter resets
    {"counters.midnight_reset", KeyType::boolean, "false", 0, 0, nullptr,
     "reset every count line's totals once a day at counters.reset_time (local time)"},
    {"counters.reset_time", KeyType::string, "00:00", 0, 0, "5", "local time of the daily reset, HH:MM (24 h)"},
};

std::span<const KeyDesc> io_keys() { return kIoKeys; }

}  // namespace hc::app
