// firmware/assignment.hpp — optimal (minimum-cost) assignment, Hungarian method with potentials, fixed tables.
#pragma once
#include <cstdint>

namespace hc::fw {

// Forbidden pairs carry kNoAssignCost; a row that must be allowed to stay unassigned gets its own
// "dummy" column (the caller appends them), so a solution always exists.
inline constexpr std::int64_t kNoAssignCost = std::int64_t{1} << 40;

// Minimum total cost assignment of each of n rows to a distinct column of an n x m matrix,
// n <= m <= MaxCols, n <= MaxRows (O(n^2 m), Kuhn-Munkres with row/column potentials).
// cost is row-major with row stride MaxCols. Storage is inside the object: no allocation.
// Returns false (and assigns nothing) when n or m exceed the capacity or n > m.
template <int MaxRows, int MaxCols>
class Assignment {
 public:
  bool solve(const std::int64_t* cost, int n, int m, int* row_to_col) {
    if (n < 0 || m < 0 || n > MaxRows || m > MaxCols || n > m) return false;
    constexpr std::int64_t kInf = std::int64_t{1} << 62;
    for (int j = 0; j <= m; ++j) {
      v_[j] = 0;
      p_[j] = 0;
      way_[j] = 0;
    }
    for (int i = 0; i <= n; ++i) u_[i] = 0;
    for (int i = 1; i <= n; ++i) {
      p_[0] = i;
      int j0 = 0;
      for (int j = 0; j <= m; ++j) {
        minv_[j] = kInf;
        used_[j] = false;
      }
      do {
        used_[j0] = true;
        const int i0 = p_[j0];
        std::int64_t delta = kInf;
        int j1 = 0;
        const std::int64_t* row = cost + static_cast<long>(i0 - 1) * MaxCols;
        for (int j = 1; j <= m; ++j) {
          if (used_[j]) continue;
          const std::int64_t cur = row[j - 1] - u_[i0] - v_[j];
          if (cur < minv_[j]) {
            minv_[j] = cur;
            way_[j] = j0;
          }
          if (minv_[j] < delta) {
            delta = minv_[j];
            j1 = j;
          }
        }
        for (int j = 0; j <= m; ++j) {
          if (used_[j]) {
            u_[p_[j]] += delta;
            v_[j] -= delta;
          } else {
            minv_[j] -= delta;
          }
        }
        j0 = j1;
      } while (p_[j0] != 0);
      do {
        const int j1 = way_[j0];
        p_[j0] = p_[j1];
        j0 = j1;
      } while (j0 != 0);
    }
    for (int i = 0; i < n; ++i) row_to_col[i] = -1;
    for (int j = 1; j <= m; ++j)
      if (p_[j] != 0) row_to_col[p_[j] - 1] = j - 1;
    return true;
  }

 private:
  std::int64_t u_[MaxRows + 1] = {}, v_[MaxCols + 1] = {}, minv_[MaxCols + 1] = {};
  int p_[MaxCols + 1] = {}, way_[MaxCols + 1] = {};
  bool used_[MaxCols + 1] = {};
};

}  // namespace hc::fw
