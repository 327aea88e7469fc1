#include "strategies/stabilizer.hpp"

#include <algorithm>
#include <cmath>

namespace poltrack {

double measured_chord(const Reading& r, const Stokes& target, double fallback) {
  Stokes s;
  return normalize_sop(r.sop, target, s) ? chord_error(s, target) : fallback;
}

void run_stabilizer(Port& port, Stabilizer& stabilizer, const Voltages& start) {
  const Reading* r = &port.measure(start, Phase::hold);
  while (!port.done()) {
    Stokes meas;
    if (!normalize_sop(r->sop, r->target, meas)) {
      r = &port.measure(r->applied, Phase::hold);
      continue;
    }
    Voltages next;
    if (stabilizer.update(port, r, chord_error(meas, r->target), next)) r = &port.measure(next, Phase::sgd);
  }
}

void keep_inside(const Device& device, const ResetOptions& reset, int stages, Voltages& v) {
  if (!(reset.reset_at > 0.0)) return;
  const double at = reset.reset_at * device.v_limit();
  for (int k = 0; k < std::min(stages, device.stages()); ++k)
    if (std::abs(v.va(k)) > at || std::abs(v.vc(k)) > at) device.shortest_equivalent(k, v);
}

namespace {

// J at x: one probe period, or the true model (oracle gradient). Sets `interrupted`
// when the probe's reading shows a target other than `target`.
struct CostProbe {
  Port& port;
  const Stokes target;  // a copy: the port's reading, where it came from, changes with every probe
  double fallback;
  OracleView truth;
  const Reading* interrupted = nullptr;

  double operator()(const Voltages& x) {
    if (truth.s_in) return chord_error(truth.device->apply(x, *truth.s_in), target);
    const Reading& r = port.measure(x, Phase::probe);
    if (r.target != target) {
      interrupted = &r;
      return fallback;
    }
    return measured_chord(r, target, fallback);
  }
};

class Sgd final : public Stabilizer {
 public:
  Sgd(const SgdOptions& o, const ResetOptions& reset)
      : o_(o),
        reset_(reset),
        oracle_(o.gradient == "oracle"),
        central_(o.differences == "central"),
        constant_(o.step == "constant") {}

  bool update(Port& port, const Reading*& r, double err, Voltages& next) override {
    if (r->target != last_target_) velocity_ = Voltages::zeros(r->applied.stages());
    last_target_ = r->target;
    if (oracle_ && central_ && o_.m == 1) {
      const OracleView truth = port.oracle();
      if (truth.s_in && truth.device) return oracle_central(port, *r, truth, err, next);
    }
    const Voltages x = r->applied;
    CostProbe probe{port, r->target, err, oracle_ ? port.oracle() : OracleView{}};
    Voltages g = Voltages::zeros(x.stages());
    const double m = static_cast<double>(o_.m);
    Voltages xp = x, xm = x;  // perturbed in one coordinate at a time, restored after
    const int n = 2 * port.driven_stages();
    for (int i = 0; i < n; ++i) {
      xp[i] = x[i] + o_.dd;
      xm[i] = x[i] - o_.dd;
      double plus = 0.0, minus = 0.0;
      for (std::int64_t j = 0; j < o_.m; ++j) {
        plus += probe(xp);
        if (probe.interrupted) break;
        if (central_) minus += probe(xm);
        if (probe.interrupted) break;
      }
      xp[i] = xm[i] = x[i];
      if (probe.interrupted) {
        r = probe.interrupted;
        return false;
      }
      // Forward differences take the reading at x itself as the base.
      g[i] = central_ ? (plus - minus) / (2.0 * o_.dd * m) : (plus / m - err) / o_.dd;
    }
    return step(port, x, g, err, n, next);
  }

