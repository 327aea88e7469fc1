// Pixel counting for the figure tests.
#pragma once

#include <algorithm>
#include <cstdlib>

#include "render/image.hpp"
#include "render/plplot_figure.hpp"

namespace poltrack::test {

// Pixels of `img` within `tol` (per channel) of `c` in [x0, x1) × [y0, y1).
inline long count_color(const render::Image& img, render::PlColor c, int tol, int x0 = 0, int y0 = 0, int x1 = -1,
                        int y1 = -1) {
  if (x1 < 0) x1 = img.width;
  if (y1 < 0) y1 = img.height;
  long n = 0;
  for (int y = std::max(0, y0); y < std::min(img.height, y1); ++y)
    for (int x = std::max(0, x0); x < std::min(img.width, x1); ++x) {
      const auto* p = img.at(x, y);
      if (std::abs(p[0] - c.r) <= tol && std::abs(p[1] - c.g) <= tol && std::abs(p[2] - c.b) <= tol) ++n;
    }
  return n;
}

}  // namespace poltrack::test
