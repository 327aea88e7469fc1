#include "render/strategy_style.hpp"

#include "framework/core/fnv1a.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <string_view>

namespace poltrack::render {

namespace {

struct Family {
  std::string_view name;
  PlColor color;
  const char* marker;
};

// The strategy kinds and NLopt algorithms poltrack ships, each a colour of its own
// (Tableau 10 first, then darker hues that stay apart from them and from the oracles'
// greys) and a marker.
constexpr std::array<Family, 16> kFamilies{{{"hybrid", {31, 119, 180}, "●"},
                                            {"sgd", {255, 127, 14}, "■"},
                                            {"spsa", {44, 160, 44}, "▲"},
                                            {"cobyla", {214, 39, 40}, "◆"},
                                            {"predictive", {148, 103, 189}, "▼"},
                                            {"neldermead", {140, 86, 75}, "●"},
                                            {"sbplx", {227, 119, 194}, "■"},
                                            {"praxis", {188, 189, 34}, "▲"},
                                            {"bobyqa", {23, 190, 207}, "◆"},
                                            {"hold", {120, 120, 60}, "▼"},
                                            {"rotation", {20, 20, 120}, "●"},
                                            {"fit", {0, 95, 45}, "■"},
                                            {"refit", {160, 0, 110}, "▲"},
                                            {"direct", {230, 171, 2}, "◆"},
                                            {"crs2", {0, 128, 128}, "▼"},
                                            {"isres", {100, 60, 10}, "●"}}};
constexpr std::array<const char*, 6> kMarkers{"●", "■", "▲", "◆", "▼", "⬟"};
constexpr std::array<PlColor, 4> kOracleGreys{{{0, 0, 0}, {70, 70, 70}, {110, 110, 110}, {40, 40, 40}}};

// The label's family name: the whole label when it is a known family, else the
// longest known family it starts with followed by '-' or '[', else its text before
// the first '-' or '['.
std::string_view family_of(std::string_view label) {
  std::string_view best;
  for (const Family& f : kFamilies) {
    const bool whole = label == f.name;
    const bool prefix = label.size() > f.name.size() && label.substr(0, f.name.size()) == f.name &&
                        (label[f.name.size()] == '-' || label[f.name.size()] == '[');
    if ((whole || prefix) && f.name.size() > best.size()) best = f.name;
  }
  if (!best.empty()) return best;
  return label.substr(0, std::min(label.find('-'), label.find('[')));
}

}  // namespace

StrategyStyle strategy_style(const std::string& label, bool oracle) {
  const std::string_view family = family_of(label);
  const bool own = family == label;
  const std::uint64_t h = fnv1a(label);
  StrategyStyle s;
  if (oracle) {
    s.color = label == "oracle" ? kOracleGreys[0] : kOracleGreys[1 + h % 3];
    s.line_style = 3 + static_cast<int>((h >> 8) % 3);  // dashes of 2 mm and longer
    constexpr std::array<const char*, 3> kOthers{"◇", "○", "□"};
    s.marker = label == "oracle" ? "◆" : kOthers[(h >> 16) % kOthers.size()];
    s.width = 1.6;
    return s;
  }
  const auto* known =
      std::find_if(kFamilies.begin(), kFamilies.end(), [&](const Family& f) { return f.name == family; });
  if (known != kFamilies.end()) {
    s.color = known->color;
    s.marker = known->marker;
  } else {  // a plugin's: a palette colour and marker from the family's hash
    const std::uint64_t fh = fnv1a(family);
    s.color = palette_color(static_cast<int>(fh % kPaletteSize));
    s.marker = kMarkers[(fh >> 16) % kMarkers.size()];
  }
  if (!own) {  // darker or lighter than the family's own, dashed, another marker
    const double t = (h >> 40) % 2 == 0 ? 0.0 : 255.0, mix = 0.35 + 0.05 * static_cast<double>((h >> 41) % 3);
    const auto toward = [&](int v) { return static_cast<int>(std::lround(v + mix * (t - v))); };
    s.color = {toward(s.color.r), toward(s.color.g), toward(s.color.b), 1.0};
    s.line_style = 2 + static_cast<int>(h % 6);  // 2..7: every dash but the oracles' longest
    const std::size_t m =
        static_cast<std::size_t>(std::find(kMarkers.begin(), kMarkers.end(), s.marker) - kMarkers.begin());
    s.marker = kMarkers[(m + 1 + (h >> 24) % (kMarkers.size() - 1)) % kMarkers.size()];
  }
  return s;
}

std::string strategy_legend(const std::string& label, bool oracle) {
  return label + (oracle && label.find("oracle") == std::string::npos ? " (oracle)" : "");
}

}  // namespace poltrack::render
