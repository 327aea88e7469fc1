// `oracle`: reads the true input SOP and the true device every period and sets
// the exact voltages — the first stage to the equatorial rotation carrying the
// true input onto the current target through the later stages, which hold
// (rotation_step.hpp). The lower bound of what any strategy can do under the
// loop's one-period latency.
// Marked as an oracle in every output.
#include "framework/config/registry.hpp"
#include "framework/core/rotation.hpp"
#include "rotation_step.hpp"

namespace poltrack {
namespace {

struct OracleOptions {};

class OracleStrategy final : public Strategy {
 public:
  void run(Port& port) override {
    const OracleView truth = port.oracle();
    const Reading* r = &port.measure(port.initial_voltages(), Phase::hold);
    while (!port.done()) {
      Stokes s_in;
      if (!normalize_sop(*truth.s_in, r->target, s_in)) {  // no defined truth: hold
        r = &port.measure(r->applied, Phase::hold);
        continue;
      }
      r = &port.measure(rotation_step(*truth.device, r->applied, s_in, r->target), Phase::rotation);
    }
  }
};

}  // namespace

void register_oracle(Registry& r) {
  Plugin<Strategy> p = make_plugin<Strategy>(
      "oracle", "exact voltages from the true input SOP and true device each period: the lower bound",
      Schema<OracleOptions>{},
      [](const OracleOptions&, const TrialContext&) { return std::make_unique<OracleStrategy>(); },
      std::function<bool(const OracleOptions&)>([](const OracleOptions&) { return true; }));
  p.max_stages = 1;  // one stage makes every rotation the loop needs
  r.strategies.add(std::move(p));
}

}  // namespace poltrack
