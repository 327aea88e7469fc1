#include "framework/loop/port.hpp"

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

}  // namespace poltrack
