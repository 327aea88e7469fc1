// A Port that costs nothing: every measure() returns at once a fixed reading near
// (or far from) the target, so a benchmark of a strategy's run() measures only
// the strategy's own compute per period.
#pragma once

#include "framework/loop/port.hpp"

namespace poltrack::bench {

class ZeroCostPort final : public Port {
 public:
  // `near`: readings within the hybrid's eps of the target (stabilizer phase);
  // otherwise far from it (rotation phase).
  ZeroCostPort(std::int64_t periods, bool near) : periods_(periods) {
    r_.target = Stokes(1, 0, 0);
    r_.sop = near ? Stokes(1, 0.01, 0.02).normalized() : Stokes(0, 0, 1);
    r_.applied = Voltages::zeros(1);
  }
  const Reading& measure(const Voltages& v, Phase) override {
    if (k_ < periods_) {
      ++k_;
      r_.applied = v;
      r_.period = k_;
    }
    return r_;
  }
  bool done() const override { return k_ >= periods_; }
  const Voltages& initial_voltages() const override { return v0_; }
  const Device& calibrated_device() const override { return dev_; }
  OracleView oracle() override { return {&s_in_, &dev_, &s_in_}; }
  void oracle_hold_path(std::span<Stokes> nodes) override { std::fill(nodes.begin(), nodes.end(), s_in_); }

 private:
  std::int64_t periods_, k_ = 0;
  Reading r_;
  Voltages v0_ = Voltages::zeros(1);
  Device dev_;
  Stokes s_in_{0.6, 0.0, 0.8};
};

}  // namespace poltrack::bench
