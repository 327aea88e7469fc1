#include "framework/format/file_names.hpp"

#include <fmt/format.h>

namespace poltrack {
namespace {

constexpr std::size_t kMaxPointName = 80;

bool kept(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '-' || c == '_' ||
         c == '=' || c == '.';
}

// "1e+06" -> "1e06": an exponent's sign is the one '+' a value holds.
std::string without_plus(std::string v) {
  std::erase(v, '+');
  return v;
}

}  // namespace

std::string file_safe(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    if (c == ']') continue;
    out += c == '[' ? '-' : kept(c) ? c : '_';
  }
  // Never an option, and never "." or "..", which a path would read as a folder.
  if (!out.empty() && (out.front() == '-' || out.find_first_not_of('.') == std::string::npos)) out.front() = '_';
  return out.empty() ? "_" : out;
}

std::string point_file_name(std::int64_t point, std::string_view variant, const std::vector<AxisText>& axes) {
  const std::string base = fmt::format("{}-{}", point, file_safe(variant));
  std::string name = base;
  for (const AxisText& a : axes) {
    const auto dot = a.name.rfind('.');
    const std::string unit = a.unit == "1" || file_safe(a.unit) != a.unit ? "" : a.unit;
    name += "-" + file_safe(dot == std::string::npos ? a.name : a.name.substr(dot + 1)) + "=" +
            file_safe(without_plus(a.value) + unit);
  }
  return name.size() <= kMaxPointName ? name : base;
}

}  // namespace poltrack
