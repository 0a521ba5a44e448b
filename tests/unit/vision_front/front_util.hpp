// tests/unit/vision_front/front_util.hpp — synthetic images for the vision front-end tests.
#pragma once
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "firmware/image.hpp"

namespace hc::test {

template <typename T>
struct Img {
  int w = 0, h = 0, c = 1;
  std::vector<T> px;
  Img() = default;
  Img(int w_, int h_, int c_ = 1, T fill = 0) : w(w_), h(h_), c(c_), px(static_cast<std::size_t>(w_) * h_ * c_, fill) {}
  T& at(int x, int y, int ch = 0) { return px[(static_cast<std::size_t>(y) * w + x) * c + ch]; }
  T at(int x, int y, int ch = 0) const { return px[(static_cast<std::size_t>(y) * w + x) * c + ch]; }
  fw::ImageView<T> view() { return {px.data(), w, h, w * c, c}; }
  fw::ImageView<const T> cview() const { return {px.data(), w, h, w * c, c}; }
};

// A smooth random texture T(u, v), u continuous: bilinear over a coarse random grid (cell 3 px),
// so a fractional shift is well defined.
class Texture {
 public:
  explicit Texture(unsigned seed, int cells_x = 400, int cells_y = 400) : cx_(cells_x), cy_(cells_y), g_(cells_x * cells_y) {
    std::mt19937 rng(seed);
    std::uniform_int_distribution<int> u(20, 235);
    for (auto& v : g_) v = static_cast<float>(u(rng));
  }
  std::uint8_t sample(double x, double y) const {
    const double gx = x / kCell + 1, gy = y / kCell + 1;
    const int ix = static_cast<int>(std::floor(gx)), iy = static_cast<int>(std::floor(gy));
    const double fx = gx - ix, fy = gy - iy;
    auto g = [&](int a, int b) { return g_[static_cast<std::size_t>(((b % cy_) + cy_) % cy_) * cx_ + ((a % cx_) + cx_) % cx_]; };
    const double v = (1 - fx) * (1 - fy) * g(ix, iy) + fx * (1 - fy) * g(ix + 1, iy) + (1 - fx) * fy * g(ix, iy + 1) +
                     fx * fy * g(ix + 1, iy + 1);
    return static_cast<std::uint8_t>(std::lround(v));
  }

 private:
  static constexpr double kCell = 3.0;
  int cx_, cy_;
  std::vector<float> g_;
};

}  // namespace hc::test
