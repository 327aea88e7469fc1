#include "framework/format/trace_path.hpp"

#include <fmt/format.h>

#include <charconv>
#include <filesystem>
#include <vector>

#include "framework/format/file_names.hpp"
#include "framework/format/results_layout.hpp"

namespace poltrack {

std::string trace_path(std::string_view point_folder, std::string_view label, std::int64_t trial) {
  return fmt::format("{}/{}/{}/trial_{}.csv", layout::kTraces, point_folder, file_safe(label), trial);
}

std::int64_t TracePath::point() const {
  std::int64_t p = -1;
  std::from_chars(point_folder.data(), point_folder.data() + point_folder.size(), p);
  return p;
}

std::optional<TracePath> parse_trace_path(std::string_view relative) {
  const std::filesystem::path p(relative);
  auto it = p.begin();
  if (it == p.end() || *it != layout::kTraces) return std::nullopt;
  std::vector<std::string> parts;
  for (++it; it != p.end(); ++it) parts.push_back(it->string());
  if (parts.size() != 3) return std::nullopt;
  const std::string_view f = parts[2];
  constexpr std::string_view head = "trial_", tail = ".csv";
  if (f.size() <= head.size() + tail.size() || !f.starts_with(head) || !f.ends_with(tail)) return std::nullopt;
  const std::string_view digits = f.substr(head.size(), f.size() - head.size() - tail.size());
  TracePath out{parts[0], parts[1], -1};
  const auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), out.trial);
  if (ec != std::errc() || end != digits.data() + digits.size() || out.trial < 0) return std::nullopt;
  return out;
}

}  // namespace poltrack
