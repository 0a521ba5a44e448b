// firmware/fixed.hpp — Q40.24 fixed-point scalar (int64 storage, 128-bit products) with saturating operations.
#pragma once
#include <cstdint>
#include <limits>

namespace hc::fw {

// Why Q40.24 and not Q16.16: the tracker keeps positions in mm (up to ~30,000) and covariances in
// mm^2 (up to ~1e8 at birth); Q16.16 tops out at 32,767 and resolves 1.5e-5, which is too coarse for
// gains (~1e-3 mm/px) and too small for variances. 24 fraction bits resolve 6e-8 and the 40 integer
// bits hold +-5.5e11, so nothing the tracker computes saturates in normal use; products go through
// a 128-bit intermediate. Every operation saturates to the int64 range instead of wrapping, and
// division by zero saturates toward the sign of the dividend (0/0 = 0).
struct Q24 {
  static constexpr int kFracBits = 24;
  static constexpr std::int64_t kOne = std::int64_t{1} << kFracBits;
  static constexpr std::int64_t kMax = std::numeric_limits<std::int64_t>::max();
  static constexpr std::int64_t kMin = std::numeric_limits<std::int64_t>::min();

  std::int64_t raw = 0;

  constexpr Q24() = default;
  static constexpr Q24 from_raw(std::int64_t r) {
    Q24 q;
    q.raw = r;
    return q;
  }
  // Integer constructor: exact, saturating (per-frame code uses this one).
  static constexpr Q24 from_int(std::int64_t v) {
    if (v > (kMax >> kFracBits)) return from_raw(kMax);
    if (v < (kMin >> kFracBits)) return from_raw(kMin);
    return from_raw(v * kOne);
  }
  // value = num / 2^frac_bits, e.g. a disparity in 1/16 px: from_fraction(d_q4, 4).
  static constexpr Q24 from_fraction(std::int64_t num, int frac_bits) {
    return frac_bits <= kFracBits ? from_raw(sat_shl(num, kFracBits - frac_bits))
                                  : from_raw(num >> (frac_bits - kFracBits));
  }
  // Configuration time only (floating point): rounds to nearest, saturates.
  static Q24 from_double(double v) {
    const double r = v * static_cast<double>(kOne);
    if (r >= 9.2e18) return from_raw(kMax);
    if (r <= -9.2e18) return from_raw(kMin);
    return from_raw(static_cast<std::int64_t>(r < 0 ? r - 0.5 : r + 0.5));
  }
  double to_double() const { return static_cast<double>(raw) / static_cast<double>(kOne); }  // tests, tools
  // Rounded to nearest integer (ties away from zero).
  constexpr std::int64_t round_int() const {
    if (raw >= 0) return raw > kMax - kOne / 2 ? (kMax >> kFracBits) : (raw + kOne / 2) >> kFracBits;
    return raw < kMin + kOne / 2 ? (kMin >> kFracBits) : -((-raw + kOne / 2) >> kFracBits);
  }

  static constexpr std::int64_t clamp128(__int128 v) {
    if (v > static_cast<__int128>(kMax)) return kMax;
    if (v < static_cast<__int128>(kMin)) return kMin;
    return static_cast<std::int64_t>(v);
  }
  static constexpr std::int64_t sat_shl(std::int64_t v, int s) { return clamp128(static_cast<__int128>(v) << s); }

  friend constexpr Q24 operator+(Q24 a, Q24 b) {
    return from_raw(clamp128(static_cast<__int128>(a.raw) + b.raw));
  }
  friend constexpr Q24 operator-(Q24 a, Q24 b) {
    return from_raw(clamp128(static_cast<__int128>(a.raw) - b.raw));
  }
  friend constexpr Q24 operator-(Q24 a) { return from_raw(a.raw == kMin ? kMax : -a.raw); }
  // Rounded to nearest.
  friend constexpr Q24 operator*(Q24 a, Q24 b) {
    const __int128 p = static_cast<__int128>(a.raw) * b.raw;
    const __int128 half = static_cast<__int128>(1) << (kFracBits - 1);
    return from_raw(clamp128(p >= 0 ? (p + half) >> kFracBits : -((-p + half) >> kFracBits)));
  }
  friend constexpr Q24 operator/(Q24 a, Q24 b) {
    if (b.raw == 0) return from_raw(a.raw > 0 ? kMax : (a.raw < 0 ? kMin : 0));
    const __int128 n = static_cast<__int128>(a.raw) << kFracBits;
    return from_raw(clamp128(n / b.raw));
  }
  Q24& operator+=(Q24 b) { return *this = *this + b; }
  Q24& operator-=(Q24 b) { return *this = *this - b; }
  Q24& operator*=(Q24 b) { return *this = *this * b; }
  friend constexpr bool operator<(Q24 a, Q24 b) { return a.raw < b.raw; }
  friend constexpr bool operator>(Q24 a, Q24 b) { return a.raw > b.raw; }
  friend constexpr bool operator<=(Q24 a, Q24 b) { return a.raw <= b.raw; }
  friend constexpr bool operator>=(Q24 a, Q24 b) { return a.raw >= b.raw; }
  friend constexpr bool operator==(Q24 a, Q24 b) { return a.raw == b.raw; }
  constexpr bool saturated() const { return raw == kMax || raw == kMin; }
};

// Scalar traits so that one EKF template serves the fixed-point firmware and a double reference.
template <typename S>
struct ScalarOps;

template <>
struct ScalarOps<Q24> {
  static constexpr Q24 from_int(std::int64_t v) { return Q24::from_int(v); }
  static constexpr Q24 from_fraction(std::int64_t n, int bits) { return Q24::from_fraction(n, bits); }
  static Q24 from_double(double v) { return Q24::from_double(v); }  // configuration time
  static constexpr Q24 zero() { return Q24{}; }
};

template <>
struct ScalarOps<double> {
  static constexpr double from_int(std::int64_t v) { return static_cast<double>(v); }
  static constexpr double from_fraction(std::int64_t n, int bits) {
    return static_cast<double>(n) / static_cast<double>(std::int64_t{1} << bits);
  }
  static double from_double(double v) { return v; }
  static constexpr double zero() { return 0.0; }
};

}  // namespace hc::fw
