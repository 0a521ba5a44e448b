// tests/fuzz/fuzz_register_map.cpp — arbitrary Modbus request PDUs (any function, address, count, values) against the register map.
// Input: byte 0 options (bit 0: unlock code 4321, else writes disabled; bit 1: low word first;
// bit 2: midnight reset on; bit 3: not yet running), byte 1: track rows in the snapshot; then
// requests, each [length][time step, 0.5 s units][length bytes of PDU]. Each PDU is copied to a
// buffer of exactly its length and the response goes to one of exactly kMaxPduBytes, so any read
// or write past either is caught. Invariants: the response is a well-formed normal or exception
// response of the request's function; a rejected request changes nothing; nothing is written
// while locked (a write is accepted only inside an unlock window, or after the right code earlier
// in the same function-16 request); with no unlock code nothing is ever written.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>

#include "io/register_map.hpp"

namespace {

using namespace hc::app::io;

constexpr std::uint16_t kCode = 4321;

[[noreturn]] void fail(const char* what, const std::uint8_t* pdu, int len) {
  std::fprintf(stderr, "fuzz_register_map: %s; request:", what);
  for (int i = 0; i < len; ++i) std::fprintf(stderr, " %02x", pdu[i]);
  std::fprintf(stderr, "\n");
  std::abort();
}

hc::app::Snapshot make_snapshot(std::uint8_t opt, std::uint8_t rows) {
  hc::app::Snapshot s;
  s.status_bits = static_cast<std::uint16_t>(((opt & 8) ? 0 : hc::app::kStatusRunning) | 0xFFC0u);
  s.uptime_s = 0x01020304;
  s.frames = 0xFFFFFFFF;
  s.fps_x100 = 2997;
  s.people_tracked = 0xFFFF;
  s.n_lines = hc::cap::kMaxLines;
  s.n_zones = hc::cap::kMaxZones;
  for (int i = 0; i < hc::cap::kMaxLines; ++i) s.lines[i] = {0x80000000u + static_cast<std::uint32_t>(i), 0xFFFFFFFFu};
  for (int i = 0; i < hc::cap::kMaxZones; ++i) s.zone_occupancy[i] = static_cast<std::uint16_t>(0xFFF0 + i);
  s.n_tracks = static_cast<std::uint16_t>(rows % (hc::cap::kMaxTracks + 1));
  for (int k = 0; k < hc::cap::kMaxTracks; ++k) {
    s.tracks[k].id = 0xFFFF0000u + static_cast<std::uint32_t>(k);
    s.tracks[k].pos = {k % 2 ? INT32_MIN : INT32_MAX, -40000 + k, 40000 - k};
  }
  s.faults.camera_timeouts = 0xFFFFFFFF;
  s.faults.camera_disconnects = 2;  // the sum wraps
  return s;
}

std::uint16_t be16(const std::uint8_t* p) { return static_cast<std::uint16_t>((p[0] << 8) | p[1]); }

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 2) return 0;
  const std::uint8_t opt = data[0];
  RegisterMap m;
  RegisterMapConfig rc;
  rc.unlock_code = (opt & 1) ? kCode : 0;
  rc.word_order = (opt & 2) ? WordOrder::low_first : WordOrder::high_first;
  rc.midnight_reset = (opt & 4) != 0;
  rc.reset_minute = 90;
  m.configure(rc);
  const hc::app::Snapshot snap = make_snapshot(opt, data[1]);
  std::uint64_t now = 1000;
  auto rsp = std::make_unique<std::uint8_t[]>(kMaxPduBytes);

  std::size_t pos = 2;
  while (pos + 2 <= size) {
    const int len = data[pos];
    now += static_cast<std::uint64_t>(data[pos + 1]) * 500000u;
    pos += 2;
    if (pos + static_cast<std::size_t>(len) > size) break;
    auto pdu = std::make_unique<std::uint8_t[]>(static_cast<std::size_t>(len));
    if (len > 0) std::memcpy(pdu.get(), data + pos, static_cast<std::size_t>(len));
    pos += static_cast<std::size_t>(len);

    const bool was_unlocked = m.unlocked(now);
    const bool midnight_before = m.midnight_reset();
    const std::uint16_t minute_before = m.reset_minute();
    const std::uint32_t exceptions_before = m.exceptions();
    const int n = m.process(pdu.get(), len, snap, now, rsp.get());
    const bool reset = m.take_reset_request();
    const bool relearn = m.take_relearn_request();
    const bool changed = reset || relearn || m.midnight_reset() != midnight_before || m.reset_minute() != minute_before;

    if (n < 2 || n > kMaxPduBytes) fail("response length out of range", pdu.get(), len);
    const std::uint8_t fc = len > 0 ? pdu[0] : 0;
    const bool is_exception = (rsp[0] & 0x80) != 0;
    if (is_exception) {
      if (n != 2 || rsp[0] != (fc | 0x80) || rsp[1] == 0 || rsp[1] != static_cast<std::uint8_t>(m.last_exception()))
        fail("malformed exception response", pdu.get(), len);
      if (m.exceptions() != exceptions_before + 1) fail("exception not counted", pdu.get(), len);
      if (changed) fail("a rejected request changed state", pdu.get(), len);
      continue;
    }
    if (rsp[0] != fc || m.last_exception() != MbException::none) fail("normal response of another function", pdu.get(), len);
    if (!(snap.status_bits & hc::app::kStatusRunning)) fail("answered before the first snapshot", pdu.get(), len);
    const int qty = be16(pdu.get() + 3);
    switch (fc) {
      case 0x01:
      case 0x02:
        if (rsp[1] != (qty + 7) / 8 || n != 2 + rsp[1]) fail("bit read of the wrong length", pdu.get(), len);
        if (changed) fail("a read changed state", pdu.get(), len);
        break;
      case 0x03:
      case 0x04:
        if (rsp[1] != 2 * qty || n != 2 + rsp[1]) fail("register read of the wrong length", pdu.get(), len);
        if (changed) fail("a read changed state", pdu.get(), len);
        break;
      case 0x05:
      case 0x06:
      case 0x0F:
      case 0x10: {
        if (n != 5 || std::memcmp(rsp.get() + 1, pdu.get() + 1, 4) != 0) fail("write response is not the echo", pdu.get(), len);
        if (rc.unlock_code == 0) fail("a write was accepted with writes disabled", pdu.get(), len);
        const int addr = be16(pdu.get() + 1);
        // Function 16 starting at holding 0 unlocks itself with the right code as its first value.
        const bool self_unlock = fc == 0x10 && addr == hr::kUnlock && len >= 8 && be16(pdu.get() + 6) == kCode;
        const bool unlock_only = (fc == 0x06 && addr == hr::kUnlock) || (fc == 0x10 && addr == hr::kUnlock && qty == 1);
        if (!was_unlocked && !self_unlock && !unlock_only) fail("a write was accepted while locked", pdu.get(), len);
        if (unlock_only && !m.unlocked(now)) fail("the unlock code was accepted but did not unlock", pdu.get(), len);
        break;
      }
      default: fail("normal response to an unknown function", pdu.get(), len);
    }
  }
  return 0;
}
