// firmware/stereo_kernels.hpp — the block matcher's per-pixel kernels over blocks of 16 disparities (private to firmware/src).
#pragma once
#include <cstddef>
#include <cstdint>

namespace hc::fw {

inline constexpr int kLanes = 16;                    // disparities per block (one 256-bit vector of int16)
inline constexpr std::int16_t kInvalidCost = 0x7FFF;  // aggregated cost of a disparity that is not a candidate

// out[x * nb * kLanes + d] = popcount(cl[x] ^ rr[-x + d]) for x in [a, b], d < nb * kLanes
// (rr[-xr] is the right census at xr: the reversed row makes a pixel's candidates contiguous).
// A cost is at most 16: one byte (the ring of cost rows is half the size, so it stays in cache).
void hamming_cols(const std::uint16_t* cl, const std::uint16_t* rr, std::uint8_t* out, int a, int b, int nb);
// The same for an even nb with 512-bit vectors: call only where hc_cpu_has_v4() (front_vec.hpp).
void hamming_cols_v4(const std::uint16_t* cl, const std::uint16_t* rr, std::uint8_t* out, int a, int b, int nb);
// The same with the CPU's 16-bit popcount (AVX512-BITALG): call only where hc_cpu_has_bitalg().
void hamming_cols_bitalg(const std::uint16_t* cl, const std::uint16_t* rr, std::uint8_t* out, int a, int b, int nb);
bool hc_cpu_has_bitalg();
// Sparse census of pixels x0 .. x0 + n - 1 of a row (centre row c, rows r0..r3 at offsets -3, -1, 1,
// 3; all at least 3 pixels from the image border) in blocks of 32; returns how many were done
// (a multiple of 32: the caller does the rest). Bit 4 i + j: row i, column offset {-3, -1, 1, 3}[j].
int census_span(const std::uint8_t* r0, const std::uint8_t* r1, const std::uint8_t* r2, const std::uint8_t* r3,
                const std::uint8_t* c, int x0, int n, std::uint16_t* out);
// rinv[-xr] = 0 where right pixel xr is foreground (or there is no right mask, rm == nullptr), else
// kInvalidCost, for xr in [xr0, xr1].
void right_candidates(const std::uint8_t* rm, std::int16_t* rinv, int xr0, int xr1);
// dst[-i] = src[i], i < n (the right census row reversed).
void reverse_copy(const std::uint16_t* src, std::uint16_t* dst, int n);
// col[i] += in[i] - out[i], i < n.
void col_slide(std::int16_t* col, const std::uint8_t* in, const std::uint8_t* out, std::ptrdiff_t n);
// col[i] = sum over k < n_rows of rows[k][off + i], i < n.
void col_fresh(std::int16_t* col, const std::uint8_t* const* rows, int n_rows, std::ptrdiff_t off, std::ptrdiff_t n);

// One foreground span [x0, x1] of a row: window sums slide along x over the column sums; each
// left-foreground pixel gets winner, best non-adjacent cost, uniqueness, sub-pixel (out[x], 0 when
// rejected; bd[x] = winner or -1), and updates the right-to-left winner rc/rd[-xr] (-xr indexed,
// initialised by the caller) — the left-right check itself is the caller's, once the row is done.
struct SpanArgs {
  const std::int16_t* col = nullptr;        // column sums, [x * dp + d]
  const std::int16_t* rinv = nullptr;       // [-xr]: kInvalidCost where right pixel xr cannot match, else 0
  const std::int16_t* dinv_last = nullptr;  // last block: kInvalidCost at the padding lanes d >= nd
  const std::uint8_t* lm = nullptr;         // left mask row (255 = foreground), nullptr = all foreground
  std::int16_t* rc = nullptr;               // [-xr]: right-to-left best cost (more than 64 disparities)
  std::int16_t* rd = nullptr;               // [-xr]: its disparity, -1 none (more than 64 disparities)
  std::uint16_t* rk = nullptr;              // [-xr]: right-to-left best key (at most 64 disparities)
  std::int16_t* bd = nullptr;               // [x]
  std::uint16_t* out = nullptr;             // [x], disparity x 16
  int dp = 0, r = 0, nd = 0, uniq = 0;
  int x0 = 0, x1 = -1;
  // At most 64 disparities: [c0] for a winner's cost c0 < 1024, the key (T << 6) | 63 of the largest
  // second-best cost T with (T - c0) * 100 <= uniq * c0 (0 where c0 or T reaches kKeyCostCap).
  const std::uint16_t* reject_key = nullptr;
};
void match_span(const SpanArgs& a, int nb);

// At most 64 disparities (nb <= 4) the right-to-left winner is kept as 16-bit keys (cost << 6 | d,
// costs and invalid ones saturated at kKeyCostCap; 0xFFFF before any candidate): key_disparity()
// gives its disparity when exact, -2 when the cost saturated (the caller then recomputes it from
// the column sums, which also tells "no valid candidate").
inline constexpr int kKeyDispBits = 6;
inline constexpr int kKeyCostCap = 0xFFFF >> kKeyDispBits;  // 1023
inline int key_disparity(std::uint16_t key) {
  return (key >> kKeyDispBits) < kKeyCostCap ? (key & ((1 << kKeyDispBits) - 1)) : -2;
}
inline bool uses_keys(int nb) { return nb <= 4; }
// Left-right check of a span's pixels [a, b] on keys (call only where hc_cpu_has_v4()): out[x] is
// kept when right pixel x - bd[x] has its winner (key_disparity(rk[-xr])) within tol of bd[x]; a
// rejected pixel (bd -1) has out 0 already, so it may take any verdict (it reads rk[-x]). A pixel
// whose right key saturated keeps its output; returns whether there was one (the caller then
// decides those exactly). w: image width, dp: disparities per pixel (bounds of rk).
bool lr_check_keys_v4(const std::int16_t* bd, const std::uint16_t* rk, std::uint16_t* out, int a, int b, int tol,
                      int w, int dp);
// The reject_key table of SpanArgs for a uniqueness margin (kKeyCostCap + 1 entries).
inline void make_reject_keys(int uniq_pct, std::uint16_t* keys) {
  for (int c0 = 0; c0 <= kKeyCostCap; ++c0) {
    const int t = c0 * (100 + uniq_pct) / 100;  // the largest T with (T - c0) * 100 <= uniq * c0
    keys[c0] = static_cast<std::uint16_t>(c0 < kKeyCostCap && t < kKeyCostCap ? (t << kKeyDispBits) | ((1 << kKeyDispBits) - 1) : 0);
  }
}

}  // namespace hc::fw
