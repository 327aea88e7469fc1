// `oracle`: reads the true state every period and sets the exact voltages — the first
// stage to the equatorial rotation carrying the true input onto the current target
// through the later stages, which hold (rotation_step.hpp). Two bounds, both marked as
// oracles in every output:
//   lookahead: 0 (default) — the latency-limited oracle: the exact voltages for where
//     the input was at the instant the newest reading describes (L periods back with
//     the polarimeter's latency L), acting one period later. Any strategy that predicts
//     the motion can beat it; it is not a lower bound.
//   lookahead: 1 — the clairvoyant oracle: the exact voltages for the input SOP at the
//     end of the hold in which they act (Port::oracle_lookahead; a drift does not depend
//     on the control). No strategy has a lower *sampled* error on the input's motion;
//     through the hold it is no better than the latency-limited one (both at rT/2 on a
//     steady rotation), and `zoh` is the bound there (docs/design.md §4).
#include "framework/config/registry.hpp"
#include "framework/core/rotation.hpp"
#include "strategies/rotation_step.hpp"

namespace poltrack {
namespace {

struct OracleOptions {
  std::int64_t lookahead = 0;  // periods: 0 latency-limited, 1 clairvoyant
};

class OracleStrategy final : public Strategy {
 public:
  explicit OracleStrategy(const OracleOptions& o) : lookahead_(o.lookahead > 0) {}

  void run(Port& port) override {
    const OracleView truth = port.oracle();
    const Reading* r = &port.measure(port.initial_voltages(), Phase::hold);
    while (!port.done()) {
      const Stokes now = lookahead_ ? port.oracle_lookahead() : *truth.s_in_read;
      Stokes s_in;
      if (!normalize_sop(now, r->target, s_in)) {  // no defined truth: hold
        r = &port.measure(r->applied, Phase::hold);
        continue;
      }
      r = &port.measure(rotation_step(*truth.device, r->applied, s_in, r->target), Phase::rotation);
    }
  }

 private:
  bool lookahead_;
};

}  // namespace

void register_oracle(Registry& r) {
  Schema<OracleOptions> s;
  s.integer("lookahead", &OracleOptions::lookahead, "periods",
            "0: exact voltages for the input at the last reading (latency-limited); 1: for the input of the period "
            "they act in (clairvoyant)",
            between(0, 1));
  Plugin<Strategy> p = make_plugin<Strategy>(
      "oracle", "exact voltages from the true input SOP and device: latency-limited, or clairvoyant with lookahead 1",
      s, [](const OracleOptions& o, const TrialContext&) { return std::make_unique<OracleStrategy>(o); },
      std::function<bool(const OracleOptions&)>([](const OracleOptions&) { return true; }));
  p.max_stages = 1;  // one stage makes every rotation the loop needs
  r.strategies.add(std::move(p));
}

}  // namespace poltrack
