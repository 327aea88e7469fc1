// `hybrid`: the paper's algorithm (docs/design.md §3). While the measured chord error
// exceeds eps, a rotation step: estimate the input SOP through the calibrated
// device, then set the first stage to the equatorial rotation carrying it onto the
// target through the later stages, which hold (absolute setting; it drives one
// stage, rotation_step.hpp). Otherwise one
// stabilizer update: `sgd` (the paper's: x <- x - (gain*error + offset) grad J,
// J = |s_out - t|, central differences of size dd averaged m times), `spsa`, or
// `none` (rotation only; the voltages are held below eps).
//
// gradient: measured — each probe is a period through the port, and its error
//           counts (the honest default).
//           oracle  — the reference code's instant gradient on the true model;
//           marks the strategy as an oracle in every output (sgd stabilizer only).
// A missing reading (non-finite or zero) holds the voltages for one period. A
// probe whose reading shows a new target ends the stabilizer's update there.
#include "framework/config/registry.hpp"
#include "framework/core/rotation.hpp"
#include "strategies/rotation_step.hpp"
#include "strategies/stabilizer.hpp"

namespace poltrack {
namespace {

struct HybridOptions : SgdOptions, SpsaOptions, ResetOptions {
  double eps = 0.1;
  std::string stabilizer = "sgd";
};

class HybridStrategy final : public Strategy {
 public:
  HybridStrategy(const HybridOptions& o, RandomStream rng)
      : opt_(o),
        stabilizer_(o.stabilizer == "sgd"    ? make_sgd(o, o)
                    : o.stabilizer == "spsa" ? make_spsa(o, o, o, rng)
                                             : nullptr) {}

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
      } else if (!stabilizer_) {
        r = &port.measure(x, Phase::hold);
      } else {
        Voltages next;
        if (stabilizer_->update(port, r, err, next)) r = &port.measure(next, Phase::sgd);
      }
    }
  }

 private:
  static Voltages rotation_step(const Device& est, const Voltages& x, const Stokes& meas, const Stokes& target) {
    return poltrack::rotation_step(est, x, est.invert(x, meas).normalized(), target);
  }

  HybridOptions opt_;
  std::unique_ptr<Stabilizer> stabilizer_;
};

}  // namespace

void register_hybrid(Registry& r) {
  Schema<HybridOptions> s;
  s.number("eps", &HybridOptions::eps, "1", "rotation step while the measured chord error exceeds this", at_least(0))
      .choice("stabilizer", &HybridOptions::stabilizer, {"sgd", "spsa", "none"},
              "below eps: sgd (the paper's), spsa, or none (hold: rotation only)");
  add_sgd_fields(s);
  add_spsa_fields(s, "spsa_");
  add_reset_field(s);
  Plugin<Strategy> p = make_plugin<Strategy>(
      "hybrid", "the paper's rotation step + stochastic gradient stabilization, switched by the error eps", s,
      [](const HybridOptions& o, const TrialContext& ctx) { return std::make_unique<HybridStrategy>(o, ctx.rng); },
      std::function<bool(const HybridOptions&)>(
          [](const HybridOptions& o) { return o.gradient == "oracle" && o.stabilizer == "sgd"; }));
  p.max_stages = 1;  // the rotation step sets one stage
  r.strategies.add(std::move(p));
}

}  // namespace poltrack
