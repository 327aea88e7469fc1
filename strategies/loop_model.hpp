// What the loop between a strategy's commands and its readings does, as the strategy
// models it (docs/design.md §10, "The predictive tracker"): the electrodes follow the
// DAC's output through a first-order lag exp(-T / tau), and a reading describes the
// electrodes of `latency` periods before. LoopModel is one such model, run on the
// strategy's own commands; LoopIdentifier runs a bank of them and scores each by how
// far the input SOP it infers from each reading is from the great circle through the
// two before, continued at their speed: a wrong latency or tau leaks the strategy's own
// steps into that input, which a steadily moving SOP does not have.
#pragma once

#include <cstdint>
#include <vector>

#include "framework/core/stokes.hpp"
#include "framework/hardware/device.hpp"

namespace poltrack {

class LoopModel {
 public:
  LoopModel(std::int64_t latency, double tau_s, double period_s, const Voltages& e0);
  std::int64_t latency() const { return latency_; }
  double tau() const { return tau_; }  // s
  double lag() const { return lag_; }  // exp(-T / tau), 0 without a lag
  // The electrodes the coming reading was taken with, and the newest ones.
  const Voltages& seen() const { return ring_[oldest()]; }
  const Voltages& electrodes() const { return ring_[newest_]; }
  // One period with the DAC's output `dac` held.
  void applied(const Voltages& dac);

 private:
  std::size_t oldest() const { return newest_ + 1 == ring_.size() ? 0 : newest_ + 1; }
  std::int64_t latency_;
  double tau_, lag_;
  std::vector<Voltages> ring_;  // the electrodes of the last latency + 1 periods
  std::size_t newest_ = 0;
};

class LoopIdentifier {
 public:
  // A model for every latency of `latencies` (periods) with every tau of `taus` (s).
  LoopIdentifier(const std::vector<std::int64_t>& latencies, const std::vector<double>& taus, double period_s,
                 const Voltages& e0, std::size_t kept);
  // A reading, normalized (null if lost), through the calibrated device `est`.
  void reading(const Device& est, const Stokes* measured);
  void applied(const Voltages& dac);
  // The model whose inferred input has had the least squared second difference, and
  // the inputs it inferred from the first `kept` readings (empty for a lost one's).
  const LoopModel& best() const;
  const std::vector<Stokes>& inputs_of_best() const;

 private:
  struct Candidate {
    LoopModel model;
    Stokes z1, z2;  // its last two inferred inputs
    double score = 0.0;
    std::vector<Stokes> inputs;  // those of the first `kept` readings (zero: lost)
  };
  const Candidate& leader() const;
  static constexpr double kSimplerWithin = 1.25;  // a simpler model within this factor of the least score wins
  std::vector<Candidate> bank_;
  std::size_t kept_;
  int run_ = 0;  // consecutive valid readings, up to 2
};

}  // namespace poltrack
