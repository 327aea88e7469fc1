#include "framework/config/input_error.hpp"

#include <fmt/format.h>

#include <algorithm>

namespace poltrack {

std::string Where::located(const Mark& m, std::string_view message) const {
  std::string loc = file;
  if (m.known()) loc += fmt::format(":{}:{}", m.line + 1, m.column + 1);
  return fmt::format("{}: {}{}{}", loc, path, path.empty() ? "" : ": ", message);
}

void Where::fail(const Mark& m, std::string_view message) const { throw InputError(located(m, message)); }

void Where::fail(const Tree& at, std::string_view message) const { fail(at.mark(), message); }

namespace {
std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0u : 1u)});
      diag = up;
    }
  }
  return row[b.size()];
}
}  // namespace

std::string closest_name(std::string_view word, const std::vector<std::string>& candidates) {
  std::string best;
  std::size_t best_d = std::max<std::size_t>(2, word.size() / 3) + 1;
  for (const auto& c : candidates) {
    const std::size_t d = edit_distance(word, c);
    if (d < best_d) {
      best_d = d;
      best = c;
    }
  }
  if (best.empty() && word.size() >= 2)
    for (const auto& c : candidates)
      if (c.size() >= 2 && (word.starts_with(c) || std::string_view(c).starts_with(word))) return c;
  return best;
}

std::string join_names(const std::vector<std::string>& names) {
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

}  // namespace poltrack
