// `hybrid`: the paper's algorithm (DESIGN.md §3). While the measured chord error
// exceeds eps, a rotation step: estimate the input SOP through the calibrated
// device, then set the first stage to the equatorial rotation carrying it onto
// the target (absolute setting; later stages to zero retardation). Otherwise one
// stochastic-gradient step on all voltages, x <- x - (gain*error + offset) grad J,
// J = |s_out - t|, from central differences of size dd averaged m times.
//
// gradient: measured — each probe is a period through the port, and its error
//           counts (the honest default).
//           oracle  — the reference code's instant gradient on the true model;
//           marks the strategy as an oracle in every output.
// A missing reading (non-finite or zero) holds the voltages for one period.
// A probe whose reading shows a new target ends the SGD step there: its
// gradient would mix two targets, and the reading (taken with known voltages)
// is as good a starting point for the switch as any.
#include "framework/registry.hpp"
#include "framework/rotation.hpp"

namespace poltrack {
namespace {

struct HybridOptions {
  double eps = 0.1;
  double dd = 0.2;
  std::int64_t m = 1;
  double gain = 10.0;
  double offset = 0.1;
  std::string gradient = "measured";
  std::string validate() const { return {}; }
};

class HybridStrategy final : public Strategy {
 public:
  explicit HybridStrategy(const HybridOptions& o) : opt_(o), oracle_(o.gradient == "oracle") {}

  void run(Port& port) override {
    const Device& est = port.calibrated_device();
    const Reading* r = &port.measure(port.initial_voltages(), Phase::hold);
    while (!port.done()) {
      const Voltages x = r->applied;
      const Stokes target = r->target;
      Stokes meas;
      if (!normalize_sop(r->sop, target, meas)) {
        r = &port.measure(x, Phase::hold);
        continue;
      }
      const double err = chord_error(meas, target);
      if (err > opt_.eps) {
        r = &port.measure(rotation_step(est, x, meas, target), Phase::rotation);
        continue;
      }
      const Reading* interrupted = nullptr;
      Voltages g = gradient(port, x, target, err, interrupted);
      if (interrupted) {
        r = interrupted;
        continue;
      }
      const double step = opt_.gain * err + opt_.offset;
      Voltages next = x;
      for (int i = 0; i < x.count; ++i) next[i] -= step * g[i];
      if (!next.finite()) next = x;
      r = &port.measure(next, Phase::sgd);
    }
  }

 private:
  static Voltages rotation_step(const Device& est, const Voltages& x, const Stokes& meas,
                                const Stokes& target) {
    const Stokes s_in = est.invert(x, meas).normalized();
    const EquatorialRotation rot = equatorial_rotation(s_in, target);
    Voltages v = x;
    est.drive(0, rot.alpha(), rot.delta(), v);
    for (int k = 1; k < est.stages(); ++k) est.drive(k, 0.0, 0.0, v);
    return v;
  }

  // Central-difference gradient of J at x.
  // `interrupted` is set to the probe reading that showed a new target, if any.
  Voltages gradient(Port& port, const Voltages& x, const Stokes& target, double err,
                    const Reading*& interrupted) {
    Voltages g = x;
    const OracleView truth = oracle_ ? port.oracle() : OracleView{};
    for (int i = 0; i < x.count; ++i) {
      double plus = 0.0, minus = 0.0;
      for (std::int64_t j = 0; j < opt_.m; ++j) {
        plus += cost(port, truth, x, i, +opt_.dd, target, err, interrupted);
        if (interrupted) return g;
        minus += cost(port, truth, x, i, -opt_.dd, target, err, interrupted);
        if (interrupted) return g;
      }
      g[i] = (plus - minus) / (2.0 * opt_.dd * static_cast<double>(opt_.m));
    }
    return g;
  }

  // J at x + h e_i: on the true model (oracle), or one probe period.
  double cost(Port& port, const OracleView& truth, Voltages x, int i, double h,
              const Stokes& target, double fallback, const Reading*& interrupted) {
    x[i] += h;
    if (oracle_) return chord_error(truth.device->apply(x, *truth.s_in), target);
    const Reading& r = port.measure(x, Phase::probe);
    if (r.target != target) {
      interrupted = &r;
      return fallback;
    }
    Stokes s;
    return normalize_sop(r.sop, target, s) ? chord_error(s, target) : fallback;
  }

  HybridOptions opt_;
  bool oracle_;
};

}  // namespace

void register_hybrid(Registry& r) {
  Schema<HybridOptions> s;
  s.number("eps", &HybridOptions::eps, "1", "rotation step while the measured chord error exceeds this", at_least(0))
      .number("dd", &HybridOptions::dd, "V", "finite-difference perturbation of each voltage", positive())
      .integer("m", &HybridOptions::m, "count", "evaluations averaged per finite difference", between(1, 1000))
      .number("gain", &HybridOptions::gain, "V^2", "SGD step = gain * error + offset, times the gradient (1/V)")
      .number("offset", &HybridOptions::offset, "V^2", "constant part of the SGD step")
      .choice("gradient", &HybridOptions::gradient, {"measured", "oracle"},
              "measured: probes cost periods; oracle: instant true-model gradient (reference code)");
  r.strategies.add(make_plugin<Strategy>(
      "hybrid", "the paper's rotation step + stochastic gradient descent, switched by the error eps", s,
      [](const HybridOptions& o, const StrategyContext&) { return std::make_unique<HybridStrategy>(o); },
      std::function<bool(const HybridOptions&)>([](const HybridOptions& o) { return o.gradient == "oracle"; })));
}

}  // namespace poltrack
