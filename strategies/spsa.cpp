// `spsa`: simultaneous-perturbation stochastic approximation (Spall) on all
// voltages of the stages it drives (all, by default): two measurements per
// gradient estimate whatever the number of voltages, Rademacher perturbations from
// the strategy's stream; decaying gains (a/(k+1+A)^0.602, c/(k+1)^0.101) for
// acquisition, constant or error-proportional gains for tracking; the reset to an
// equivalent setting near the driver's limits. No rotation step.
#include "framework/config/registry.hpp"
#include "strategies/stabilizer.hpp"
#include "strategies/start.hpp"

namespace poltrack {
namespace {

struct SpsaStrategyOptions : SpsaOptions, StartOptions, ResetOptions {
  double gain = 3.0;    // V^2 per unit chord (proportional gains)
  double offset = 0.1;  // V^2
};

class SpsaStrategy final : public Strategy {
 public:
  SpsaStrategy(const SpsaStrategyOptions& o, RandomStream rng) : opt_(o), rng_(rng) {}

  void run(Port& port) override {
    // The start is drawn first; the perturbations continue the same stream.
    const Voltages start = start_voltages(opt_, port, rng_);
    SgdOptions p;
    p.gain = opt_.gain;
    p.offset = opt_.offset;
    spsa_ = make_spsa(opt_, p, opt_, rng_);
    run_stabilizer(port, *spsa_, start);
  }

 private:
  SpsaStrategyOptions opt_;
  RandomStream rng_;
  std::unique_ptr<Stabilizer> spsa_;
};

}  // namespace

void register_spsa(Registry& r) {
  Schema<SpsaStrategyOptions> s;
  add_spsa_fields(s, "");
  s.number("gain", &SpsaStrategyOptions::gain, "V^2", "proportional gains: a_k = gain * error + offset")
      .number("offset", &SpsaStrategyOptions::offset, "V^2", "constant part of the proportional gain");
  add_start_fields(s);
  add_reset_field(s);
  r.strategies.add(make_plugin<Strategy>(
      "spsa", "simultaneous-perturbation stochastic approximation: two probes per gradient, no rotation step", s,
      [](const SpsaStrategyOptions& o, const TrialContext& ctx) {
        return std::make_unique<SpsaStrategy>(o, ctx.rng);
      }));
}

}  // namespace poltrack
