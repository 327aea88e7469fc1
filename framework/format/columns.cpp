#include "framework/format/columns.hpp"

#include <fmt/format.h>

#include "framework/format/names.hpp"

namespace poltrack::columns {

std::string estimate(std::string_view param, std::size_t stage) { return "est_" + stage_name(param, stage); }

std::string of(std::string_view name, std::string_view suffix) { return fmt::format("{}_{}", name, suffix); }

std::string pooled(std::string_view kind, std::string_view percentile) {
  return fmt::format("pooled_{}_{}", kind, percentile);
}

namespace trace {

std::string sop(std::string_view name, int component) { return fmt::format("{}{}", name, component); }

std::vector<std::string> all(int stages) {
  std::vector<std::string> out{std::string(period), std::string(t_s)};
  const auto add_sop = [&out](std::string_view name) {
    for (int c = 1; c <= 3; ++c) out.push_back(sop(name, c));
  };
  add_sop(s_in);
  for (int k = 1; k <= stages; ++k) {
    out.push_back(fmt::format("va_{}", k));
    out.push_back(fmt::format("vc_{}", k));
  }
  for (std::string_view s : {s_out, meas, target}) add_sop(s);
  for (std::string_view c : {chord, std::string_view("angle"), std::string_view("hold_chord"),
                             std::string_view("hold_chord_max"), phase, oracle})
    out.emplace_back(c);
  return out;
}

}  // namespace trace

}  // namespace poltrack::columns
