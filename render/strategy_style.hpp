// How a strategy is drawn in every figure — colour, dash, marker, width — from its
// label alone, so one strategy looks the same in every figure of a folder and of every
// folder. A label is of a family: a strategy kind or NLopt algorithm poltrack knows
// ("hybrid", "cobyla"; a colour and marker of their own), or the label before its
// first '-' or '[' ("hybrid-measured" and "fit[calibration.probes=8]" are of "hybrid"
// and "fit"). The family gives the colour; the family's own label is solid, the others
// darker or lighter, dashed and with another marker, all chosen from the label's hash. Oracles are
// reserved: black and greys with thick dashes, no family colour.
#pragma once

#include <string>

#include "render/plplot_figure.hpp"

namespace poltrack::render {

struct StrategyStyle {
  PlColor color;
  int line_style = 1;  // PLplot's lsty: 1 solid, 2..8 dashes
  std::string marker;  // a glyph drawn at the line's points
  double width = 1.0;  // times the figure's line width
};

StrategyStyle strategy_style(const std::string& label, bool oracle);

// The legend text of a strategy: its label, with " (oracle)" unless it says so.
std::string strategy_legend(const std::string& label, bool oracle);

}  // namespace poltrack::render
