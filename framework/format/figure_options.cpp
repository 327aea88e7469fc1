#include "framework/format/figure_options.hpp"

#include <fmt/format.h>

namespace poltrack {

std::string FigureOptions::validate() const {
  if (animation && size % 2 != 0)
    return fmt::format("size {} is odd: an animation (H.264, yuv420p) needs an even width and height", size);
  for (std::size_t i = 0; i < formats.size(); ++i)
    for (std::size_t j = 0; j < i; ++j)
      if (formats[i] == formats[j]) return fmt::format("formats: '{}' is given twice", formats[i]);
  return {};
}

}  // namespace poltrack
