// firmware/mask_scan.hpp — find foreground (255) labels in a mask row eight bytes at a time.
#pragma once
#include <cstdint>
#include <cstring>

#include "firmware/shadow.hpp"

namespace hc::fw {

// Does any byte of the word equal kLabelForeground (0xFF)? (Such a byte is a zero byte of ~v.)
inline bool word_has_foreground(std::uint64_t v) {
  const std::uint64_t t = ~v;
  return ((t - 0x0101010101010101ull) & ~t & 0x8080808080808080ull) != 0;
}
inline std::uint64_t load_word(const std::uint8_t* p) {
  std::uint64_t v;
  std::memcpy(&v, p, sizeof v);
  return v;
}

// Bit k of the result: byte k of the word is kLabelForeground (exact per byte, unlike the test above
// whose borrow can spill into higher bytes).
inline unsigned foreground_bits8(std::uint64_t v) {
  const std::uint64_t t = ~v;  // a foreground byte is a zero byte here
  const std::uint64_t z = ~(((t & 0x7F7F7F7F7F7F7F7Full) + 0x7F7F7F7F7F7F7F7Full) | t | 0x7F7F7F7F7F7F7F7Full);
  return static_cast<unsigned>(((z >> 7) * 0x0102040810204080ull) >> 56);  // the eight 0x80 flags gathered
}

// First x in [lo, hi] with a foreground label, hi + 1 when none.
inline int first_foreground(const std::uint8_t* m, int lo, int hi) {
  int x = lo;
  while (x + 8 <= hi + 1 && !word_has_foreground(load_word(m + x))) x += 8;
  while (x <= hi && m[x] != kLabelForeground) ++x;
  return x;
}
// Last x in [lo, hi] with a foreground label, lo - 1 when none.
inline int last_foreground(const std::uint8_t* m, int lo, int hi) {
  int x = hi;
  while (x - 7 >= lo && !word_has_foreground(load_word(m + x - 7))) x -= 8;
  while (x >= lo && m[x] != kLabelForeground) --x;
  return x;
}
// First x in [lo, hi] whose label is not foreground, hi + 1 when none.
inline int first_not_foreground(const std::uint8_t* m, int lo, int hi) {
  int x = lo;
  while (x + 8 <= hi + 1 && load_word(m + x) == ~std::uint64_t{0}) x += 8;
  while (x <= hi && m[x] == kLabelForeground) ++x;
  return x;
}

}  // namespace hc::fw
