// tests/alloc/disparity_fill_alloc_test.cpp — the full-frame fill post-pass allocates nothing after init().
#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

#include "alloc_counter.hpp"
#include "firmware/disparity_fill.hpp"

namespace {

TEST(DisparityFillAlloc, ApplyAllocatesNothing) {
  constexpr int w = 320, h = 240;
  std::vector<std::uint16_t> d(static_cast<std::size_t>(w) * h);
  for (std::size_t i = 0; i < d.size(); ++i) d[i] = static_cast<std::uint16_t>((i * 2654435761u >> 7) % 5 == 0 ? 0 : 16 + i % 300);
  hc::fw::DisparityFill f;
  ASSERT_TRUE(f.init(w, h, hc::fw::DisparityFillParams{}));
  hc::test::arm_allocation_counter();
  for (int k = 0; k < 3; ++k) f.apply({d.data(), w, h, w, 1});
  EXPECT_EQ(hc::test::disarm_allocation_counter(), 0u);
}

}  // namespace
