#include "framework/format/figure_options.hpp"

#include <fmt/format.h>

namespace poltrack {

std::string FigureOptions::validate() const {
  if (animation && size % 2 != 0)
    return fmt::format("size {} is odd: an animation (H.264, yuv420p) needs an even width and height", size);
  return {};
}

}  // namespace poltrack
