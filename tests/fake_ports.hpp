// Ports for strategy tests: readings broken in every way a real polarimeter can
// fail, following the Port contract (nothing happens after the last period).
#pragma once

#include <cmath>

#include "framework/loop/port.hpp"

namespace poltrack::test {

class BrokenPort final : public Port {
 public:
  explicit BrokenPort(long periods = 600, int stages = 1) : periods_(periods), v0_(Voltages::zeros(stages)) {
    dev_ = Device(std::vector<StageParams>(static_cast<std::size_t>(stages)), 70.0);
  }
  const Reading& measure(const Voltages& v, Phase) override {
    if (done()) {
      ++calls_after_done;
      return r_;
    }
    ++measured;
    all_finite_voltages = all_finite_voltages && v.finite() && v.count == v0_.count;
    r_.applied = v;
    const double nan = std::nan("");
    switch (measured % 7) {
      case 0:
        r_.sop = Stokes(nan, nan, nan);
        break;
      case 1:
        r_.sop = Stokes(0, 0, 0);
        break;
      case 2:
        r_.sop = Stokes(HUGE_VAL, 0, 0);
        break;
      case 3:
        r_.sop = Stokes(1e-320, 0, 0);
        break;
      case 4:
        r_.sop = Stokes(0.2, 0.3, nan);
        break;
      case 5:
        r_.sop = Stokes(-HUGE_VAL, HUGE_VAL, 0);
        break;
      default:
        r_.sop = Stokes(0, 0, 1);
        break;
    }
    r_.target = Stokes(1, 0, 0);
    r_.period = measured;
    return r_;
  }
  bool done() const override { return measured >= periods_; }
  const Voltages& initial_voltages() const override { return v0_; }
  const Device& calibrated_device() const override { return dev_; }
  OracleView oracle() override { return {&s_in_, &dev_, &s_in_}; }
  void oracle_hold_path(std::span<Stokes> nodes) override { std::fill(nodes.begin(), nodes.end(), s_in_); }

  long measured = 0;
  long calls_after_done = 0;
  bool all_finite_voltages = true;

 private:
  long periods_;
  Reading r_;
  Voltages v0_;
  Device dev_;
  Stokes s_in_{std::nan(""), 0, 0};  // even the oracle's truth is broken
};

}  // namespace poltrack::test