 private:
  // The central differences of one evaluation each on the true model, all 2n settings
  // evaluated together (Device::apply_central): the numbers of the probe loop above.
  bool oracle_central(Port& port, const Reading& r, const OracleView& truth, double err, Voltages& next) {
    const Voltages& x = r.applied;
    const int n = 2 * port.driven_stages();
    std::array<Stokes, Device::kMaxSettings> out;
    truth.device->apply_central(x, o_.dd, n, *truth.s_in, out.data());
    Voltages g = Voltages::zeros(x.stages());
    for (int i = 0; i < n; ++i) {
      const double plus = 0.0 + chord_error(out[static_cast<std::size_t>(2 * i)], r.target);
      const double minus = 0.0 + chord_error(out[static_cast<std::size_t>(2 * i + 1)], r.target);
      g[i] = (plus - minus) / (2.0 * o_.dd * 1.0);
    }
    return step(port, x, g, err, n, next);
  }

  bool step(Port& port, const Voltages& x, const Voltages& g, double err, int n, Voltages& next) {
    const double step = constant_ ? o_.rate : o_.gain * err + o_.offset;
    next = x;
    for (int i = 0; i < n; ++i) {
      velocity_[i] = o_.momentum * velocity_[i] + g[i];
      next[i] -= step * velocity_[i];
    }
    keep_inside(port.calibrated_device(), reset_, n / 2, next);
    if (!next.finite()) next = x;
    return true;
  }

  SgdOptions o_;
  ResetOptions reset_;
  bool oracle_, central_, constant_;  // the option strings, compared once
  Voltages velocity_ = Voltages::zeros(kMaxStages);
  Stokes last_target_{HUGE_VAL, 0, 0};
};

class Spsa final : public Stabilizer {
 public:
  Spsa(const SpsaOptions& s, const SgdOptions& p, const ResetOptions& reset, RandomStream rng)
      : s_(s), p_(p), reset_(reset), rng_(rng), decaying_(s.gains == "decaying"), constant_(s.gains == "constant") {}

  bool update(Port& port, const Reading*& r, double err, Voltages& next) override {
    const Voltages x = r->applied;
    if (r->target != last_target_) k_ = 0;  // a new target is a new problem
    last_target_ = r->target;
    const double k = static_cast<double>(k_);
    const double ck = decaying_ ? s_.c / std::pow(k + 1.0, s_.gamma) : s_.c;
    const double ak = decaying_   ? s_.a / std::pow(k + 1.0 + s_.A, s_.alpha)
                      : constant_ ? s_.a
                                  : p_.gain * err + p_.offset;
    Voltages delta = Voltages::zeros(x.stages()), xp = x, xm = x;
    const int n = 2 * port.driven_stages();
    for (int i = 0; i < n; ++i) {
      delta[i] = (rng_.next_u32() & 1u) ? 1.0 : -1.0;
      xp[i] += ck * delta[i];
      xm[i] -= ck * delta[i];
    }
    CostProbe probe{port, r->target, err, OracleView{}};
    const double yp = probe(xp);
    const double ym = probe.interrupted ? 0.0 : probe(xm);
    if (probe.interrupted) {
      r = probe.interrupted;
      return false;
    }
    next = x;
    for (int i = 0; i < n; ++i) next[i] -= ak * (yp - ym) / (2.0 * ck * delta[i]);
    keep_inside(port.calibrated_device(), reset_, n / 2, next);
    if (!next.finite()) next = x;
    ++k_;
    return true;
  }

 private:
  SpsaOptions s_;
  SgdOptions p_;
  ResetOptions reset_;
  RandomStream rng_;
  bool decaying_, constant_;  // the gains string, compared once
  std::int64_t k_ = 0;
  Stokes last_target_{HUGE_VAL, 0, 0};
};

}  // namespace

std::unique_ptr<Stabilizer> make_sgd(const SgdOptions& o, const ResetOptions& reset) {
  return std::make_unique<Sgd>(o, reset);
}

std::unique_ptr<Stabilizer> make_spsa(const SpsaOptions& s, const SgdOptions& proportional, const ResetOptions& reset,
                                      RandomStream rng) {
  return std::make_unique<Spsa>(s, proportional, reset, rng);
}

}  // namespace poltrack
