#include "framework/format/names.hpp"

#include <fmt/format.h>

namespace poltrack {

std::string threshold_tag(double t) {
  std::string s = fmt::format("{}", t);
  for (char& c : s) {
    if (c == '.') c = 'p';
    if (c == '-') c = 'm';
    if (c == '+') c = 'p';
  }
  return s;
}

std::string stage_name(std::string_view name, std::size_t stage) { return fmt::format("{}_s{}", name, stage); }

}  // namespace poltrack
