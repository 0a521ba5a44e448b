// firmware/src/disparity_fill.cpp — full-frame post-pass: truncated-search winners, median, speckles, background-side gap fill.
#include "firmware/disparity_fill.hpp"

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <new>

#include "firmware/capacity.hpp"

namespace hc::fw {

struct DisparityFill::State {
  int w = 0, h = 0;
  DisparityFillParams p;
  std::unique_ptr<std::uint32_t[]> queue;  // w * h: flood-fill queue; after a fill, the blob's pixels
  std::unique_ptr<std::uint8_t[]> seen;    // w * h: pixel already in a blob
  std::unique_ptr<std::uint16_t[]> copy;   // w * h: the input of the median
};

namespace {
constexpr int kMaxMedianRadius = 3;  // 7x7 = 49 values at most
}  // namespace

DisparityFill::DisparityFill() = default;
DisparityFill::~DisparityFill() = default;
DisparityFill::DisparityFill(DisparityFill&&) noexcept = default;
DisparityFill& DisparityFill::operator=(DisparityFill&&) noexcept = default;

bool DisparityFill::init(int width, int height, const DisparityFillParams& p) {
  if (width <= 0 || height <= 0 || width > hc::cap::kMaxWidth || height > hc::cap::kMaxHeight) return false;
  if (p.matcher_radius < 0 || p.matcher_max_disparity < 0 || p.speckle_max_px < 0 || p.speckle_diff_q4 < 0 || p.max_gap_px < 0 || p.median_radius < 0 ||
      p.median_radius > kMaxMedianRadius)
    return false;
  auto s = std::unique_ptr<State>(new (std::nothrow) State);
  if (!s) return false;
  s->w = width;
  s->h = height;
  s->p = p;
  if (p.speckle_max_px > 0) {
    const std::size_t n = static_cast<std::size_t>(width) * height;
    s->queue.reset(new (std::nothrow) std::uint32_t[n]);
    s->seen.reset(new (std::nothrow) std::uint8_t[n]);
    if (!s->queue || !s->seen) return false;
  }
  if (p.median_radius > 0) {
    s->copy.reset(new (std::nothrow) std::uint16_t[static_cast<std::size_t>(width) * height]);
    if (!s->copy) return false;
  }
  s_ = std::move(s);
  return true;
}

namespace {

// Fills the invalid runs of one line of n values, `step` elements apart. A run of at most max_gap_px
// between two valid neighbours takes the smaller (farther) of them: the same value where they agree
// (one surface), the background side at a depth edge (an occlusion); a run that touches an end of
// the line takes its one neighbour when `borders` is set. Returns the pixels filled.
std::uint32_t fill_line(std::uint16_t* v, int n, std::ptrdiff_t step, const DisparityFillParams& p) {
  std::uint32_t filled = 0;
  int last = -1;  // index of the last valid value, -1 none yet
  const auto fill = [&](int a, int b, std::uint16_t val) {
    for (int i = a; i <= b; ++i) v[i * step] = val;
    filled += static_cast<std::uint32_t>(b - a + 1);
  };
  for (int i = 0; i < n; ++i) {
    const std::uint16_t d = v[i * step];
    if (d == 0) continue;
    const int gap = i - last - 1;
    if (gap > 0) {
      if (last < 0) {
        if (p.borders) fill(0, i - 1, d);
      } else {
        if (gap <= p.max_gap_px) fill(last + 1, i - 1, std::min(v[last * step], d));
      }
    }
    last = i;
  }
  if (p.borders && last >= 0 && last < n - 1) fill(last + 1, n - 1, v[last * step]);
  return filled;
}

// Median of the valid values of the (2r+1)^2 window around each valid pixel of `in` (w x h, dense),
// written to out; invalid pixels stay invalid. Insertion into a sorted array of at most 49 values.
std::uint32_t median_valid(const std::uint16_t* in, int w, int h, int r, ImageView<std::uint16_t> out) {
  std::uint32_t changed = 0;
  std::uint16_t v[(2 * kMaxMedianRadius + 1) * (2 * kMaxMedianRadius + 1)];
  for (int y = 0; y < h; ++y) {
    const int y0 = std::max(0, y - r), y1 = std::min(h - 1, y + r);
    std::uint16_t* o = out.row(y);
    for (int x = 0; x < w; ++x) {
      const std::uint16_t c = in[static_cast<std::ptrdiff_t>(y) * w + x];
      if (c == 0) continue;
      const int x0 = std::max(0, x - r), x1 = std::min(w - 1, x + r);
      int n = 0;
      for (int yy = y0; yy <= y1; ++yy) {
        const std::uint16_t* row = in + static_cast<std::ptrdiff_t>(yy) * w;
        for (int xx = x0; xx <= x1; ++xx) {
          const std::uint16_t d = row[xx];
          if (d == 0) continue;
          int k = n++;
          for (; k > 0 && v[k - 1] > d; --k) v[k] = v[k - 1];
          v[k] = d;
        }
      }
      const std::uint16_t m = static_cast<std::uint16_t>((v[(n - 1) / 2] + v[n / 2] + 1) / 2);
      changed += m != c;
      o[x] = m;
    }
  }
  return changed;
}

}  // namespace

DisparityFill::Counts DisparityFill::apply(ImageView<std::uint16_t> disp) {
  Counts c;
  if (!s_ || !disp.valid() || disp.width != s_->w || disp.height != s_->h) return c;
  State& s = *s_;
  const int w = s.w, h = s.h;
  const DisparityFillParams& p = s.p;

  // 0. Winners at the border-truncated end of the search: columns x < r + max_d - 1 could only try
  //    d <= x - r.
  if (p.matcher_max_disparity > 0) {
    const int x_end = std::min(w, p.matcher_radius + p.matcher_max_disparity - 1);
    for (int y = 0; y < h; ++y) {
      std::uint16_t* row = disp.row(y);
      for (int x = 0; x < x_end; ++x)
        if (row[x] != 0 && (row[x] + 8) / 16 >= x - p.matcher_radius) {
          row[x] = 0;
          ++c.truncated_px;
        }
    }
  }

  // 1. Median of the valid values (from a copy: the window must see the input, not its own output).
  if (p.median_radius > 0) {
    for (int y = 0; y < h; ++y)
      std::memcpy(s.copy.get() + static_cast<std::ptrdiff_t>(y) * w, disp.row(y), static_cast<std::size_t>(w) * sizeof(std::uint16_t));
    c.median_px = median_valid(s.copy.get(), w, h, p.median_radius, disp);
  }

  // 2. Speckles: 4-connected blobs whose neighbours differ by at most speckle_diff_q4, breadth first;
  //    the queue ends up holding the whole blob, which is cleared when it is small.
  if (p.speckle_max_px > 0) {
    std::memset(s.seen.get(), 0, static_cast<std::size_t>(w) * h);
    std::uint32_t* q = s.queue.get();
    std::uint8_t* seen = s.seen.get();
    const auto at = [&](std::uint32_t i) -> std::uint16_t& { return disp.row(static_cast<int>(i / w))[i % w]; };
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const std::uint32_t i0 = static_cast<std::uint32_t>(y) * w + x;
        if (seen[i0] || disp.row(y)[x] == 0) continue;
        std::uint32_t head = 0, tail = 0;
        q[tail++] = i0;
        seen[i0] = 1;
        while (head < tail) {
          const std::uint32_t i = q[head++];
          const int d = at(i);
          const int px = static_cast<int>(i % w), py = static_cast<int>(i / w);
          const auto visit = [&](bool inside, std::uint32_t j) {
            if (!inside || seen[j]) return;
            const int dj = at(j);
            if (dj == 0 || std::abs(dj - d) > p.speckle_diff_q4) return;
            seen[j] = 1;
            q[tail++] = j;
          };
          visit(px > 0, i - 1);
          visit(px < w - 1, i + 1);
          visit(py > 0, i - w);
          visit(py < h - 1, i + w);
        }
        if (tail < static_cast<std::uint32_t>(p.speckle_max_px)) {
          for (std::uint32_t k = 0; k < tail; ++k) at(q[k]) = 0;
          c.speckle_px += tail;
        }
      }
  }

  // 3. Gaps along rows, then along columns.
  if (p.max_gap_px > 0 || p.borders) {
    for (int y = 0; y < h; ++y) c.filled_px += fill_line(disp.row(y), w, 1, p);
    if (p.vertical)
      for (int x = 0; x < w; ++x) c.filled_px += fill_line(disp.row(0) + x, h, disp.stride, p);
  }
  return c;
}

}  // namespace hc::fw
