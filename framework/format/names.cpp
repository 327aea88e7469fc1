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

std::string strategy_axis(std::string_view base, std::string_view param) { return fmt::format("{}.{}", base, param); }

std::string swept_label(std::string_view base, const std::vector<std::pair<std::string, std::string>>& param_values) {
  std::string label(base);
  for (const auto& [param, value] : param_values) label += fmt::format("[{}={}]", param, value);
  return label;
}

}  // namespace poltrack
