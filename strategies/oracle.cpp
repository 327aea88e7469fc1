// `oracle`: reads the true input SOP and the true device every period and sets
// the exact voltages — the first stage to the equatorial rotation carrying the
// true input onto the current target, later stages to zero retardation. The
// lower bound of what any strategy can do under the loop's one-period latency.
// Marked as an oracle in every output.
#include "framework/config/registry.hpp"
#include "framework/core/rotation.hpp"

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
      const EquatorialRotation rot = equatorial_rotation(s_in, r->target);
      Voltages v = r->applied;
      truth.device->drive_rotation(0, rot.axis, rot.theta, v);
      for (int k = 1; k < truth.device->stages(); ++k) truth.device->drive(k, 0.0, 0.0, v);
      r = &port.measure(v, Phase::rotation);
    }
  }
};

}  // namespace

void register_oracle(Registry& r) {
  r.strategies.add(make_plugin<Strategy>(
      "oracle", "exact voltages from the true input SOP and true device each period: the lower bound",
      Schema<OracleOptions>{},
      [](const OracleOptions&, const TrialContext&) { return std::make_unique<OracleStrategy>(); },
      std::function<bool(const OracleOptions&)>([](const OracleOptions&) { return true; })));
}

}  // namespace poltrack
