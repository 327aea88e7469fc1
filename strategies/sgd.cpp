// `sgd`: finite-difference stochastic gradient descent on all voltages of the
// stages it drives (all, by default), from any starting point, with no rotation
// step (stabilizer.hpp for the update: central or forward differences,
// proportional or constant step, optional momentum, measured or oracle gradient,
// and the reset to an equivalent setting near the driver's limits).
#include "framework/config/registry.hpp"
#include "strategies/stabilizer.hpp"
#include "strategies/start.hpp"

namespace poltrack {
namespace {

struct SgdStrategyOptions : SgdOptions, StartOptions, ResetOptions {};

class SgdStrategy final : public Strategy {
 public:
  SgdStrategy(const SgdStrategyOptions& o, RandomStream rng) : opt_(o), rng_(rng), sgd_(make_sgd(o, o)) {}

  void run(Port& port) override { run_stabilizer(port, *sgd_, start_voltages(opt_, port, rng_)); }

 private:
  SgdStrategyOptions opt_;
  RandomStream rng_;
  std::unique_ptr<Stabilizer> sgd_;
};

}  // namespace

void register_sgd(Registry& r) {
  Schema<SgdStrategyOptions> s;
  add_sgd_fields(s);
  add_start_fields(s);
  add_reset_field(s);
  r.strategies.add(make_plugin<Strategy>(
      "sgd", "finite-difference stochastic gradient descent on all voltages, no rotation step", s,
      [](const SgdStrategyOptions& o, const TrialContext& ctx) { return std::make_unique<SgdStrategy>(o, ctx.rng); },
      std::function<bool(const SgdStrategyOptions&)>(
          [](const SgdStrategyOptions& o) { return o.gradient == "oracle"; })));
}

}  // namespace poltrack
