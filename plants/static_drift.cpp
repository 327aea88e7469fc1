// `static`: the input SOP never moves — at scenario.start_sop, or at a SOP drawn
// uniformly on the sphere for each trial (a Haar-random fiber). For acquisition
// tests and noise floors.
#include "framework/config/registry.hpp"
#include "plants/sop_speed.hpp"
#include "plants/uniform_sop.hpp"

namespace poltrack {
namespace {

struct StaticOptions {
  std::string sop = "start";
};

class StaticDrift final : public Drift {
 public:
  StaticDrift(const StaticOptions& o, const TrialContext& ctx) : speed_(ctx.clock.period_s) {
    RandomStream rng = ctx.rng;
    s_ = o.sop == "random" ? uniform_sop(rng) : ctx.start_sop;
  }
  // A random SOP is there before period 1: the fiber put it there, it did not move.
  Stokes advance(std::int64_t) override {
    speed_.add_still();
    return s_;
  }
  void report(TrialProperties& out) const override { speed_.report(out); }

 private:
  Stokes s_;
  SopSpeed speed_;
};

}  // namespace

void register_static_drift(Registry& r) {
  Schema<StaticOptions> s;
  s.choice("sop", &StaticOptions::sop, {"start", "random"},
           "start: scenario.start_sop; random: uniform on the sphere, drawn per trial from the drift stream");
  Plugin<Drift> p = make_plugin<Drift>(
      "static", "no drift: the input SOP stays where the trial starts it", s,
      [](const StaticOptions& o, const TrialContext& ctx) { return std::make_unique<StaticDrift>(o, ctx); });
  p.properties = SopSpeed::properties();
  r.drifts.add(std::move(p));
}

}  // namespace poltrack
