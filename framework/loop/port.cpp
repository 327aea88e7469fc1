#include "framework/loop/port.hpp"

#include "framework/loop/strategy.hpp"

namespace poltrack {

std::string_view phase_name(Phase p) {
  switch (p) {
    case Phase::hold:
      return "hold";
    case Phase::rotation:
      return "rotation";
    case Phase::sgd:
      return "sgd";
    case Phase::probe:
      return "probe";
    case Phase::calibration:
      return "calibration";
  }
  return "unknown";
}

Stokes Port::oracle_lookahead() { throw StrategyError("this port cannot give the next period's input SOP"); }

void Port::oracle_hold_path(std::span<Stokes>) {
  throw StrategyError("this port cannot give the next period's input SOP");
}

}  // namespace poltrack
