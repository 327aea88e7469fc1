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

}  // namespace poltrack
