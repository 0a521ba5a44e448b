// app/io/register_map.cpp — Modbus request handling over the register map (functions 01-06, 15, 16).
#include "io/register_map.hpp"

#include "version.hpp"

namespace hc::app::io {
namespace {

constexpr std::uint8_t kFcReadCoils = 0x01;
constexpr std::uint8_t kFcReadDiscrete = 0x02;
constexpr std::uint8_t kFcReadHolding = 0x03;
constexpr std::uint8_t kFcReadInput = 0x04;
constexpr std::uint8_t kFcWriteCoil = 0x05;
constexpr std::uint8_t kFcWriteRegister = 0x06;
constexpr std::uint8_t kFcWriteCoils = 0x0F;
constexpr std::uint8_t kFcWriteRegisters = 0x10;

// Quantity limits of the specification (they keep a response inside one PDU).
constexpr int kMaxReadBits = 2000;
constexpr int kMaxReadRegisters = 125;
constexpr int kMaxWriteBits = 1968;
constexpr int kMaxWriteRegisters = 123;

std::uint16_t be16(const std::uint8_t* p) { return static_cast<std::uint16_t>((p[0] << 8) | p[1]); }
void put16(std::uint8_t* p, std::uint16_t v) {
  p[0] = static_cast<std::uint8_t>(v >> 8);
  p[1] = static_cast<std::uint8_t>(v & 0xFF);
}
std::uint16_t clamp_i16(std::int32_t v) {
  if (v > 32767) v = 32767;
  if (v < -32768) v = -32768;
  return static_cast<std::uint16_t>(static_cast<std::int16_t>(v));
}
// Register `half` (0 = first, 1 = second) of a 32-bit value in the configured word order.
std::uint16_t word_of(std::uint32_t v, int half, WordOrder order) {
  const bool high = (half == 0) == (order == WordOrder::high_first);
  return static_cast<std::uint16_t>(high ? v >> 16 : v & 0xFFFF);
}

}  // namespace

std::uint16_t crc16_modbus(const std::uint8_t* p, int n) {
  std::uint16_t crc = 0xFFFF;
  for (int i = 0; i < n; ++i) {
    crc ^= p[i];
    for (int b = 0; b < 8; ++b) crc = (crc & 1u) ? static_cast<std::uint16_t>((crc >> 1) ^ 0xA001u) : static_cast<std::uint16_t>(crc >> 1);
  }
  return crc;
}

void RegisterMap::configure(const RegisterMapConfig& c) {
  unlock_code_ = c.unlock_code;
  word_order_ = c.word_order;
  midnight_reset_.store(c.midnight_reset);
  reset_minute_.store(c.reset_minute);
}

std::uint16_t RegisterMap::input_register(const Snapshot& s, int addr) const {
  auto u32 = [&](int base, std::uint32_t v) -> std::uint16_t { return word_of(v, addr - base, word_order_); };
  const FaultCounters& f = s.faults;
  switch (addr) {
    case ir::kMapVersion: return kMapVersion;
    case ir::kFirmwareVersion: return static_cast<std::uint16_t>(hc::kVersionMajor * 256 + hc::kVersionMinor);
    case ir::kStatus: return s.status_bits;
    case ir::kUptime:
    case ir::kUptime + 1: return u32(ir::kUptime, s.uptime_s);
    case ir::kFrames:
    case ir::kFrames + 1: return u32(ir::kFrames, s.frames);
    case ir::kFps: return s.fps_x100;
    case ir::kTracked: return s.people_tracked;
    case ir::kLines: return s.n_lines;
    case ir::kZones: return s.n_zones;
    case ir::kTrackRows: return s.n_tracks;
    case ir::kCameraFaults:
    case ir::kCameraFaults + 1: return u32(ir::kCameraFaults, f.camera_timeouts + f.camera_disconnects);
    case ir::kFramesDropped:
    case ir::kFramesDropped + 1: return u32(ir::kFramesDropped, f.frames_dropped);
    case ir::kStorageErrors:
    case ir::kStorageErrors + 1: return u32(ir::kStorageErrors, f.storage_errors);
    case ir::kPulsesLost:
    case ir::kPulsesLost + 1: return u32(ir::kPulsesLost, f.gpio_queue_overflows);
    case ir::kModbusRefused:
    case ir::kModbusRefused + 1: return u32(ir::kModbusRefused, f.modbus_refused);
    case ir::kWordOrder: return static_cast<std::uint16_t>(word_order_);
    case ir::kMeasDropped:
    case ir::kMeasDropped + 1: return u32(ir::kMeasDropped, f.measurements_dropped);
    case ir::kTracksNotStarted:
    case ir::kTracksNotStarted + 1: return u32(ir::kTracksNotStarted, f.tracks_not_started);
    case ir::kBadCovariance:
    case ir::kBadCovariance + 1: return u32(ir::kBadCovariance, f.tracks_bad_covariance);
    case ir::kLabelOverflow:
    case ir::kLabelOverflow + 1: return u32(ir::kLabelOverflow, f.label_overflow_frames);
    case ir::kModbusBadFrames:
    case ir::kModbusBadFrames + 1: return u32(ir::kModbusBadFrames, f.modbus_bad_frames);
    case ir::kModbusSlowReaders:
    case ir::kModbusSlowReaders + 1: return u32(ir::kModbusSlowReaders, f.modbus_slow_readers);
    case ir::kModbusAcceptFailures:
    case ir::kModbusAcceptFailures + 1: return u32(ir::kModbusAcceptFailures, f.modbus_accept_failures);
    case ir::kModbusIdleClosed:
    case ir::kModbusIdleClosed + 1: return u32(ir::kModbusIdleClosed, f.modbus_idle_closed);
    default: break;
  }
  if (addr >= ir::kLineBase && addr < ir::kLineBase + 4 * hc::cap::kMaxLines) {
    const int i = (addr - ir::kLineBase) / 4;
    const int k = (addr - ir::kLineBase) % 4;
    const std::uint32_t v = k < 2 ? s.lines[i].in : s.lines[i].out;
    return word_of(v, k % 2, word_order_);
  }
  if (addr >= ir::kZoneBase && addr < ir::kZoneBase + hc::cap::kMaxZones) return s.zone_occupancy[addr - ir::kZoneBase];
  if (addr >= ir::kTrackBase && addr < kInputCount) {
    const int row = (addr - ir::kTrackBase) / 4;
    if (row >= s.n_tracks) return 0;
    const fw::TrackReport& t = s.tracks[row];
    switch ((addr - ir::kTrackBase) % 4) {
      case 0: return static_cast<std::uint16_t>(t.id & 0xFFFF);
      case 1: return clamp_i16(t.pos.x_mm);
      case 2: return clamp_i16(t.pos.y_mm);
      default: return clamp_i16(t.pos.z_mm);
    }
  }
  return 0;  // reserved
}

int RegisterMap::exception(std::uint8_t fc, MbException e, std::uint8_t* rsp) {
  exceptions_.fetch_add(1, std::memory_order_relaxed);
  last_exception_.store(e, std::memory_order_relaxed);
  rsp[0] = static_cast<std::uint8_t>(fc | 0x80);
  rsp[1] = static_cast<std::uint8_t>(e);
  return 2;
}

MbException RegisterMap::write_holding(int addr, std::uint16_t v, std::uint64_t now_us, bool apply, bool& unlock) {
  if (addr == hr::kUnlock) {
    if (unlock_code_ == 0 || v != unlock_code_) {
      unlocked_until_us_.store(0);  // a wrong code locks again at once
      unlock = false;
      return MbException::illegal_data_value;
    }
    unlock = true;
    if (apply) unlocked_until_us_.store(now_us + kUnlockWindowUs);
    return MbException::none;
  }
  if (!unlock) return MbException::illegal_data_value;  // locked: the value is not accepted now
  switch (addr) {
    case hr::kCommand:
      if (v != 1 && v != 2) return MbException::illegal_data_value;
      if (apply) (v == 1 ? reset_requested_ : relearn_requested_).store(true);
      return MbException::none;
    case hr::kMidnightReset:
      if (v > 1) return MbException::illegal_data_value;
      if (apply) midnight_reset_.store(v == 1);
      return MbException::none;
    case hr::kResetMinute:
      if (v >= 24 * 60) return MbException::illegal_data_value;
      if (apply) reset_minute_.store(v);
      return MbException::none;
    default: return MbException::illegal_data_address;
  }
}

MbException RegisterMap::write_coil(int addr, bool on, std::uint64_t now_us, bool apply) {
  if (!unlocked(now_us)) return MbException::illegal_data_value;
  switch (addr) {
    case coil::kResetCounters:
      if (apply && on) reset_requested_.store(true);
      return MbException::none;
    case coil::kMidnightReset:
      if (apply) midnight_reset_.store(on);
      return MbException::none;
    case coil::kRelearn:
      if (apply && on) relearn_requested_.store(true);
      return MbException::none;
    default: return MbException::illegal_data_address;
  }
}

int RegisterMap::process(const std::uint8_t* pdu, int len, const Snapshot& s, std::uint64_t now_us, std::uint8_t* rsp) {
  requests_.fetch_add(1, std::memory_order_relaxed);
  last_exception_.store(MbException::none, std::memory_order_relaxed);
  if (len < 1) return exception(0, MbException::illegal_function, rsp);
  const std::uint8_t fc = pdu[0];
  const bool known = fc == kFcReadCoils || fc == kFcReadDiscrete || fc == kFcReadHolding || fc == kFcReadInput ||
                     fc == kFcWriteCoil || fc == kFcWriteRegister || fc == kFcWriteCoils || fc == kFcWriteRegisters;
  if (!known) return exception(fc, MbException::illegal_function, rsp);
  if (len < 5) return exception(fc, MbException::illegal_data_value, rsp);  // truncated request
  // Before the first published snapshot every register would read 0: a BMS must not take that
  // for a counter reset, so the map answers "busy" (the master retries) until then.
  if (!(s.status_bits & kStatusRunning)) return exception(fc, MbException::server_busy, rsp);
  const int addr = be16(pdu + 1);
  const int qty = be16(pdu + 3);
  rsp[0] = fc;

  switch (fc) {
    case kFcReadCoils:
    case kFcReadDiscrete: {
      const int size = fc == kFcReadCoils ? coil::kCount : kDiscreteCount;
      if (qty < 1 || qty > kMaxReadBits) return exception(fc, MbException::illegal_data_value, rsp);
      if (addr + qty > size) return exception(fc, MbException::illegal_data_address, rsp);
      const int nbytes = (qty + 7) / 8;
      rsp[1] = static_cast<std::uint8_t>(nbytes);
      for (int i = 0; i < nbytes; ++i) rsp[2 + i] = 0;
      for (int i = 0; i < qty; ++i) {
        const int a = addr + i;
        bool bit = false;
        if (fc == kFcReadDiscrete) {
          bit = (s.status_bits >> a) & 1u;
        } else if (a == coil::kMidnightReset) {
          bit = midnight_reset_.load();
        }
        if (bit) rsp[2 + i / 8] = static_cast<std::uint8_t>(rsp[2 + i / 8] | (1u << (i % 8)));
      }
      return 2 + nbytes;
    }
    case kFcReadHolding:
    case kFcReadInput: {
      const int size = fc == kFcReadInput ? kInputCount : hr::kCount;
      if (qty < 1 || qty > kMaxReadRegisters) return exception(fc, MbException::illegal_data_value, rsp);
      if (addr + qty > size) return exception(fc, MbException::illegal_data_address, rsp);
      rsp[1] = static_cast<std::uint8_t>(2 * qty);
      for (int i = 0; i < qty; ++i) {
        const int a = addr + i;
        std::uint16_t v = 0;
        if (fc == kFcReadInput) {
          v = input_register(s, a);
        } else if (a == hr::kUnlock) {
          v = unlocked(now_us) ? 1 : 0;
        } else if (a == hr::kMidnightReset) {
          v = midnight_reset_.load() ? 1 : 0;
        } else if (a == hr::kResetMinute) {
          v = reset_minute_.load();
        }
        put16(rsp + 2 + 2 * i, v);
      }
      return 2 + 2 * qty;
    }
    case kFcWriteCoil: {
      if (qty != 0xFF00 && qty != 0x0000) return exception(fc, MbException::illegal_data_value, rsp);
      if (addr >= coil::kCount) return exception(fc, MbException::illegal_data_address, rsp);
      const MbException e = write_coil(addr, qty == 0xFF00, now_us, true);
      if (e != MbException::none) return exception(fc, e, rsp);
      for (int i = 1; i < 5; ++i) rsp[i] = pdu[i];  // echo
      return 5;
    }
    case kFcWriteRegister: {
      if (addr >= hr::kCount) return exception(fc, MbException::illegal_data_address, rsp);
      bool unlock = unlocked(now_us);
      const MbException e = write_holding(addr, static_cast<std::uint16_t>(qty), now_us, true, unlock);
      if (e != MbException::none) return exception(fc, e, rsp);
      for (int i = 1; i < 5; ++i) rsp[i] = pdu[i];
      return 5;
    }
    case kFcWriteCoils:
    case kFcWriteRegisters: {
      const bool regs = fc == kFcWriteRegisters;
      const int max_qty = regs ? kMaxWriteRegisters : kMaxWriteBits;
      const int want_bytes = regs ? 2 * qty : (qty + 7) / 8;
      if (qty < 1 || qty > max_qty || len < 6 || pdu[5] != want_bytes || len < 6 + want_bytes)
        return exception(fc, MbException::illegal_data_value, rsp);
      const int size = regs ? hr::kCount : coil::kCount;
      if (addr + qty > size) return exception(fc, MbException::illegal_data_address, rsp);
      const std::uint8_t* data = pdu + 6;
      // Validate every value first, so a rejected request changes nothing.
      // An unlock code written first in the same request unlocks the registers after it.
      for (int pass = 0; pass < 2; ++pass) {
        bool unlock = unlocked(now_us);
        for (int i = 0; i < qty; ++i) {
          const MbException e = regs ? write_holding(addr + i, be16(data + 2 * i), now_us, pass == 1, unlock)
                                     : write_coil(addr + i, (data[i / 8] >> (i % 8)) & 1u, now_us, pass == 1);
          if (e != MbException::none) return exception(fc, e, rsp);
        }
      }
      for (int i = 1; i < 5; ++i) rsp[i] = pdu[i];
      return 5;
    }
    default: return exception(fc, MbException::illegal_function, rsp);
  }
}

}  // namespace hc::app::io
