// app/io/persist.cpp — encoding, CRC and A/B slot selection of the persisted counter totals.
#include "io/persist.hpp"

namespace hc::app::io {
namespace {

constexpr std::uint8_t kMagic[4] = {'H', 'C', 'C', '1'};
constexpr std::uint16_t kFormatVersion = 1;

void put16(std::uint8_t* p, std::uint16_t v) {
  p[0] = static_cast<std::uint8_t>(v);
  p[1] = static_cast<std::uint8_t>(v >> 8);
}
void put32(std::uint8_t* p, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<std::uint8_t>(v >> (8 * i));
}
std::uint16_t get16(const std::uint8_t* p) { return static_cast<std::uint16_t>(p[0] | (p[1] << 8)); }
std::uint32_t get32(const std::uint8_t* p) {
  return static_cast<std::uint32_t>(p[0]) | (static_cast<std::uint32_t>(p[1]) << 8) |
         (static_cast<std::uint32_t>(p[2]) << 16) | (static_cast<std::uint32_t>(p[3]) << 24);
}

}  // namespace

std::uint32_t crc32_ieee(const std::uint8_t* p, std::size_t n) {
  std::uint32_t crc = 0xFFFFFFFFu;
  for (std::size_t i = 0; i < n; ++i) {
    crc ^= p[i];
    for (int b = 0; b < 8; ++b) crc = (crc & 1u) ? (crc >> 1) ^ 0xEDB88320u : crc >> 1;
  }
  return ~crc;
}

void encode_record(const CounterRecord& r, std::uint8_t* out) {
  for (int i = 0; i < 4; ++i) out[i] = kMagic[i];
  put16(out + 4, kFormatVersion);
  put16(out + 6, r.n_lines);
  put32(out + 8, r.seq);
  for (int i = 0; i < hc::cap::kMaxLines; ++i) {
    put32(out + 12 + 8 * i, r.lines[i].in);
    put32(out + 16 + 8 * i, r.lines[i].out);
  }
  put32(out + kRecordBytes - 4, crc32_ieee(out, kRecordBytes - 4));
}

hal::Status decode_record(const std::uint8_t* p, std::size_t n, CounterRecord& r) {
  if (n != kRecordBytes) return hal::Status::bad_format;
  if (crc32_ieee(p, kRecordBytes - 4) != get32(p + kRecordBytes - 4)) return hal::Status::corrupt;
  for (int i = 0; i < 4; ++i) {
    if (p[i] != kMagic[i]) return hal::Status::bad_format;
  }
  if (get16(p + 4) != kFormatVersion) return hal::Status::bad_format;
  r.n_lines = get16(p + 6);
  if (r.n_lines > hc::cap::kMaxLines) return hal::Status::bad_format;
  r.seq = get32(p + 8);
  for (int i = 0; i < hc::cap::kMaxLines; ++i) {
    r.lines[i].in = get32(p + 12 + 8 * i);
    r.lines[i].out = get32(p + 16 + 8 * i);
  }
  return hal::Status::ok;
}

CounterStore::LoadResult CounterStore::load() {
  LoadResult res;
  std::uint8_t buf[kRecordBytes + 1];  // one spare byte: a longer file is detected, not truncated
  int newest = -1;
  for (int slot = 0; slot < 2; ++slot) {
    std::size_t n = 0;
    hal::Status s = storage_.read_record(kRecordNames[slot], buf, sizeof buf, n);
    CounterRecord rec;
    if (s == hal::Status::ok) s = decode_record(buf, n, rec);
    if (s == hal::Status::no_space) s = hal::Status::bad_format;
    res.slot_status[slot] = s;
    if (s == hal::Status::no_device) continue;
    if (s != hal::Status::ok) {
      ++res.corrupt;
      continue;
    }
    if (!res.found || rec.seq > res.record.seq) {
      res.record = rec;
      res.found = true;
      newest = slot;
    }
  }
  seq_ = res.found ? res.record.seq : 0;
  next_slot_ = newest < 0 ? 0 : 1 - newest;
  return res;
}

hal::Status CounterStore::save(const LineTotals* lines, int n) {
  CounterRecord r;
  r.seq = seq_ + 1;
  r.n_lines = static_cast<std::uint16_t>(n < 0 ? 0 : (n > hc::cap::kMaxLines ? hc::cap::kMaxLines : n));
  for (int i = 0; i < r.n_lines; ++i) r.lines[i] = lines[i];
  std::uint8_t buf[kRecordBytes];
  encode_record(r, buf);
  const hal::Status s = storage_.write_record(kRecordNames[next_slot_], buf, sizeof buf);
  if (s == hal::Status::ok) {
    seq_ = r.seq;
    next_slot_ = 1 - next_slot_;
  }
  return s;
}

}  // namespace hc::app::io
