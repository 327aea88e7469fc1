// The rule for the names a configuration gives (strategy labels, variants): they
// become file names and CSV fields.
#pragma once

#include <cctype>
#include <string>
#include <string_view>

namespace poltrack {

inline constexpr std::string_view kNameRule =
    "a name may only hold letters, digits and '_', '-', '.', '+', '=', '[', ']'";
inline bool valid_name(const std::string& n) {
  if (n.empty() || n.size() > 100 || n.find_first_not_of('.') == std::string::npos) return false;
  for (char c : n)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || std::string_view("_-.+=[]").find(c) != std::string_view::npos))
      return false;
  return true;
}

}  // namespace poltrack
