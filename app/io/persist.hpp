// app/io/persist.hpp — counter totals that survive power loss: A/B records with a sequence number and a CRC-32.
#pragma once
#include <atomic>
#include <cstddef>
#include <cstdint>

#include "hal/storage.hpp"
#include "state.hpp"

namespace hc::app::io {

// Record layout (little-endian), kRecordBytes long:
//   0 magic "HCC1" | 4 u16 format version (1) | 6 u16 n_lines | 8 u32 sequence |
//   12 kMaxLines x (u32 in, u32 out) | last 4: CRC-32 (IEEE, as zlib.crc32) of everything before.
inline constexpr std::size_t kRecordBytes = 12 + 8 * hc::cap::kMaxLines + 4;
inline constexpr const char* kRecordNames[2] = {"counters.a", "counters.b"};

struct CounterRecord {
  std::uint32_t seq = 0;
  std::uint16_t n_lines = 0;
  LineTotals lines[hc::cap::kMaxLines];
};

std::uint32_t crc32_ieee(const std::uint8_t* p, std::size_t n);
void encode_record(const CounterRecord& r, std::uint8_t* out);  // writes kRecordBytes
// ok, or bad_format (wrong size/magic/version) or corrupt (CRC mismatch).
hal::Status decode_record(const std::uint8_t* p, std::size_t n, CounterRecord& r);

// Two slots written alternately, so a record damaged after it was written (bad flash, a bug)
// costs at most one persistence interval: the other slot is one interval older.
// Thread safety: one thread at a time (init on the starting thread, then the persist thread).
class CounterStore {
 public:
  explicit CounterStore(hal::Storage& storage) : storage_(storage) {}
  struct LoadResult {
    bool found = false;         // a valid record was read into `record`
    int corrupt = 0;            // slots present but unreadable or failing their CRC
    hal::Status slot_status[2] = {hal::Status::no_device, hal::Status::no_device};
    CounterRecord record;
  };
  // Reads both slots, keeps the valid one with the higher sequence number. Never allocates.
  LoadResult load();
  // Writes totals for n lines into the older slot with the next sequence number.
  hal::Status save(const LineTotals* lines, int n);
  std::uint32_t seq() const { return seq_; }

 private:
  hal::Storage& storage_;
  std::uint32_t seq_ = 0;
  int next_slot_ = 0;
};

}  // namespace hc::app::io
