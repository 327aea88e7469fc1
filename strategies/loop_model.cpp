#include "strategies/loop_model.hpp"

#include <algorithm>
#include <cmath>

namespace poltrack {

LoopModel::LoopModel(std::int64_t latency, double tau_s, double period_s, const Voltages& e0)
    : latency_(latency),
      tau_(tau_s),
      lag_(tau_s > 0.0 ? std::exp(-period_s / tau_s) : 0.0),
      ring_(static_cast<std::size_t>(latency + 1), e0) {}

void LoopModel::applied(const Voltages& dac) {
  Voltages e = ring_[newest_];
  for (int i = 0; i < e.count; ++i) e[i] = dac[i] + (e[i] - dac[i]) * lag_;
  newest_ = oldest();
  ring_[newest_] = e;
}

LoopIdentifier::LoopIdentifier(const std::vector<std::int64_t>& latencies, const std::vector<double>& taus,
                               double period_s, const Voltages& e0, std::size_t kept)
    : kept_(kept) {
  for (const std::int64_t l : latencies)
    for (const double t : taus)
      bank_.push_back({LoopModel(l, t, period_s, e0), Stokes::Zero(), Stokes::Zero(), 0.0, {}});
}

void LoopIdentifier::reading(const Device& est, const Stokes* measured) {
  if (!measured) {
    run_ = 0;
    for (Candidate& c : bank_)
      if (c.inputs.size() < kept_) c.inputs.push_back(Stokes::Zero());
    return;
  }
  for (Candidate& c : bank_) {
    const Stokes z = est.invert(c.model.seen(), *measured);
    if (c.inputs.size() < kept_) c.inputs.push_back(z);
    // The great circle through the last two, continued at the same speed: 2 (z2.z1) z1 - z2
    // (exact for a steady rotation on a great circle at any speed).
    if (run_ >= 2) c.score += (z - (2.0 * c.z2.dot(c.z1) * c.z1 - c.z2)).squaredNorm();
    c.z2 = c.z1;
    c.z1 = z;
  }
  if (run_ < 2) ++run_;
}

void LoopIdentifier::applied(const Voltages& dac) {
  for (Candidate& c : bank_) c.model.applied(dac);
}

const LoopIdentifier::Candidate& LoopIdentifier::leader() const {
  double least = bank_.front().score;
  for (const Candidate& c : bank_) least = std::min(least, c.score);
  // The simplest model (latency, then tau, ascending) the data cannot tell from the
  // best: readings at the periods' ends barely see a short tau (exp(-T / tau) is 0.018
  // at tau = T / 4), while compensating one that is not there overdrives every command.
  for (const Candidate& c : bank_)
    if (c.score <= kSimplerWithin * least) return c;
  return bank_.front();
}

const LoopModel& LoopIdentifier::best() const { return leader().model; }

const std::vector<Stokes>& LoopIdentifier::inputs_of_best() const { return leader().inputs; }

}  // namespace poltrack
