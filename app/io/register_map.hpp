// app/io/register_map.hpp — the Modbus register map: Snapshot -> registers, request PDU -> response PDU (pure, no I/O).
#pragma once
#include <atomic>
#include <cstdint>

#include "state.hpp"

namespace hc::app::io {

// Modbus exception codes (Modbus Application Protocol v1.1b3, section 7).
enum class MbException : std::uint8_t {
  none = 0,
  illegal_function = 1,
  illegal_data_address = 2,
  illegal_data_value = 3,
  server_busy = 6,  // the appliance has not published its first state yet (starting) or is stopping
};

enum class WordOrder : std::uint8_t { high_first = 0, low_first = 1 };

inline constexpr std::uint16_t kMapVersion = 1;
inline constexpr int kMaxPduBytes = 253;  // function code + data

// Input registers (function 04), 0-based. Addresses 0..kInputCount-1 are readable; reserved
// addresses inside that range read 0; anything past it is an illegal data address.
namespace ir {
inline constexpr int kMapVersion = 0;
inline constexpr int kFirmwareVersion = 1;
inline constexpr int kStatus = 2;
inline constexpr int kUptime = 3;       // u32, s
inline constexpr int kFrames = 5;       // u32
inline constexpr int kFps = 7;          // x100
inline constexpr int kTracked = 8;
inline constexpr int kLines = 9;
inline constexpr int kZones = 10;
inline constexpr int kTrackRows = 11;   // rows used in the track table at 300
inline constexpr int kCameraFaults = 12;     // u32: camera timeouts + disconnects
inline constexpr int kFramesDropped = 14;    // u32
inline constexpr int kStorageErrors = 16;    // u32
inline constexpr int kPulsesLost = 18;       // u32: GPIO pulse queue overflows
inline constexpr int kModbusRefused = 20;    // u32: TCP clients refused (over the limit)
inline constexpr int kWordOrder = 22;        // 0 high word first, 1 low word first
inline constexpr int kMeasDropped = 23;      // u32: person candidates beyond the measurement table
inline constexpr int kTracksNotStarted = 25; // u32: new people not tracked (track table full)
inline constexpr int kBadCovariance = 27;    // u32: tracks dropped for a bad covariance
inline constexpr int kLabelOverflow = 29;    // u32: frames whose label or region table was full
inline constexpr int kModbusBadFrames = 31;  // u32: malformed, truncated or too slow Modbus requests (TCP + RTU)
inline constexpr int kModbusSlowReaders = 33;  // u32: TCP clients dropped for not taking their replies
inline constexpr int kModbusAcceptFailures = 35;  // u32: TCP accept() out of descriptors or memory
inline constexpr int kModbusIdleClosed = 37;      // u32: TCP clients disconnected after idle_timeout_s of silence
inline constexpr int kLineBase = 100;        // + 4*i: in (u32), + 4*i + 2: out (u32)
inline constexpr int kZoneBase = 200;        // + i: occupancy
inline constexpr int kTrackBase = 300;       // + 4*k: id (low 16 bits), x, y, z (int16, mm)
}  // namespace ir
inline constexpr int kInputCount = ir::kTrackBase + 4 * hc::cap::kMaxTracks;
static_assert(ir::kLineBase + 4 * hc::cap::kMaxLines <= ir::kZoneBase, "line block overlaps zones");
static_assert(ir::kZoneBase + hc::cap::kMaxZones <= ir::kTrackBase, "zone block overlaps tracks");
static_assert(kInputCount <= 65536, "map larger than the Modbus address space");

// Holding registers (03 read, 06/16 write).
namespace hr {
inline constexpr int kUnlock = 0;         // write the unlock code; reads 1 while unlocked
inline constexpr int kCommand = 1;        // write 1 = reset all counters, 2 = relearn background (unlocked only)
inline constexpr int kMidnightReset = 2;  // 0/1 (write: unlocked only)
inline constexpr int kResetMinute = 3;    // minutes after local midnight 0..1439 (write: unlocked only)
inline constexpr int kCount = 4;
}  // namespace hr
// Coils (01 read, 05/15 write).
namespace coil {
inline constexpr int kResetCounters = 0;  // write 1 = reset (unlocked only); reads 0
inline constexpr int kMidnightReset = 1;  // mirrors holding register 2
inline constexpr int kRelearn = 2;        // write 1 = relearn background (unlocked only); reads 0
inline constexpr int kCount = 3;
}  // namespace coil
inline constexpr int kDiscreteCount = 16;  // discrete inputs (02): bit i of the status register

inline constexpr std::uint64_t kUnlockWindowUs = 60u * 1000000u;  // an unlock lasts 60 s

struct RegisterMapConfig {
  std::uint16_t unlock_code = 0;  // 0 = writes disabled
  WordOrder word_order = WordOrder::high_first;
  bool midnight_reset = false;
  std::uint16_t reset_minute = 0;
};

// The requests a write raises; the vision thread (BuildingIo::after_frame) consumes them.
// Thread safety: process() may be called from several server threads at once (all shared state
// is atomic); take_*() from one consumer thread. Nothing here allocates.
class RegisterMap {
 public:
  void configure(const RegisterMapConfig& c);

  // Input register value at addr (0 <= addr < kInputCount) for this snapshot.
  std::uint16_t input_register(const Snapshot& s, int addr) const;

  // pdu = function code + data (no MBAP header, unit id or CRC). Writes the response PDU (a normal
  // response or function|0x80 + exception code) into rsp (>= kMaxPduBytes) and returns its length.
  int process(const std::uint8_t* pdu, int len, const Snapshot& s, std::uint64_t now_us, std::uint8_t* rsp);
  // The same, but also says which exception was returned (none for a normal response).
  MbException last_exception() const { return last_exception_.load(std::memory_order_relaxed); }

  bool take_reset_request() { return reset_requested_.exchange(false); }
  bool take_relearn_request() { return relearn_requested_.exchange(false); }
  bool midnight_reset() const { return midnight_reset_.load(); }
  std::uint16_t reset_minute() const { return reset_minute_.load(); }
  bool unlocked(std::uint64_t now_us) const { return now_us < unlocked_until_us_.load(); }
  WordOrder word_order() const { return word_order_; }
  std::uint32_t requests() const { return requests_.load(); }
  std::uint32_t exceptions() const { return exceptions_.load(); }

 private:
  // `unlock`: whether writes are allowed at this point of the request (updated by a write to kUnlock).
  MbException write_holding(int addr, std::uint16_t value, std::uint64_t now_us, bool apply, bool& unlock);
  MbException write_coil(int addr, bool on, std::uint64_t now_us, bool apply);
  int exception(std::uint8_t fc, MbException e, std::uint8_t* rsp);

  std::uint16_t unlock_code_ = 0;
  WordOrder word_order_ = WordOrder::high_first;
  std::atomic<bool> reset_requested_{false};
  std::atomic<bool> relearn_requested_{false};
  std::atomic<bool> midnight_reset_{false};
  std::atomic<std::uint16_t> reset_minute_{0};
  std::atomic<std::uint64_t> unlocked_until_us_{0};
  std::atomic<std::uint32_t> requests_{0};
  std::atomic<std::uint32_t> exceptions_{0};
  std::atomic<MbException> last_exception_{MbException::none};
};

// Modbus RTU CRC-16 (polynomial 0xA001 reflected, initial 0xFFFF); appended low byte first.
std::uint16_t crc16_modbus(const std::uint8_t* p, int n);

}  // namespace hc::app::io
