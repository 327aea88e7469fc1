// The names poltrack gives files and folders from what a user named: strategy labels,
// variants and sweep values. They hold only letters, digits, '-', '_', '=' and '.', so
// a shell needs no quotes and a glob matches them as written (`ls traces/*/hybrid-oracle`);
// labels keep their own spelling inside files and tables. In a label '[' becomes '-' and
// ']' goes ("hybrid[oracle]" -> "hybrid-oracle", "hybrid[eps=0.1]" -> "hybrid-eps=0.1");
// any other character becomes '_', and a leading '-' too (a name is never an option), and
// the first dot of a name of dots only (never "." or "..").
// A sweep point's name is its index, its variant and, where they fit, its swept values
// with their units ("2-random_walk-linewidth=100Hz").
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace poltrack {

std::string file_safe(std::string_view text);

struct AxisText {
  std::string name;   // "drift.linewidth": its last part names it
  std::string value;  // as outputs write it ("100")
  std::string unit;   // the option's unit ("Hz"; "" or "1" for none)
};

// "<point>-<variant>[-<axis>=<value><unit>]..." in file_safe characters; the values are
// left out when the name would pass 80 characters (the index keeps points apart).
std::string point_file_name(std::int64_t point, std::string_view variant, const std::vector<AxisText>& axes);

}  // namespace poltrack
