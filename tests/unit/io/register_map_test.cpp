// tests/unit/io/register_map_test.cpp — Modbus register map: values, word order, exceptions, unlock and reset.
#include <gtest/gtest.h>

#include <vector>

#include "io/register_map.hpp"
#include "version.hpp"

namespace {

using hc::app::Snapshot;
using namespace hc::app::io;

struct Rsp {
  std::vector<std::uint8_t> b;
  std::uint16_t reg(int i) const { return static_cast<std::uint16_t>((b[2 + 2 * i] << 8) | b[3 + 2 * i]); }
  bool is_exception(MbException e) const { return b.size() == 2 && (b[0] & 0x80) && b[1] == static_cast<std::uint8_t>(e); }
};

Rsp call(RegisterMap& m, std::vector<std::uint8_t> pdu, const Snapshot& s, std::uint64_t now_us = 1000) {
  std::uint8_t out[kMaxPduBytes];
  const int n = m.process(pdu.data(), static_cast<int>(pdu.size()), s, now_us, out);
  return Rsp{std::vector<std::uint8_t>(out, out + n)};
}
std::vector<std::uint8_t> read(std::uint8_t fc, int addr, int qty) {
  return {fc, static_cast<std::uint8_t>(addr >> 8), static_cast<std::uint8_t>(addr), static_cast<std::uint8_t>(qty >> 8),
          static_cast<std::uint8_t>(qty)};
}
std::vector<std::uint8_t> write1(int addr, int value) { return read(0x06, addr, value); }

Snapshot sample() {
  Snapshot s;
  s.status_bits = hc::app::kStatusRunning | hc::app::kStatusBackgroundLearning;
  s.uptime_s = 0x00012345;
  s.frames = 0xABCDEF01;
  s.fps_x100 = 2997;
  s.people_tracked = 3;
  s.n_lines = 2;
  s.n_zones = 1;
  s.lines[0] = {70000, 5};
  s.lines[1] = {1, 0xFFFFFFFF};
  s.zone_occupancy[0] = 4;
  s.n_tracks = 2;
  s.tracks[0].id = 0x10007;
  s.tracks[0].pos = {-1200, 350, 40000};
  s.tracks[1].id = 9;
  s.tracks[1].pos = {10, -20, 2500};
  s.faults.modbus_refused = 2;
  s.faults.measurements_dropped = 0x00010002;
  s.faults.tracks_not_started = 7;
  s.faults.tracks_bad_covariance = 1;
  s.faults.label_overflow_frames = 0x12345678;
  s.faults.modbus_bad_frames = 0x00020003;
  s.faults.modbus_slow_readers = 4;
  s.faults.modbus_accept_failures = 5;
  s.faults.modbus_idle_closed = 0x00030004;
  return s;
}

TEST(IoRegisterMap, HeaderRegistersHighWordFirst) {
  RegisterMap m;
  m.configure({});
  const Snapshot s = sample();
  Rsp r = call(m, read(0x04, 0, 11), s);
  ASSERT_EQ(r.b.size(), 2u + 22u);
  EXPECT_EQ(r.b[0], 0x04);
  EXPECT_EQ(r.b[1], 22);
  EXPECT_EQ(r.reg(0), kMapVersion);
  EXPECT_EQ(r.reg(1), hc::kVersionMajor * 256 + hc::kVersionMinor);
  EXPECT_EQ(r.reg(2), 0x21);
  EXPECT_EQ(r.reg(3), 0x0001);
  EXPECT_EQ(r.reg(4), 0x2345);
  EXPECT_EQ(r.reg(5), 0xABCD);
  EXPECT_EQ(r.reg(6), 0xEF01);
  EXPECT_EQ(r.reg(7), 2997);
  EXPECT_EQ(r.reg(8), 3);
  EXPECT_EQ(r.reg(9), 2);
  EXPECT_EQ(r.reg(10), 1);
}

TEST(IoRegisterMap, VisionFaultCountersAfterTheWordOrder) {
  RegisterMap m;
  m.configure({});
  const Snapshot s = sample();
  Rsp r = call(m, read(0x04, 20, 20), s);
  ASSERT_EQ(r.b.size(), 2u + 40u);
  EXPECT_EQ((r.reg(0) << 16) | r.reg(1), 2) << "20-21 TCP clients refused, as before";
  EXPECT_EQ(r.reg(2), 0) << "22 word order";
  EXPECT_EQ(r.reg(3), 0x0001);
  EXPECT_EQ(r.reg(4), 0x0002) << "23-24 measurements dropped";
  EXPECT_EQ((r.reg(5) << 16) | r.reg(6), 7) << "25-26 new people not tracked";
  EXPECT_EQ((r.reg(7) << 16) | r.reg(8), 1) << "27-28 tracks dropped for a bad covariance";
  EXPECT_EQ(r.reg(9), 0x1234);
  EXPECT_EQ(r.reg(10), 0x5678) << "29-30 frames with the label table full";
  EXPECT_EQ(r.reg(11), 0x0002);
  EXPECT_EQ(r.reg(12), 0x0003) << "31-32 bad Modbus requests";
  EXPECT_EQ((r.reg(13) << 16) | r.reg(14), 4) << "33-34 Modbus TCP clients dropped for not reading";
  EXPECT_EQ((r.reg(15) << 16) | r.reg(16), 5) << "35-36 Modbus TCP accept failures";
  EXPECT_EQ(r.reg(17), 0x0003);
  EXPECT_EQ(r.reg(18), 0x0004) << "37-38 Modbus TCP clients disconnected for idleness";
  EXPECT_EQ(r.reg(19), 0) << "39 reserved";
}

TEST(IoRegisterMap, LinesZonesTracksAndLowWordFirst) {
  RegisterMap m;
  m.configure({});
  const Snapshot s = sample();
  Rsp r = call(m, read(0x04, 100, 8), s);
  EXPECT_EQ((r.reg(0) << 16) | r.reg(1), 70000);
  EXPECT_EQ((r.reg(2) << 16) | r.reg(3), 5);
  EXPECT_EQ(r.reg(4) << 16 | r.reg(5), 1);
  EXPECT_EQ(static_cast<std::uint32_t>(r.reg(6)) << 16 | r.reg(7), 0xFFFFFFFFu);
  EXPECT_EQ(call(m, read(0x04, 200, 1), s).reg(0), 4);
  Rsp t = call(m, read(0x04, 300, 12), s);
  EXPECT_EQ(t.reg(0), 0x0007);  // low 16 bits of the id
  EXPECT_EQ(static_cast<std::int16_t>(t.reg(1)), -1200);
  EXPECT_EQ(static_cast<std::int16_t>(t.reg(2)), 350);
  EXPECT_EQ(static_cast<std::int16_t>(t.reg(3)), 32767);  // 40 m clamps to the int16 range
  EXPECT_EQ(t.reg(4), 9);
  EXPECT_EQ(static_cast<std::int16_t>(t.reg(6)), -20);
  EXPECT_EQ(t.reg(8), 0);  // unused row
  EXPECT_EQ(call(m, read(0x04, 11, 1), s).reg(0), 2);
  EXPECT_EQ(call(m, read(0x04, 20, 2), s).reg(1), 2);  // refused clients, u32 low word

  RegisterMapConfig c;
  c.word_order = WordOrder::low_first;
  m.configure(c);
  r = call(m, read(0x04, 100, 2), s);
  EXPECT_EQ(r.reg(0), 70000 & 0xFFFF);
  EXPECT_EQ(r.reg(1), 70000 >> 16);
  EXPECT_EQ(call(m, read(0x04, 22, 1), s).reg(0), 1);
}

TEST(IoRegisterMap, Exceptions) {
  RegisterMap m;
  m.configure({});
  const Snapshot s = sample();
  EXPECT_TRUE(call(m, {0x2B, 0x0E, 0x01, 0x00}, s).is_exception(MbException::illegal_function));
  EXPECT_TRUE(call(m, {0x08, 0, 0, 0, 0}, s).is_exception(MbException::illegal_function));
  EXPECT_TRUE(call(m, {0x17, 0, 0, 0, 1, 0, 0, 0, 1, 2, 0, 0}, s).is_exception(MbException::illegal_function));
  EXPECT_EQ(call(m, {0x2B}, s).b[0], 0x2B | 0x80);
  // The last input register is readable, one past it is not; a range that runs past the end neither.
  EXPECT_EQ(call(m, read(0x04, kInputCount - 1, 1), s).b[0], 0x04);
  EXPECT_TRUE(call(m, read(0x04, kInputCount, 1), s).is_exception(MbException::illegal_data_address));
  EXPECT_TRUE(call(m, read(0x04, kInputCount - 10, 11), s).is_exception(MbException::illegal_data_address));
  EXPECT_TRUE(call(m, read(0x04, 0xFFFF, 1), s).is_exception(MbException::illegal_data_address));
  EXPECT_TRUE(call(m, read(0x03, 3, 2), s).is_exception(MbException::illegal_data_address));
  EXPECT_TRUE(call(m, read(0x01, 2, 2), s).is_exception(MbException::illegal_data_address));
  EXPECT_TRUE(call(m, read(0x02, 0, 17), s).is_exception(MbException::illegal_data_address));
  // Quantity 0 or above 125 registers: illegal data value.
  EXPECT_TRUE(call(m, read(0x04, 0, 0), s).is_exception(MbException::illegal_data_value));
  EXPECT_TRUE(call(m, read(0x04, 0, 126), s).is_exception(MbException::illegal_data_value));
  EXPECT_EQ(call(m, read(0x04, 0, 125), s).b.size(), 2u + 250u);
  EXPECT_TRUE(call(m, {0x04, 0, 0}, s).is_exception(MbException::illegal_data_value));  // truncated
  // Input registers are read-only: writing them addresses nothing.
  EXPECT_TRUE(call(m, write1(10, 1), s).is_exception(MbException::illegal_data_address));
  EXPECT_TRUE(call(m, read(0x05, 0, 0x1234), s).is_exception(MbException::illegal_data_value));  // coil value
  EXPECT_GE(m.exceptions(), 15u);
}

TEST(IoRegisterMap, BusyUntilTheFirstSnapshot) {
  RegisterMap m;
  m.configure({});
  Snapshot none;  // what Appliance::snapshot() returns before its first publish
  EXPECT_TRUE(call(m, read(0x04, 100, 4), none).is_exception(MbException::server_busy));
  EXPECT_EQ(call(m, read(0x04, 100, 4), sample()).b[0], 0x04);
}

TEST(IoRegisterMap, DiscreteInputsMirrorStatusBits) {
  RegisterMap m;
  m.configure({});
  Rsp r = call(m, read(0x02, 0, 16), sample());
  ASSERT_EQ(r.b.size(), 4u);
  EXPECT_EQ(r.b[2], 0x21);
  EXPECT_EQ(r.b[3], 0x00);
}

TEST(IoRegisterMap, ResetNeedsTheUnlockCode) {
  RegisterMap m;
  RegisterMapConfig c;
  c.unlock_code = 4321;
  m.configure(c);
  const Snapshot s = sample();
  // Locked: the command is refused and nothing is requested.
  EXPECT_TRUE(call(m, write1(hr::kCommand, 1), s).is_exception(MbException::illegal_data_value));
  EXPECT_TRUE(call(m, read(0x05, coil::kResetCounters, 0xFF00), s).is_exception(MbException::illegal_data_value));
  EXPECT_FALSE(m.take_reset_request());
  // Wrong code: refused, stays locked.
  EXPECT_TRUE(call(m, write1(hr::kUnlock, 1111), s).is_exception(MbException::illegal_data_value));
  EXPECT_EQ(call(m, read(0x03, hr::kUnlock, 1), s).reg(0), 0);
  // Right code: unlocked for 60 s.
  Rsp ok = call(m, write1(hr::kUnlock, 4321), s, 1000);
  EXPECT_EQ(ok.b, (std::vector<std::uint8_t>{0x06, 0, 0, 0x10, 0xE1}));
  EXPECT_EQ(call(m, read(0x03, hr::kUnlock, 1), s, 2000).reg(0), 1);
  EXPECT_EQ(call(m, write1(hr::kCommand, 1), s, 2000).b[0], 0x06);
  EXPECT_TRUE(m.take_reset_request());
  EXPECT_FALSE(m.take_reset_request());  // consumed once
  EXPECT_TRUE(call(m, write1(hr::kCommand, 7), s, 3000).is_exception(MbException::illegal_data_value));
  EXPECT_EQ(call(m, write1(hr::kCommand, 2), s, 3000).b[0], 0x06);
  EXPECT_TRUE(m.take_relearn_request());
  // Settings: midnight reset and its time; out-of-range values refused.
  EXPECT_EQ(call(m, write1(hr::kResetMinute, 90), s, 4000).b[0], 0x06);
  EXPECT_TRUE(call(m, write1(hr::kResetMinute, 1440), s, 4000).is_exception(MbException::illegal_data_value));
  EXPECT_TRUE(call(m, write1(hr::kMidnightReset, 2), s, 4000).is_exception(MbException::illegal_data_value));
  EXPECT_EQ(call(m, read(0x05, coil::kMidnightReset, 0xFF00), s, 4000).b[0], 0x05);
  EXPECT_TRUE(m.midnight_reset());
  EXPECT_EQ(m.reset_minute(), 90);
  Rsp h = call(m, read(0x03, 0, 4), s, 4000);
  EXPECT_EQ(h.reg(2), 1);
  EXPECT_EQ(h.reg(3), 90);
  Rsp coils = call(m, read(0x01, 0, 3), s, 4000);
  EXPECT_EQ(coils.b[2], 0x02);
  // After the window the lock is back.
  EXPECT_TRUE(call(m, write1(hr::kCommand, 1), s, 1000 + kUnlockWindowUs).is_exception(MbException::illegal_data_value));
  EXPECT_FALSE(m.take_reset_request());
}

TEST(IoRegisterMap, UnlockAndResetInOneMultipleWrite) {
  RegisterMap m;
  RegisterMapConfig c;
  c.unlock_code = 4321;
  m.configure(c);
  const Snapshot s = sample();
  // FC16: registers 0..1 = code, command 1.
  Rsp r = call(m, {0x10, 0, 0, 0, 2, 4, 0x10, 0xE1, 0, 1}, s);
  EXPECT_EQ(r.b, (std::vector<std::uint8_t>{0x10, 0, 0, 0, 2}));
  EXPECT_TRUE(m.take_reset_request());
  // Byte count that disagrees with the quantity: illegal data value, nothing applied.
  EXPECT_TRUE(call(m, {0x10, 0, 2, 0, 2, 3, 0, 1, 0}, s).is_exception(MbException::illegal_data_value));
  // One bad value in a multiple write: nothing applied.
  EXPECT_TRUE(call(m, {0x10, 0, 2, 0, 2, 4, 0, 1, 0x10, 0}, s).is_exception(MbException::illegal_data_value));
  EXPECT_FALSE(m.midnight_reset());
  // Writes disabled entirely with unlock code 0.
  RegisterMap off;
  off.configure({});
  EXPECT_TRUE(call(off, write1(hr::kUnlock, 0), s).is_exception(MbException::illegal_data_value));
}

TEST(IoRegisterMap, Crc16MatchesTheSpecificationExample) {
  // Modbus over serial line v1.02, 6.2.2: 02 07 -> CRC 0x1241 (sent 41 12).
  const std::uint8_t msg[] = {0x02, 0x07};
  EXPECT_EQ(crc16_modbus(msg, 2), 0x1241);
}

}  // namespace
