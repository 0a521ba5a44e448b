// tests/unit/io/persist_test.cpp — A/B counter records: CRC, newest valid slot, corrupt and foreign records.
#include <gtest/gtest.h>

#include "fake/fake_backends.hpp"
#include "io/persist.hpp"

namespace {

using namespace hc::app::io;
using hc::app::LineTotals;

TEST(IoPersist, Crc32IsTheIeeeOne) {
  const std::uint8_t msg[] = {'1', '2', '3', '4', '5', '6', '7', '8', '9'};
  EXPECT_EQ(crc32_ieee(msg, 9), 0xCBF43926u);  // the standard check value (zlib.crc32)
}

TEST(IoPersist, SaveAlternatesSlotsAndLoadTakesTheNewest) {
  hc::drivers::FakeStorage st;
  CounterStore a(st);
  EXPECT_FALSE(a.load().found);
  LineTotals t[2] = {{10, 20}, {3, 4}};
  ASSERT_EQ(a.save(t, 2), hc::hal::Status::ok);
  t[0].in = 11;
  ASSERT_EQ(a.save(t, 2), hc::hal::Status::ok);
  EXPECT_EQ(st.records.size(), 2u);
  EXPECT_EQ(st.records["counters.a"].size(), kRecordBytes);
  CounterStore b(st);
  auto r = b.load();
  ASSERT_TRUE(r.found);
  EXPECT_EQ(r.corrupt, 0);
  EXPECT_EQ(r.record.seq, 2u);
  EXPECT_EQ(r.record.n_lines, 2);
  EXPECT_EQ(r.record.lines[0].in, 11u);
  EXPECT_EQ(r.record.lines[1].out, 4u);
  // The next save goes to the older slot (a) with seq 3.
  t[0].in = 12;
  ASSERT_EQ(b.save(t, 2), hc::hal::Status::ok);
  CounterRecord rec;
  ASSERT_EQ(decode_record(st.records["counters.a"].data(), kRecordBytes, rec), hc::hal::Status::ok);
  EXPECT_EQ(rec.seq, 3u);
  EXPECT_EQ(rec.lines[0].in, 12u);
}

TEST(IoPersist, CorruptNewestFallsBackOneInterval) {
  hc::drivers::FakeStorage st;
  CounterStore a(st);
  LineTotals t[1] = {{100, 50}};
  ASSERT_EQ(a.save(t, 1), hc::hal::Status::ok);  // slot a, seq 1
  t[0] = {105, 52};
  ASSERT_EQ(a.save(t, 1), hc::hal::Status::ok);  // slot b, seq 2
  st.records["counters.b"][14] ^= 0x40;           // a flipped bit in the newest record
  CounterStore b(st);
  auto r = b.load();
  ASSERT_TRUE(r.found);
  EXPECT_EQ(r.corrupt, 1);
  EXPECT_EQ(r.slot_status[1], hc::hal::Status::corrupt);
  EXPECT_EQ(r.record.seq, 1u);
  EXPECT_EQ(r.record.lines[0].in, 100u);  // one interval back, never below it
  // The next save overwrites the damaged slot with a sequence above both.
  t[0] = {106, 52};
  ASSERT_EQ(b.save(t, 1), hc::hal::Status::ok);
  CounterStore c(st);
  auto r2 = c.load();
  EXPECT_EQ(r2.corrupt, 0);
  EXPECT_EQ(r2.record.lines[0].in, 106u);
  EXPECT_EQ(r2.record.seq, 2u);
}

TEST(IoPersist, TruncatedOversizedAndForeignRecordsAreRejected) {
  hc::drivers::FakeStorage st;
  CounterStore a(st);
  LineTotals t[1] = {{7, 8}};
  ASSERT_EQ(a.save(t, 1), hc::hal::Status::ok);
  auto good = st.records["counters.a"];
  st.records["counters.b"] = std::vector<std::uint8_t>(good.begin(), good.begin() + 20);  // torn
  CounterStore b(st);
  auto r = b.load();
  EXPECT_TRUE(r.found);
  EXPECT_EQ(r.corrupt, 1);
  EXPECT_EQ(r.slot_status[1], hc::hal::Status::bad_format);
  st.records["counters.b"] = std::vector<std::uint8_t>(kRecordBytes + 100, 0xAA);  // too long
  EXPECT_EQ(CounterStore(st).load().slot_status[1], hc::hal::Status::bad_format);
  // A record with a valid CRC but another magic (a different file put there) is not trusted.
  std::vector<std::uint8_t> foreign = good;
  foreign[0] = 'X';
  const std::uint32_t crc = crc32_ieee(foreign.data(), kRecordBytes - 4);
  for (int i = 0; i < 4; ++i) foreign[kRecordBytes - 4 + i] = static_cast<std::uint8_t>(crc >> (8 * i));
  st.records["counters.a"] = foreign;
  auto r3 = CounterStore(st).load();
  EXPECT_FALSE(r3.found);
  EXPECT_EQ(r3.corrupt, 2);
}

TEST(IoPersist, FailedWriteKeepsTheSequence) {
  hc::drivers::FakeStorage st;
  CounterStore a(st);
  LineTotals t[1] = {{1, 1}};
  ASSERT_EQ(a.save(t, 1), hc::hal::Status::ok);
  st.fail_writes = true;
  EXPECT_EQ(a.save(t, 1), hc::hal::Status::io_error);
  EXPECT_EQ(a.seq(), 1u);
  st.fail_writes = false;
  ASSERT_EQ(a.save(t, 1), hc::hal::Status::ok);
  EXPECT_EQ(a.seq(), 2u);
  EXPECT_EQ(st.records.size(), 2u);
}

}  // namespace
